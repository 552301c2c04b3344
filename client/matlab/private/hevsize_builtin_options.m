function opts = hevsize_builtin_options()
% The built-in connection options (hevsize_options documents them).
opts = struct('Server', '', 'Token', '', 'TokenFile', '', 'TlsCa', '', 'TlsCert', '', 'TlsKey', '', ...
              'Timeout', [], 'Cli', '');
end

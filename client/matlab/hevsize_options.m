function opts = hevsize_options(varargin)
%HEVSIZE_OPTIONS  The connection options of the hevsize toolbox (server, token, TLS, CLI).
%
%   opts = hevsize_options()                  the current defaults (a struct)
%   opts = hevsize_options('Name', value, ...) sets defaults for this session and returns them
%   opts = hevsize_options('reset')           back to the built-in defaults
%
%   Every hevsize_* function also takes these as name/value options, which win
%   over the defaults for that call:
%
%     'Server'     'HOST:PORT' of the server (char). Default '': the CLI's own
%                  default, $HEVSIZE_SERVER, else 127.0.0.1:50051.
%     'Token'      the bearer token (char), passed to the CLI in $HEVSIZE_TOKEN
%                  for the call only (never on a command line). Default '':
%                  $HEVSIZE_TOKEN as set in the environment, if any.
%     'TokenFile'  a file whose first line is the token (--token-file).
%     'TlsCa'      PEM CA bundle of the server's certificate: TLS (--tls-ca).
%     'TlsCert'    PEM client certificate for mutual TLS (--tls-cert).
%     'TlsKey'     its PEM private key (--tls-key).
%     'Timeout'    deadline of each call [s], range (0, 86400]; default 30
%                  (the CLI's; a fresh DP run may need more).
%     'Cli'        the hevsize client executable. Default: $HEVSIZE_CLI, else
%                  'hevsize' on the PATH.
%
%   Names are case-insensitive. The defaults live in a persistent variable:
%   `clear all` or `clear functions` resets them. The toolbox runs the
%   command-line client `hevsize` with --json (docs/reference/hevsize.md) on
%   POSIX systems (Linux, macOS) in Octave >= 7 and MATLAB >= R2016b.
%
%   Example:
%     hevsize_options('Server', 'sizing.example.org:50051', 'TlsCa', 'ca.pem', ...
%                     'TokenFile', '~/.hevsize-token');
%
%   See also hevsize_evaluate, hevsize_submit, hevsize_status.

persistent defaults
if isempty(defaults) || (numel(varargin) == 1 && strcmpi(varargin{1}, 'reset'))
  defaults = hevsize_builtin_options();
  if numel(varargin) == 1
    opts = defaults;
    return;
  end
end
[defaults, rest] = hevsize_parse_options(defaults, varargin);
if ~isempty(rest)
  error('hevsize:badInput', 'hevsize_options: unknown option ''%s''; the options are %s', rest{1}, ...
        strjoin(fieldnames(hevsize_builtin_options())', ', '));
end
opts = defaults;
end

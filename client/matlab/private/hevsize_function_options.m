function opts = hevsize_function_options(opts, rest, caller)
% The function-specific options `opts` (a struct of defaults) set from the
% name/value list `rest`; an unknown name is an error naming `caller`, the
% name and every option it takes.
[opts, unknown] = hevsize_parse_options(opts, rest);
if ~isempty(unknown)
  error('hevsize:badInput', '%s: unknown option ''%s''; the options are %s and the connection options %s', ...
        caller, unknown{1}, strjoin(fieldnames(opts)', ', '), strjoin(fieldnames(hevsize_options())', ', '));
end
end

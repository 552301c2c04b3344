function [opts, rest] = hevsize_parse_options(opts, args)
% Sets the fields of `opts` named (case-insensitively) in the name/value list
% `args`; returns the pairs whose name is not a field of `opts` in `rest`
% (a name/value cell list, names as given). Values are checked by type:
% Timeout a finite number in (0, 86400], the others char.
if mod(numel(args), 2) ~= 0
  error('hevsize:badInput', 'options must be name/value pairs; got %d arguments', numel(args));
end
names = fieldnames(opts);
rest = {};
for k = 1:2:numel(args)
  name = args{k};
  if ~ischar(name)
    error('hevsize:badInput', 'option name %d is a %s, not a char name', (k + 1) / 2, class(name));
  end
  hit = find(strcmpi(names, name), 1);
  if isempty(hit)
    rest(end + 1:end + 2) = args(k:k + 1);
    continue;
  end
  field = names{hit};
  value = args{k + 1};
  opts.(field) = value;
end
if isfield(opts, 'Timeout') && ~isempty(opts.Timeout)
  t = opts.Timeout;
  if ~(isnumeric(t) && isscalar(t) && isfinite(t) && t > 0 && t <= 86400)
    error('hevsize:badInput', 'Timeout must be a number of seconds in (0, 86400]');
  end
end
for f = {'Server', 'Token', 'TokenFile', 'TlsCa', 'TlsCert', 'TlsKey', 'Cli'}
  if isfield(opts, f{1}) && ~ischar(opts.(f{1}))
    error('hevsize:badInput', '%s must be a char vector, not a %s', f{1}, class(opts.(f{1})));
  end
end
end

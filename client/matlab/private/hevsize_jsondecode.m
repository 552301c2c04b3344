function value = hevsize_jsondecode(text)
% jsondecode with every number parsed exactly (correctly rounded, as the CLI
% printed it in shortest round-trip form): Octave's jsondecode may be 1 ulp
% off. The number literals are swapped for placeholder strings before
% jsondecode and parsed by str2double after it; arrays of numbers become
% column vectors, as jsondecode makes them. An array of objects whose
% fields differ (proto3 JSON leaves out a field at its default, e.g. a
% constraint's value 0) is a struct array too, the missing fields [].
pattern = '"(?:[^"\\]|\\.)*"|-?\d+(?:\.\d+)?(?:[eE][+-]?\d+)?';
[tokens, between] = regexp(text, pattern, 'match', 'split');
is_number = ~cellfun(@(t) t(1) == '"', tokens);
numbers = str2double(tokens(is_number));
placeholders = arrayfun(@(k) sprintf('"\\u0001%d"', k), 1:nnz(is_number), 'UniformOutput', false);
tokens(is_number) = placeholders;
parts = [between; [tokens, {''}]];
value = restore(jsondecode([parts{:}]), numbers);
end

function v = restore(v, numbers)
if ischar(v)
  if ~isempty(v) && v(1) == char(1)
    v = numbers(str2double(v(2:end)));
  end
elseif iscell(v)
  for k = 1:numel(v)
    v{k} = restore(v{k}, numbers);
  end
  if ~isempty(v) && all(cellfun(@(x) isnumeric(x) && isscalar(x), v(:)))
    v = reshape([v{:}], size(v));
  elseif ~isempty(v) && all(cellfun(@(x) isstruct(x) && isscalar(x), v(:)))
    v = merge_structs(v);
  end
elseif isstruct(v)
  names = fieldnames(v);
  for i = 1:numel(v)
    for f = 1:numel(names)
      v(i).(names{f}) = restore(v(i).(names{f}), numbers);
    end
  end
end
end

function s = merge_structs(c)
% A cell array of scalar structs as one struct array (column), over the
% union of their fields in first-seen order; a missing field is [].
names = {};
for k = 1:numel(c)
  f = fieldnames(c{k});
  names = [names; f(~ismember(f, names))];
end
data = cell(numel(c), numel(names));
for k = 1:numel(c)
  for f = 1:numel(names)
    if isfield(c{k}, names{f})
      data{k, f} = c{k}.(names{f});
    end
  end
end
s = cell2struct(data, names, 2);
end

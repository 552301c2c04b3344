function t = hevsize_make_table(columns, rows)
% A struct of equally long columns (double or logical vectors, cellstr) as a
% MATLAB table, or in Octave (no table type) as a rows x 1 struct array with
% the same field names, one element per row.
if exist('struct2table', 'file') || exist('struct2table', 'builtin')
  t = struct2table(columns);
  return;
end
names = fieldnames(columns);
data = cell(rows, numel(names));
for c = 1:numel(names)
  v = columns.(names{c});
  if iscell(v)
    data(:, c) = v(:);
  else
    data(:, c) = num2cell(v(:));
  end
end
t = cell2struct(data, names, 2);
end

function t = hevsize_read_table(text, source)
% A CSV table of the CLI (docs/reference/tables.md: a header line, "\n" line
% ends, shortest round-trip numbers, empty cell = no value, RFC 4180 quotes)
% as a MATLAB table, or in Octave as a struct array with one element per row.
% Columns: numbers as double (empty -> NaN, "inf" -> Inf), true/false as
% logical, the text columns (status, violations, phase, key, and any other
% column that does not parse as numbers) as char.
lines = regexp(text, '\n', 'split');
lines = lines(~cellfun(@isempty, lines));
if isempty(lines)
  error('hevsize:cliFailed', '%s: the CLI printed no CSV header', source);
end
names = hevsize_csv_line(lines{1});
rows = numel(lines) - 1;
cells = cell(rows, numel(names));
for r = 1:rows
  fields = hevsize_csv_line(lines{r + 1});
  if numel(fields) ~= numel(names)
    error('hevsize:cliFailed', '%s: line %d has %d cells, the header %d', source, r + 1, numel(fields), numel(names));
  end
  cells(r, :) = fields;
end
text_columns = {'status', 'violations', 'phase', 'key'};
columns = struct();
for c = 1:numel(names)
  column = cells(:, c);
  if any(strcmp(names{c}, text_columns))
    columns.(names{c}) = column;
  elseif ~isempty(column) && all(strcmp(column, 'true') | strcmp(column, 'false'))
    columns.(names{c}) = strcmp(column, 'true');
  else
    values = str2double(column);
    bad = isnan(values) & ~cellfun(@isempty, column) & ~strcmpi(column, 'nan');
    if any(bad)
      columns.(names{c}) = column;
    else
      columns.(names{c}) = reshape(values, [], 1);
    end
  end
end
t = hevsize_make_table(columns, rows);
end

function fields = hevsize_csv_line(line)
% One CSV line's cells (RFC 4180: "..." with "" for a quote).
if isempty(strfind(line, '"'))
  fields = regexp(line, ',', 'split');
  return;
end
fields = {};
cell_text = '';
quoted = false;
k = 1;
while k <= numel(line)
  ch = line(k);
  if quoted
    if ch == '"'
      if k < numel(line) && line(k + 1) == '"'
        cell_text(end + 1) = '"';
        k = k + 1;
      else
        quoted = false;
      end
    else
      cell_text(end + 1) = ch;
    end
  elseif ch == '"'
    quoted = true;
  elseif ch == ','
    fields{end + 1} = cell_text;
    cell_text = '';
  else
    cell_text(end + 1) = ch;
  end
  k = k + 1;
end
fields{end + 1} = cell_text;
end

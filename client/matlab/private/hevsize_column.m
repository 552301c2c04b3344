function v = hevsize_column(t, name)
% Column `name` of a table (MATLAB) or of a struct array (Octave) as a column
% vector (numbers) or cellstr (text).
if isstruct(t)
  if ~isfield(t, name)
    error('hevsize:badInput', 'the table has no column ''%s''', name);
  end
  if isempty(t)
    v = zeros(0, 1);
  elseif ischar(t(1).(name))
    v = {t.(name)}';
  else
    v = [t.(name)]';
  end
elseif (exist('istable', 'file') || exist('istable', 'builtin')) && istable(t)
  if ~any(strcmp(t.Properties.VariableNames, name))
    error('hevsize:badInput', 'the table has no column ''%s''', name);
  end
  v = t.(name);
else
  error('hevsize:badInput', 'expected a table or a struct array, got a %s', class(t));
end
end

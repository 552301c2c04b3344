function flags = hevsize_cycle_flags(cycles)
% The --cycle NAME[:WEIGHT] flags of `cycles`: [] or '' (the server's
% default, builtin), a name, a cell array of names, or a struct array with
% fields name and (optional) weight > 0.
flags = {};
if isempty(cycles)
  return;
end
if ischar(cycles)
  cycles = {cycles};
end
if iscell(cycles)
  for k = 1:numel(cycles)
    if ~ischar(cycles{k})
      error('hevsize:badInput', 'cycles{%d} must be a cycle name (char)', k);
    end
    flags(end + 1:end + 2) = {'--cycle', cycles{k}};
  end
  return;
end
if ~isstruct(cycles) || ~isfield(cycles, 'name')
  error('hevsize:badInput', 'cycles must be a name, a cell array of names or a struct array with fields name, weight');
end
for k = 1:numel(cycles)
  value = cycles(k).name;
  if isfield(cycles, 'weight') && ~isempty(cycles(k).weight)
    value = sprintf('%s:%.17g', value, cycles(k).weight);
  end
  flags(end + 1:end + 2) = {'--cycle', value};
end
end

function spec = hevsize_design_flag(design)
% The --design SPEC of a design: [] or 'baseline' -> 'baseline'; a char is
% passed as it is ('paper-optimum', 'motorp=1.2,i0=4'); a struct's fields
% are the design variables (mot_tor, mot_spd, motorp, vdscale, sscale,
% bat_num, bat_ah, i0, or the JSON names motTor, motSpd, batNum, batAh),
% each a finite real scalar printed with 17 significant digits (exact).
names = {'mot_tor', 'mot_spd', 'motorp', 'vdscale', 'sscale', 'bat_num', 'bat_ah', 'i0'};
json_names = {'motTor', 'motSpd', 'motorp', 'vdscale', 'sscale', 'batNum', 'batAh', 'i0'};
if isempty(design)
  spec = 'baseline';
  return;
end
if ischar(design)
  spec = design;
  return;
end
if ~isstruct(design) || ~isscalar(design)
  error('hevsize:badInput', 'design must be a scalar struct of design variables (%s) or a char spec, not a %s', ...
        strjoin(names, ', '), class(design));
end
given = fieldnames(design);
parts = {};
for k = 1:numel(given)
  i = find(strcmp(names, given{k}) | strcmp(json_names, given{k}), 1);
  if isempty(i)
    error('hevsize:badInput', 'design.%s is not a design variable; the variables are %s', given{k}, ...
          strjoin(names, ', '));
  end
  v = design.(given{k});
  if ~(isnumeric(v) && isreal(v) && isscalar(v) && isfinite(v))
    error('hevsize:badInput', 'design.%s must be a finite real number', given{k});
  end
  parts{end + 1} = sprintf('%s=%.17g', names{i}, double(v));
end
if isempty(parts)
  spec = 'baseline';
else
  spec = strjoin(parts, ',');
end
end

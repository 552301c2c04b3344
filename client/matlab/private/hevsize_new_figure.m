function fig = hevsize_new_figure(path)
% A new figure: invisible when it is written to `path`, else shown.
if isempty(path)
  fig = figure();
else
  fig = figure('visible', 'off');
end
end

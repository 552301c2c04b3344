function out = hevsize_finish_figure(fig, path)
% Writes `fig` to `path` (the format by extension: .png, .svg, .pdf, .eps)
% and closes it, returning the path; without a path returns the figure.
if isempty(path)
  out = fig;
  return;
end
[~, ~, ext] = fileparts(path);
devices = struct('png', '-dpng', 'svg', '-dsvg', 'pdf', '-dpdf', 'eps', '-depsc');
key = lower(strrep(ext, '.', ''));
if isempty(key) || ~isfield(devices, key)
  close(fig);
  error('hevsize:badInput', 'the figure path %s must end in .png, .svg, .pdf or .eps', path);
end
print(fig, devices.(key), '-r100', path);
close(fig);
out = path;
end

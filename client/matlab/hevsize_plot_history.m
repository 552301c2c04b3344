function out = hevsize_plot_history(evaluations, path, varargin)
%HEVSIZE_PLOT_HISTORY  A study's history: each evaluation's objective and the best so far.
%
%   fig  = hevsize_plot_history(t)              t = hevsize_evaluations(id)
%   fig  = hevsize_plot_history(id)             fetches hevsize_evaluations(id, ...)
%   path = hevsize_plot_history(t, 'history.png', ...)   (.png, .svg, .pdf, .eps)
%
%   x: the evaluation number (evaluation order: baseline, DOE, optimizer,
%   final check); y: the objective column (fuel [L/100 km], or TCO [$] for a
%   TCO study) of every OPTIMAL evaluation as a dot, and the best so far as a
%   line. The connection options of hevsize_options follow `path` when `id` is
%   given.
%
%   See also hevsize_evaluations, hevsize_watch.
if nargin < 2
  path = '';
end
if ischar(evaluations)
  evaluations = hevsize_evaluations(evaluations, varargin{:});
end
objective = hevsize_column(evaluations, 'objective');
fuel = hevsize_column(evaluations, 'l_per_100km');
feasible = ~isnan(objective);
if ~any(feasible)
  error('hevsize:badInput', 'hevsize_plot_history: no evaluation of the study is feasible (OPTIMAL)');
end
n = (1:numel(objective))';
best = objective;
best(~feasible) = Inf;
best = cummin_compat(best);
if isequaln(objective(feasible), fuel(feasible))
  label = 'fuel [L/100 km]';
else
  label = 'TCO [$]';
end
fig = hevsize_new_figure(path);
plot(n(feasible), objective(feasible), 'o', n(isfinite(best)), best(isfinite(best)), 'r-');
xlabel('evaluation [-]');
ylabel(label);
legend('evaluation', 'best so far');
title('study history');
grid on;
out = hevsize_finish_figure(fig, path);
end

function b = cummin_compat(v)
b = v;
for k = 2:numel(b)
  b(k) = min(b(k), b(k - 1));
end
end

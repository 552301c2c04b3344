function out = hevsize_plot_cycle(evaluation, path)
%HEVSIZE_PLOT_CYCLE  The drive cycle of an evaluation: speed [km/h] and gear over time [s].
%
%   fig  = hevsize_plot_cycle(e)             a new figure
%   path = hevsize_plot_cycle(e, 'cycle.png') written to a file (.png, .svg, .pdf, .eps;
%                                            an invisible figure, closed after)
%
%   e  an evaluation of hevsize_evaluate(..., 'Trajectory', true) (or its
%      trajectory table): the trajectory's speed_mps [m/s] (drawn in km/h) and
%      gear [-] (right axis) over time_s [s] on the first cycle.
%
%   Example:
%     e = hevsize_evaluate(struct(), 'builtin', 'Trajectory', true);
%     hevsize_plot_cycle(e, 'cycle.png');
%
%   See also hevsize_evaluate, hevsize_plot_operating_points.
if nargin < 2
  path = '';
end
t = hevsize_trajectory(evaluation, 'hevsize_plot_cycle');
time = hevsize_column(t, 'time_s');
fig = hevsize_new_figure(path);
subplot(2, 1, 1);
plot(time, 3.6 * hevsize_column(t, 'speed_mps'), 'b-');
ylabel('speed [km/h]');
title('drive cycle');
grid on;
subplot(2, 1, 2);
stairs(time, hevsize_column(t, 'gear'), 'k-');
xlabel('time [s]');
ylabel('gear [-]');
grid on;
out = hevsize_finish_figure(fig, path);
end

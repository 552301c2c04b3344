function out = hevsize_plot_operating_points(evaluation, path)
%HEVSIZE_PLOT_OPERATING_POINTS  The engine's operating points on its fuel map (BSFC contours).
%
%   fig  = hevsize_plot_operating_points(e)
%   path = hevsize_plot_operating_points(e, 'engine-map.png')   (.png, .svg, .pdf, .eps)
%
%   e  an evaluation of hevsize_evaluate(..., 'Trajectory', true) (or its
%      trajectory table).
%
%   Each stage with the engine on and a positive torque is a dot at engine speed
%   [rpm] (engine_speed_rad_s) x torque [N m] (engine_torque_nm), coloured by its
%   brake-specific fuel consumption BSFC [g/kWh] = 3.6e6 fuel_rate_g_s /
%   (engine_speed_rad_s engine_torque_nm). The fuel map below them is the BSFC
%   contours (same colours, the colour bar in g/kWh), interpolated
%   between the operating points (the API carries the trajectory, not the engine
%   model: the map covers the region the points span; the dashboard's and
%   `hevsize report`'s engine-map figure draws the model's whole map,
%   docs/reference/figures.md).
%
%   See also hevsize_evaluate, hevsize_plot_cycle.
if nargin < 2
  path = '';
end
t = hevsize_trajectory(evaluation, 'hevsize_plot_operating_points');
speed = hevsize_column(t, 'engine_speed_rad_s');
torque = hevsize_column(t, 'engine_torque_nm');
fuel = hevsize_column(t, 'fuel_rate_g_s');
on = speed > 0 & torque > 0 & fuel > 0;
if ~any(on)
  error('hevsize:badInput', 'hevsize_plot_operating_points: the engine never runs with positive torque on this trajectory');
end
rpm = speed(on) * 60 / (2 * pi);
torque = torque(on);
fuel = fuel(on);
bsfc = 3.6e6 * fuel ./ (speed(on) .* torque);
fig = hevsize_new_figure(path);
hold on;
% The map: BSFC over the region the points span (needs points that span an area).
[points, first] = unique([rpm, torque], 'rows');
if size(points, 1) >= 3 && rank([points, ones(size(points, 1), 1)]) == 3
  [x, y] = meshgrid(linspace(min(rpm), max(rpm), 60), linspace(min(torque), max(torque), 60));
  z = griddata(points(:, 1), points(:, 2), bsfc(first), x, y);
  contour(x, y, z, 10);
end
scatter(rpm, torque, 12, bsfc, 'filled');
colorbar();
hold off;
xlabel('engine speed [rpm]');
ylabel('engine torque [N m]');
title('engine operating points on the BSFC map [g/kWh]');
grid on;
out = hevsize_finish_figure(fig, path);
end

function t = hevsize_evaluations(id, varargin)
%HEVSIZE_EVALUATIONS  Every evaluation of a study, in evaluation order, as a table.
%
%   t = hevsize_evaluations(id)
%   t = hevsize_evaluations(id, 'Name', value, ...)   (the connection options of hevsize_options)
%
%   The evaluations table of `hevsize export ID --csv` (docs/reference/tables.md),
%   one row per evaluation: a table in MATLAB, a struct array (one element per
%   evaluation) in Octave. Columns:
%     mot_tor ... i0        the 8 design variables [-] (i0: final drive ratio)
%     status                'EVALUATION_STATUS_OPTIMAL', '..._INFEASIBLE', ...
%     objective             what the study minimized (l_per_100km, or tco_usd for a TCO study)
%     l_per_100km, fuel_g   fuel [L/100 km], [g]; NaN unless OPTIMAL
%     vehicle_mass_kg, battery_kg, motor_kg, inverter_kg, engine_kg   [kg]
%     battery_usd, motor_usd, engine_usd, retail_usd, tco_usd, fuel_cost_usd   [$]
%     c_doh, c_top_speed, c_accel, c_grade, c_cycle   scaled constraints (<= 0 holds)
%     violations, phase, iteration, grid_error_g [g], key, cache_hit (logical)
%   A missing number is NaN, a missing text ''. Numbers are exact (shortest
%   round-trip CSV).
%
%   See also hevsize_status, hevsize_plot_history.
if ~ischar(id) || isempty(id)
  error('hevsize:badInput', 'hevsize_evaluations: id must be a study id (char)');
end
conn = hevsize_parse_connection_only(varargin, 'hevsize_evaluations');
t = hevsize_read_table(hevsize_cli({'export', id, '--csv'}, conn, 0, false), 'hevsize export --csv');
end

function e = hevsize_evaluate(design, cycles, varargin)
%HEVSIZE_EVALUATE  One design on the server: its cached evaluation or a fresh DP run.
%
%   e = hevsize_evaluate(design)
%   e = hevsize_evaluate(design, cycles, 'Name', value, ...)
%
%   design  a struct whose fields are design variables; the ones it leaves out
%           are the baseline's (docs/reference/design-variables.md):
%             mot_tor  motor torque scale [-]          (baseline 1)
%             mot_spd  motor speed scale [-]           (baseline 1)
%             motorp   motor power scale [-]           (baseline 1)
%             vdscale  engine displacement scale [-]   (baseline 1)
%             sscale   engine speed scale [-]          (baseline 1)
%             bat_num  battery module count scale [-]  (baseline 1)
%             bat_ah   battery capacity scale [-]      (baseline 1)
%             i0       final drive ratio [-]           (baseline 4.769)
%           (the JSON names motTor, motSpd, batNum, batAh are accepted too, so
%           e.design of a result can be passed back), or [] / struct() for the
%           baseline, or a char spec 'baseline', 'paper-optimum', 'motorp=1.2,i0=4'.
%           Out of bounds: error hevsize:badInput naming the variable and its range.
%   cycles  [] (the server's default, builtin), a stored cycle name ('cwtvc'),
%           a cell array of names, or a struct array with fields name and
%           weight (> 0, default 1).
%
%   Options (and the connection options of hevsize_options):
%     'SocStep'       DP SOC grid spacing [-], range (0, 0.1]; default: the server's
%     'Controls'      DP motor-torque grid points, range [2, 1001]
%     'Beta'          DP shift penalty [g per gear change], range [0, 1000]
%     'MinSpanCells'  DP span refinement cells, range [0, 1000]; 0: the fixed grid
%     'Profile'       model profile: 'paper-2012' or 'hevsize-2026' (the server's default)
%     'PayloadKg'     payload [kg], range [0, 20000]; default 0
%     'Trajectory'    true: also the DP trajectory on the first cycle in e.trajectory
%                     (default false)
%
%   e is the DesignEvaluation as `hevsize evaluate --json` prints it (proto3 JSON
%   decoded, every number exact): e.status ('EVALUATION_STATUS_OPTIMAL', ...),
%   e.lPer100km [L/100 km], e.fuelG [g], e.constraints (struct array: name, value,
%   bound, ok, unit), e.cycles (per cycle: fuelG, lPer100km, distanceKm, shifts,
%   finalSoc), e.vehicleMassKg [kg], e.cost [$], e.tcoUsd [$], e.design, e.key.
%   Fields at their default (0, false, '') are left out: test with isfield.
%   With 'Trajectory', e.trajectory is the trajectory table
%   (docs/reference/tables.md: stage, time_s [s], speed_mps [m/s], gear, shift, soc,
%   engine_speed_rad_s [rad/s], engine_torque_nm [N m], motor_torque_nm [N m],
%   battery_power_w [W], fuel_rate_g_s [g/s], ...): a table in MATLAB, a struct
%   array (one element per stage) in Octave.
%
%   Errors: hevsize:badInput (a design, cycle or option refused), hevsize:serverError
%   (the server's message, e.g. an unknown cycle), hevsize:unreachable.
%
%   Example:
%     e = hevsize_evaluate(struct('motorp', 1.2, 'bat_num', 1.5), 'builtin', 'SocStep', 0.01);
%     fprintf('%.3f L/100 km\n', e.lPer100km);
%
%   See also hevsize_submit, hevsize_plot_cycle, hevsize_plot_operating_points, hevsize_options.
if nargin < 1
  design = [];
end
if nargin < 2
  cycles = [];
end
[conn, rest] = hevsize_connection(varargin);
opts = hevsize_function_options(struct('SocStep', [], 'Controls', [], 'Beta', [], 'MinSpanCells', [], ...
                                       'Profile', '', 'PayloadKg', [], 'Trajectory', false), rest, ...
                                'hevsize_evaluate');
args = [{'evaluate', '--design', hevsize_design_flag(design)}, hevsize_cycle_flags(cycles)];
numeric = {'SocStep', '--soc-step'; 'Controls', '--controls'; 'Beta', '--beta'; ...
           'MinSpanCells', '--min-span-cells'; 'PayloadKg', '--payload-kg'};
for k = 1:size(numeric, 1)
  v = opts.(numeric{k, 1});
  if ~isempty(v)
    if ~(isnumeric(v) && isreal(v) && isscalar(v) && isfinite(v))
      error('hevsize:badInput', 'hevsize_evaluate: %s must be a finite real number', numeric{k, 1});
    end
    args(end + 1:end + 2) = {numeric{k, 2}, sprintf('%.17g', v)};
  end
end
if ~isempty(opts.Profile)
  args(end + 1:end + 2) = {'--profile', opts.Profile};
end
trajectory_file = '';
if opts.Trajectory
  trajectory_file = [tempname(), '.csv'];
  args(end + 1:end + 2) = {'--trajectory', trajectory_file};
  cleanup = onCleanup(@() delete_if_present(trajectory_file));
end
e = hevsize_jsondecode(hevsize_cli(args, conn));
if opts.Trajectory
  e.trajectory = hevsize_read_table(fileread(trajectory_file), 'hevsize evaluate --trajectory');
end
end

function delete_if_present(path)
if exist(path, 'file')
  delete(path);
end
end

% The toolbox against the real server (run by run_octave.py, CTest
% client_matlab_test_hevsize_toolbox): $HEVSIZE_SERVER a plain server,
% $HEVSIZE_TEST_TOKEN_SERVER one with --tokens accepting $HEVSIZE_TEST_TOKEN,
% $HEVSIZE_CLI the client, the current directory a scratch directory.
% Each check errors on failure (expect_error.m: an error with an id and a
% message fragment); the last line is PASS.

cli = getenv('HEVSIZE_CLI');
server = getenv('HEVSIZE_SERVER');
hevsize_options('reset');

% 1. The baseline, bit for bit what `hevsize evaluate --json` prints.
e = hevsize_evaluate(struct(), 'builtin', 'SocStep', 0.01);
[status, text] = system(sprintf('''%s'' --json evaluate --soc-step 0.01 2>/dev/null', cli));
assert(status == 0, 'the CLI failed: %s', text);
% retailUsd 29894.399999999998 is one that Octave's own jsondecode reads 1 ulp
% off (29894.400000000001); the toolbox parses every number exactly.
values = {e.fuelG, e.lPer100km, e.tcoUsd, e.cost.retailUsd, e.cycles(1).finalSoc, e.cycles(1).distanceKm};
names = {'fuelG', 'lPer100km', 'tcoUsd', 'retailUsd', 'finalSoc', 'distanceKm'};
for k = 1:numel(names)
  literal = regexp(text, ['"', names{k}, '": ([-+0-9.eE]+)'], 'tokens', 'once');
  printed = str2double(literal{1});
  assert(typecast(values{k}, 'uint64') == typecast(printed, 'uint64'), '%s: %.17g vs the CLI''s %s', ...
         names{k}, values{k}, literal{1});
end
assert(strcmp(e.status, 'EVALUATION_STATUS_OPTIMAL'));
assert(e.design.i0 == 4.769 && e.design.motorp == 1);  % the baseline (4.769: the final drive)
% 5 constraints (doh, top speed, acceleration, grade, cycle) as one struct array;
% cycle's value 0 is left out of the JSON, hence [].
assert(isstruct(e.constraints) && numel(e.constraints) == 5, 'constraints: %d', numel(e.constraints));
assert(strcmp(e.constraints(1).name, 'doh') && e.constraints(1).bound == 0.4);
assert(isempty(e.constraints(5).value));
% The result's design goes back in (JSON names) and is the same evaluation.
again = hevsize_evaluate(e.design, [], 'SocStep', 0.01);
assert(strcmp(again.key, e.key) && again.fuelG == e.fuelG);

% 2. A design with a variable set (the rest the baseline's): motorp 0.9 is
% another feasible design; motorp 1.2 raises the degree of hybridization past
% its bound 0.4, an infeasible design is a result, not an error.
d = hevsize_evaluate(struct('motorp', 0.9), [], 'SocStep', 0.01);
assert(d.design.motorp == 0.9 && d.design.i0 == 4.769 && ~strcmp(d.key, e.key));
assert(strcmp(d.status, 'EVALUATION_STATUS_OPTIMAL'));
bad = hevsize_evaluate(struct('motorp', 1.2), [], 'SocStep', 0.01);
assert(strcmp(bad.status, 'EVALUATION_STATUS_PERFORMANCE_INFEASIBLE') && ~isempty(strfind(bad.message, 'doh')));

% 3. Errors name what is wrong.
expect_error(@() hevsize_evaluate(struct('motorpp', 1)), 'hevsize:badInput', 'design.motorpp is not a design variable');
expect_error(@() hevsize_evaluate(struct('bat_ah', 9)), 'hevsize:badInput', 'bat_ah = 9 is outside its bounds [0.5, 3]');
expect_error(@() hevsize_evaluate([], [], 'SocStepp', 0.01), 'hevsize:badInput', 'unknown option ''SocStepp''');
expect_error(@() hevsize_evaluate([], 'no-such-cycle'), 'hevsize:serverError', 'INVALID_ARGUMENT');
expect_error(@() hevsize_status('no-such-study'), 'hevsize:serverError', 'NOT_FOUND: study ''no-such-study'' does not exist');
expect_error(@() hevsize_submit(struct('doeSizee', 4)), 'hevsize:badInput', 'spec: not a valid hevsize.v1.StudySpec');
expect_error(@() hevsize_status('x', 'Server', '127.0.0.1:1', 'Timeout', 0.5), 'hevsize:unreachable', 'UNAVAILABLE');
expect_error(@() hevsize_status('x', 'Cli', '/nonexistent/hevsize'), 'hevsize:cliNotFound', '/nonexistent/hevsize');

% 4. A small study: baseline + 4 DOE points (5 evaluations), SOC step 0.01.
spec = struct('name', 'octave', 'cycles', 'builtin', 'doeSize', 4, 'maxEvaluations', 8, ...
              'dp', struct('socStep', 0.01));
submitted = hevsize_submit(spec, 'RequestId', 'octave-test');
assert(~isempty(submitted.id) && submitted.spec.doeSize == 4 && submitted.spec.dp.socStep == 0.01);
same = hevsize_submit(spec, 'RequestId', 'octave-test');  % idempotent by request id
assert(strcmp(same.id, submitted.id));
study = hevsize_watch(submitted.id);
assert(strcmp(study.state, 'STUDY_STATE_SUCCEEDED'), 'state %s', study.state);
assert(study.progress.done == 5 && study.result.counts.evaluated == 5);
status = hevsize_status(submitted.id);
assert(strcmp(status.state, 'STUDY_STATE_SUCCEEDED') && status.progress.lastSequence == study.progress.lastSequence);
% The baseline of the study is the evaluation of step 1 (the same grid and cycle).
assert(status.result.baseline.fuelG == e.fuelG);

% 5. Its evaluations: 5 rows, the evaluations table's columns in order.
t = hevsize_evaluations(submitted.id);
[~, header] = system(sprintf('''%s'' export %s --csv 2>/dev/null | head -1', cli, submitted.id));
columns = strsplit(strtrim(header), ',');
assert(isequal(columns(1:9), {'mot_tor', 'mot_spd', 'motorp', 'vdscale', 'sscale', 'bat_num', 'bat_ah', 'i0', 'status'}));
assert(isequal(fieldnames(t)', columns));
assert(numel(t) == 5, 'rows: %d', numel(t));
assert(t(1).i0 == 4.769 && strcmp(t(1).status, 'EVALUATION_STATUS_OPTIMAL') && t(1).fuel_g == e.fuelG);
assert(strcmp(t(1).phase, 'STUDY_PHASE_BASELINE') && islogical(t(1).cache_hit));
assert(all(isnan([t(~strcmp({t.status}, 'EVALUATION_STATUS_OPTIMAL')).fuel_g])));

% 6. The trajectory and the plots, to PNG files.
traj = hevsize_evaluate(struct(), [], 'SocStep', 0.01, 'Trajectory', true);
[~, lines] = system(sprintf('''%s'' evaluate --soc-step 0.01 --trajectory cli.csv >/dev/null 2>&1; wc -l < cli.csv', cli));
assert(numel(traj.trajectory) == str2double(lines) - 1, 'trajectory rows %d', numel(traj.trajectory));
assert(traj.trajectory(1).time_s == 0 && traj.trajectory(2).time_s == 1);
assert(strcmp(hevsize_plot_cycle(traj, 'cycle.png'), 'cycle.png'));
hevsize_plot_operating_points(traj, 'engine-map.png');
hevsize_plot_history(submitted.id, 'history.png');
for f = {'cycle.png', 'engine-map.png', 'history.png'}
  fid = fopen(f{1}, 'r');
  magic = fread(fid, 8)';
  fclose(fid);
  assert(isequal(magic, [137 80 78 71 13 10 26 10]), '%s is not a PNG', f{1});
end
expect_error(@() hevsize_plot_cycle(e, 'x.png'), 'hevsize:badInput', '''Trajectory'', true');
expect_error(@() hevsize_plot_cycle(traj, 'x.gif'), 'hevsize:badInput', 'must end in .png');

% 7. Tokens: the secured server refuses a call without one; 'Token' and
% 'TokenFile' reach it (NOT_FOUND: authenticated); $HEVSIZE_TOKEN is left as it was.
secured = getenv('HEVSIZE_TEST_TOKEN_SERVER');
token = getenv('HEVSIZE_TEST_TOKEN');
expect_error(@() hevsize_status('x', 'Server', secured), 'hevsize:serverError', 'UNAUTHENTICATED');
expect_error(@() hevsize_status('x', 'Server', secured, 'Token', token), 'hevsize:serverError', 'NOT_FOUND');
assert(isempty(getenv('HEVSIZE_TOKEN')));
fid = fopen('token.txt', 'w');
fprintf(fid, '%s\n', token);
fclose(fid);
hevsize_options('Server', secured, 'TokenFile', 'token.txt');  % session defaults
expect_error(@() hevsize_status('x'), 'hevsize:serverError', 'NOT_FOUND');
ok = hevsize_evaluate(struct(), [], 'SocStep', 0.01);
assert(ok.fuelG == e.fuelG);
hevsize_options('reset');
expect_error(@() hevsize_status('x', 'Server', secured), 'hevsize:serverError', 'UNAUTHENTICATED');

disp('PASS');

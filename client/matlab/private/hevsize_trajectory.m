function t = hevsize_trajectory(evaluation, caller)
% The trajectory table of an evaluation of hevsize_evaluate(..., 'Trajectory', true),
% or the table itself; an error naming `caller` and the fix otherwise.
if isstruct(evaluation) && isscalar(evaluation) && isfield(evaluation, 'trajectory')
  t = evaluation.trajectory;
elseif isstruct(evaluation) && isfield(evaluation, 'time_s')
  t = evaluation;
elseif (exist('istable', 'file') || exist('istable', 'builtin')) && istable(evaluation)
  t = evaluation;
elseif isstruct(evaluation) && isfield(evaluation, 'status')
  error('hevsize:badInput', '%s: the evaluation has no trajectory; use hevsize_evaluate(..., ''Trajectory'', true)', ...
        caller);
else
  error('hevsize:badInput', '%s: expected an evaluation of hevsize_evaluate(..., ''Trajectory'', true)', caller);
end
if isempty(hevsize_column(t, 'time_s'))
  error('hevsize:badInput', ['%s: the trajectory is empty (only a feasible design, status ', ...
                             'EVALUATION_STATUS_OPTIMAL, has one)'], caller);
end
end

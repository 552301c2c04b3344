function study = hevsize_status(id, varargin)
%HEVSIZE_STATUS  A study's state, progress and, once finished, its result.
%
%   study = hevsize_status(id)
%   study = hevsize_status(id, 'Name', value, ...)   (the connection options of hevsize_options)
%
%   id     the study id (char), as hevsize_submit returned it.
%   study  the Study as `hevsize status --json` prints it:
%            study.state     'STUDY_STATE_QUEUED' | '..._RUNNING' | '..._SUCCEEDED' | '..._FAILED' | '..._CANCELLED'
%            study.progress  done, planned (evaluations), phase, iteration,
%                            bestLPer100km [L/100 km], elapsedS [s], etaS [s]
%            study.result    (finished) baseline and optimum (DesignEvaluation:
%                            lPer100km [L/100 km], fuelG [g], tcoUsd [$], design),
%                            counts, table3, evaluations (the study's points)
%          Fields at their default (0, false, '') are left out: test with isfield.
%
%   An unknown id: error hevsize:serverError ('hevsize: NOT_FOUND: ...').
%
%   See also hevsize_watch, hevsize_evaluations, hevsize_submit.
if ~ischar(id) || isempty(id)
  error('hevsize:badInput', 'hevsize_status: id must be a study id (char)');
end
conn = hevsize_parse_connection_only(varargin, 'hevsize_status');
study = hevsize_jsondecode(hevsize_cli({'status', id}, conn));
end

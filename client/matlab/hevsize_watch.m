function study = hevsize_watch(id, varargin)
%HEVSIZE_WATCH  Waits for a study to finish and returns it with its result.
%
%   study = hevsize_watch(id)
%   study = hevsize_watch(id, 'Name', value, ...)   (the connection options of hevsize_options)
%
%   Runs `hevsize watch ID --json`: follows the study's event stream until it
%   finishes, resuming a lost stream from the last event (it gives up after 60 s
%   without a new event: error hevsize:unreachable). No deadline: a study may
%   run for hours.
%
%   study  the finished Study, as hevsize_status returns it (state, progress,
%          result with baseline, optimum, table3; numbers in the units of
%          hevsize_status).
%   A study that ends FAILED or CANCELLED: error hevsize:studyFailed with its
%   state and message. An unknown id: hevsize:serverError (NOT_FOUND).
%
%   See also hevsize_submit, hevsize_status, hevsize_evaluations.
if ~ischar(id) || isempty(id)
  error('hevsize:badInput', 'hevsize_watch: id must be a study id (char)');
end
conn = hevsize_parse_connection_only(varargin, 'hevsize_watch');
[out, status] = hevsize_cli({'watch', id}, conn, [0, 3]);
study = hevsize_jsondecode(out);
if status == 3
  message = '';
  if isfield(study, 'message')
    message = [': ', study.message];
  end
  error('hevsize:studyFailed', 'study %s ended %s%s', id, study.state, message);
end
end

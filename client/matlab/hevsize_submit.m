function study = hevsize_submit(spec, varargin)
%HEVSIZE_SUBMIT  Queues a sizing study on the server and returns it (state QUEUED or later).
%
%   study = hevsize_submit(spec)
%   study = hevsize_submit(spec, 'RequestId', id, 'Name', value, ...)
%
%   spec  a struct in the study spec's JSON form (docs/reference/study-spec.md,
%         lowerCamelCase names), e.g.
%           spec = struct('name', 'octave', 'doeSize', 8, 'maxIterations', 3, ...
%                         'cycles', {{struct('name', 'builtin')}}, ...
%                         'dp', struct('socStep', 0.01));
%         or the JSON text itself (char). Lists (cycles, variables) are cell
%         arrays of structs (jsonencode writes a 1x1 struct as an object, not a
%         list); a struct or a name for cycles is wrapped in a list here.
%         Units as in the spec: doeSize, maxIterations, maxEvaluations are
%         counts; dp.socStep [-]; cost figures [$]; payloadKg [kg].
%         An unknown field or a value out of range: error hevsize:badInput
%         naming the field and the bound.
%
%   Options (and the connection options of hevsize_options):
%     'RequestId'  1 to 128 characters: submitting again with the same id returns
%                  the first study (idempotent); default: a new random id.
%
%   study is the Study as `hevsize submit --json` prints it: study.id (char),
%   study.state ('STUDY_STATE_QUEUED', ...), study.spec (with the server's
%   defaults filled in), study.progress. Then hevsize_watch(study.id).
%
%   See also hevsize_watch, hevsize_status, hevsize_evaluations.
[conn, rest] = hevsize_connection(varargin);
opts = hevsize_function_options(struct('RequestId', ''), rest, 'hevsize_submit');
if isstruct(spec) && isscalar(spec)
  if isfield(spec, 'cycles') && (ischar(spec.cycles) || isstruct(spec.cycles))
    c = spec.cycles;
    if ischar(c)
      c = struct('name', c);
    end
    spec.cycles = num2cell(c(:))';
  end
  text = jsonencode(spec);
elseif ischar(spec)
  text = spec;
else
  error('hevsize:badInput', 'hevsize_submit: spec must be a scalar struct or JSON text, not a %s', class(spec));
end
spec_file = [tempname(), '.json'];
fid = fopen(spec_file, 'w');
if fid < 0
  error('hevsize:badInput', 'hevsize_submit: cannot write the spec to %s', spec_file);
end
fwrite(fid, text);
fclose(fid);
cleanup = onCleanup(@() delete(spec_file));
args = {'submit', spec_file};
if ~isempty(opts.RequestId)
  args(end + 1:end + 2) = {'--request-id', opts.RequestId};
end
try
  out = hevsize_cli(args, conn);
catch err
  % The CLI names the temporary file; the caller knows it as the spec.
  error(err.identifier, '%s', strrep(err.message, spec_file, 'spec'));
end
study = hevsize_jsondecode(out);
end

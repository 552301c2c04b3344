function [out, status] = hevsize_cli(args, conn, ok_status, json)
% Runs `hevsize --json [connection flags] ARGS...` and returns its stdout
% (json = false: without --json, for `export --csv`).
%
% args: a cell array of char (the command, its flags and arguments; quoted for
% the POSIX shell here); conn: the connection options (hevsize_options).
% ok_status: exit codes returned rather than raised (default 0). Any other
% exit code becomes an error with the CLI's message ("hevsize: CODE: the
% server's message"), by the CLI's exit codes (docs/reference/errors.md):
%   2 hevsize:badInput     a flag, a file or a value the CLI refused
%   3 hevsize:studyFailed  the watched study ended FAILED or CANCELLED
%   4 hevsize:serverError  the server answered an error (NOT_FOUND, INVALID_ARGUMENT, ...)
%   5 hevsize:unreachable  UNAVAILABLE / DEADLINE_EXCEEDED after the retries
%   hevsize:cliNotFound    the executable cannot be run (127, 126)
%   hevsize:cliFailed      any other exit code
if nargin < 3
  ok_status = 0;
end
if nargin < 4
  json = true;
end
cli = conn.Cli;
if isempty(cli)
  cli = getenv('HEVSIZE_CLI');
end
if isempty(cli)
  cli = 'hevsize';
end
flags = {};
if json
  flags = {'--json'};
end
pairs = {'Server', '--server'; 'TokenFile', '--token-file'; 'TlsCa', '--tls-ca'; 'TlsCert', '--tls-cert'; ...
         'TlsKey', '--tls-key'};
for k = 1:size(pairs, 1)
  v = conn.(pairs{k, 1});
  if ~isempty(v)
    flags(end + 1:end + 2) = {pairs{k, 2}, v};
  end
end
if ~isempty(conn.Timeout)
  flags(end + 1:end + 2) = {'--timeout', sprintf('%.17g', conn.Timeout)};
end
words = [{cli}, flags, args];
quoted = cellfun(@hevsize_shell_quote, words, 'UniformOutput', false);
out_file = [tempname(), '.out'];
err_file = [tempname(), '.err'];
cleanup = onCleanup(@() hevsize_delete_files({out_file, err_file}));
command = sprintf('%s >%s 2>%s', strjoin(quoted, ' '), hevsize_shell_quote(out_file), hevsize_shell_quote(err_file));

% The token reaches the CLI through its environment for this call only.
token_set = ~isempty(conn.Token);
if token_set
  previous = getenv('HEVSIZE_TOKEN');
  setenv('HEVSIZE_TOKEN', conn.Token);
  restore = onCleanup(@() setenv('HEVSIZE_TOKEN', previous));
end
status = system(command);
if token_set
  clear restore;
end
out = hevsize_read_text(out_file);
err = strtrim(hevsize_read_text(err_file));
if any(status == ok_status)
  return;
end
msg = strrep(err, sprintf('\n'), ' ');
if isempty(msg)
  msg = sprintf('%s exited with status %d', cli, status);
end
switch status
  case 2
    id = 'hevsize:badInput';
  case 3
    id = 'hevsize:studyFailed';
  case 4
    id = 'hevsize:serverError';
  case 5
    id = 'hevsize:unreachable';
  case {126, 127}
    id = 'hevsize:cliNotFound';
    msg = sprintf(['cannot run the hevsize client ''%s'' (exit %d: %s); build the CMake target hevsize ', ...
                   'and set hevsize_options(''Cli'', PATH) or $HEVSIZE_CLI'], cli, status, msg);
  otherwise
    id = 'hevsize:cliFailed';
end
error(id, '%s', msg);
end

function text = hevsize_read_text(path)
text = '';
if exist(path, 'file')
  text = fileread(path);
end
end

function hevsize_delete_files(paths)
for k = 1:numel(paths)
  if exist(paths{k}, 'file')
    delete(paths{k});
  end
end
end

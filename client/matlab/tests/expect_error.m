function expect_error(f, id, fragment)
% Calls f() and checks that it raises the error `id` whose message contains
% `fragment`; an error of its own otherwise.
try
  f();
catch err
  assert(strcmp(err.identifier, id), 'expected %s, got %s: %s', id, err.identifier, err.message);
  assert(~isempty(strfind(err.message, fragment)), 'message "%s" lacks "%s"', err.message, fragment);
  return;
end
error('test:noError', 'expected error %s (%s), got none', id, fragment);
end

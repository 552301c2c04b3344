function conn = hevsize_parse_connection_only(args, caller)
% The connection options of a function that takes no others.
[conn, rest] = hevsize_connection(args);
hevsize_function_options(struct(), rest, caller);
end

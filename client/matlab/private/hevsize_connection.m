function [conn, rest] = hevsize_connection(args)
% The connection options of one call: the defaults of hevsize_options
% overridden by the connection names in the name/value list `args`; the other
% pairs are returned in `rest` for the calling function.
[conn, rest] = hevsize_parse_options(hevsize_options(), args);
end

function q = hevsize_shell_quote(s)
% `s` as one word of the POSIX shell: in single quotes, each ' as '\''.
q = ['''', strrep(s, '''', '''\'''''), ''''];
end

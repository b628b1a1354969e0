# The size limits of DESIGN.md, for rustfmt-formatted Rust (POSIX awk): prints each file of
# more than MAX_FILE lines and each function of more than MAX_FN lines. A `fn` line opens a
# function (a declaration ending in `;` does not), which ends at the first later line that is
# its indentation followed by `}`.
FNR == 1 { open = "" }
{
    if (open == "" && $0 ~ /^[ \t]*(pub(\([a-z]+\))? )?(const )?(async )?(unsafe )?fn [A-Za-z_0-9]+/ && $0 !~ /;[ \t]*$/) {
        open = FNR
        match($0, /^[ \t]*/)
        indent = substr($0, 1, RLENGTH)
        name = $0
        sub(/^[ \t]*/, "", name)
        # A function on one line closes where it opens.
        if ($0 ~ /\}[ \t]*$/) open = ""
        next
    }
    if (open != "" && ($0 == indent "}" || $0 == indent "})")) {
        n = FNR - open + 1
        if (n > MAX_FN) printf "%s:%d: a function of %d lines (at most %d): %s\n", FILENAME, open, n, MAX_FN, name
        open = ""
    }
    lines[FILENAME] = FNR
}
END {
    for (f in lines) if (lines[f] > MAX_FILE) printf "%s: %d lines (at most %d)\n", f, lines[f], MAX_FILE
}

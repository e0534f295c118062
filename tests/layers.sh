#!/bin/sh
# tests/layers.sh SOURCE_DIR BINARY_DIR: the layers of docs/architecture.md
# hold. Fails, naming each break, on
#  - an include that goes up a layer (core < physics < space < step < bed <
#    io < viz < cli; include/tangle.h, the public face, is below them all),
#    or that is written with "../" or names no file;
#  - an include, from another folder, of a header marked "Private to this
#    folder";
#  - a call up a layer: an object of the libraries or the CLI that uses a
#    tg_ name defined in a higher layer (nm);
#  - a circle of files: files that include or call each other, directly or
#    round a loop (the includes and the calls taken together);
#  - a tg_<module>_* name defined outside that module (nm: tg_grid_* only in
#    grid.c; a module is any file's base name, and foo_base.c counts as
#    foo's);
#  - two library or CLI sources of one base name (objects are matched to
#    sources by it).
# tests/layers.allow lists the breaks known and not yet mended, one a line,
# as this script prints them; a listed break that is gone fails too, so
# that the list only shrinks.
set -eu
src=$1
bin=$2
cd "$src"
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT

find src viz cli include -name '*.[ch]' | sort > "$tmp/files"
while read -r f; do
    sed -n 's/^[[:space:]]*#[[:space:]]*include[[:space:]]*"\([^"]*\)".*/\1/p' "$f" |
        while read -r i; do printf '%s %s\n' "$f" "$i"; done
done < "$tmp/files" > "$tmp/inc"
grep -l 'Private to this folder' $(grep '\.h$' "$tmp/files") > "$tmp/private" 2>/dev/null || true

# objects: the engine, the pictures and the CLI
objs="$bin/libtangle.a $bin/libtangle_viz.a $(find "$bin/CMakeFiles/tangle_cli.dir" -name '*.o' | sort)"
for o in $objs; do
    [ -f "$o" ] || { echo "FAIL no such object: $o"; exit 1; }
done
# "member symbol" lines; a member is an object's base name less .o
nm -A -g --defined-only $objs 2>/dev/null | awk '$2 ~ /^[TDBRC]$/ || NF == 3 {
    n = split($1, p, ":"); m = p[n - 1]; if (m == "") m = p[1]
    sub(/.*\//, "", m); sub(/\.o$/, "", m); print m, $NF }' > "$tmp/def"
nm -A -u $objs 2>/dev/null | awk '{
    n = split($1, p, ":"); m = p[n - 1]; if (m == "") m = p[1]
    sub(/.*\//, "", m); sub(/\.o$/, "", m); print m, $NF }' > "$tmp/undef"

allow=tests/layers.allow
[ -f "$allow" ] || : > "$tmp/none"
awk -v FILES="$tmp/files" -v INC="$tmp/inc" -v PRIV="$tmp/private" -v DEF="$tmp/def" \
    -v UNDEF="$tmp/undef" -v ALLOW="$( [ -f "$allow" ] && echo "$allow" || echo "$tmp/none")" '
function dir(p) { sub(/\/[^\/]*$/, "", p); return p }
function base(p) { sub(/.*\//, "", p); sub(/\.[^.]*$/, "", p); return p }
# the module of a file: its path less .c or .h, and foo_base.c, foo_x86v3.c ...
# (one kernel compiled at several levels) belong to foo
function module(p,   q) {
    sub(/\.[ch]$/, "", p); q = p; sub(/_(base|x86v[0-9])$/, "", q)
    return ((q ".h") in F || (q ".c") in F) ? q : p
}
function layer(p,   a) { split(p, a, "/"); return a[1] == "src" ? a[2] : a[1] }
function rank(p) { return (layer(p) in R) ? R[layer(p)] : -1 }
function resolve(f, i,   c) {
    c = dir(f) "/" i; if (c in F) return c
    c = "src/" i; if (c in F) return c
    c = "include/" i; if (c in F) return c
    if (f ~ /^cli\//) {  # the CLI include folders (CMakeLists.txt)
        c = "viz/" i; if (c in F) return c
        c = "src/io/" i; if (c in F) return c
    }
    return ""
}
function brk(s) { if (!(s in seen)) { seen[s] = 1; out[++nout] = s } }
function edge(a, b) { if (a != b && !((a, b) in E)) { E[a, b] = 1; adj[a] = adj[a] " " b } }
function tarjan(v,   n, k, w, s, list) {
    idx[v] = low[v] = ++counter; stack[++sp] = v; on[v] = 1
    n = split(adj[v], s, " ")
    for (k = 1; k <= n; k++) {
        w = s[k]
        if (!(w in idx)) { tarjan(w); if (low[w] < low[v]) low[v] = low[w] }
        else if (on[w] && idx[w] < low[v]) low[v] = idx[w]
    }
    if (low[v] == idx[v]) {
        list = ""; k = 0
        do { w = stack[sp--]; on[w] = 0; memb[++k] = w } while (w != v)
        if (k > 1) { sortm(k); for (n = 1; n <= k; n++) list = list " " memb[n]; brk("circle" list) }
    }
}
function sortm(k,   i, j, t) {
    for (i = 2; i <= k; i++) { t = memb[i]; for (j = i - 1; j >= 1 && memb[j] > t; j--) memb[j + 1] = memb[j]; memb[j + 1] = t }
}
BEGIN {
    R["include"] = 0; R["core"] = 1; R["physics"] = 2; R["space"] = 3; R["step"] = 4
    R["bed"] = 5; R["io"] = 6; R["viz"] = 7; R["cli"] = 8
    while ((getline f < FILES) > 0) {
        F[f] = 1; MOD[base(f)] = 1
        if (f ~ /\.c$/) {
            if (base(f) in SRC) brk("name " base(f) " " SRC[base(f)] " " f)
            SRC[base(f)] = f
        }
        if (rank(f) < 0) brk("folder " f)
    }
    while ((getline l < PRIV) > 0) P[l] = 1
    while ((getline l < INC) > 0) {
        split(l, a, " "); f = a[1]; i = a[2]
        if (i ~ /\.\.\//) { brk("dotdot " f " " i); continue }
        t = resolve(f, i)
        if (t == "") { brk("unknown " f " " i); continue }
        if ((t in P) && dir(t) != dir(f)) brk("private " f " " t)
        if (rank(t) > rank(f)) brk("up " module(f) " " module(t))
        if (t !~ /^include\//) edge(module(f), module(t))
    }
    while ((getline l < DEF) > 0) {
        split(l, a, " "); m = a[1]; s = a[2]
        if (s !~ /^tg_/) continue
        sub(/\.c$/, "", m)
        if (!(m in SRC)) continue  # generated (quick_ini.c, commit.c)
        D[s] = SRC[m]
        x = s; sub(/^tg_/, "", x); sub(/_.*/, "", x)
        if ((x in MOD) && m != x && index(m, x "_") != 1) brk("prefix " s " " SRC[m])
    }
    while ((getline l < UNDEF) > 0) {
        split(l, a, " "); m = a[1]; s = a[2]
        sub(/\.c$/, "", m)
        if (!(m in SRC) || !(s in D)) continue
        f = SRC[m]; t = D[s]
        if (rank(t) > rank(f)) brk("up " module(f) " " module(t))
        edge(module(f), module(t))
    }
    for (k in adj) if (!(k in idx)) tarjan(k)
    while ((getline l < ALLOW) > 0) {
        sub(/[ \t]*#.*/, "", l); if (l == "") continue
        A[l] = 1
    }
    bad = 0; nal = 0
    for (k = 1; k <= nout; k++)
        if (!(out[k] in A)) { print "FAIL " out[k]; bad = 1 }
        else { print "allowed " out[k]; nal++ }
    for (l in A) if (!(l in seen)) { print "FAIL mended, take it off " ALLOW ": " l; bad = 1 }
    print (bad ? "layers: broken" : "layers: kept") " (" nout + 0 " breaks found, " nal + 0 " of them allowed)"
    exit bad
}'

#!/bin/sh
# End to end: the Makefile as a user meets it.  `make` (the default goal)
# builds nothing that needs a test package (no test or benchmark source,
# no libvterm, Criterion, GMP or ncurses: `tools/deps.sh run` is enough),
# seen in what `make -n -B` would run; and `make run` in a real terminal
# (tmux), stopped with Ctrl-C, stops the server cleanly and exits 0
# without a make error (tools/run.sh).  The server it runs must already be
# built (`make -q`): this test never rebuilds it with other flags.
# Bounded: every wait gives up after a few seconds; its own tmux server.
set -eu
build=${W3D_BUILD:-build}
dir=$(mktemp -d)
sock="w3d-e2e-make-$$"
cleanup() {
    tmux -L "$sock" kill-server 2>/dev/null || true
    rm -rf "$dir"
}
trap cleanup EXIT
fail() { echo "e2e: FAIL: $*" >&2; cat "$dir/out" >&2 2>/dev/null || true
         exit 1; }
# The recipes below must not see the make that runs this test.
unset MAKEFLAGS MFLAGS MAKELEVEL || true

make -n -B BUILD="$dir/dry" >"$dir/dry.txt" 2>&1 || fail "make -n: $(cat "$dir/dry.txt")"
grep -q 'w3d-server' "$dir/dry.txt" || fail "make would not build w3d-server"
if grep -E 'tests/|bench/|vterm|criterion|-lgmp|curses' "$dir/dry.txt" >"$dir/bad"; then
    fail "make would build test code: $(head -n 3 "$dir/bad")"
fi
echo "e2e: make builds only what the run packages allow ($(wc -l <"$dir/dry.txt") commands)"

make -q BUILD="$build" "$build/w3d-server" ||
    fail "$build/w3d-server is not up to date: build it first"
tmux -L "$sock" new-session -d -s e2e -x 100 -y 30 \
    "make --no-print-directory run BUILD='$build' PORT=0 SSH_PORT=0 \
       2>'$dir/out'; echo \"exit \$?\" >'$dir/status'; sleep 60"
i=0
until grep -q 'listening on' "$dir/out" 2>/dev/null; do
    i=$((i + 1)); [ $i -gt 100 ] && fail "make run: no server"; sleep 0.1
done
sleep 0.5   # run.sh's terminal settings are in place
tmux -L "$sock" send-keys -t e2e C-c
i=0
until [ -s "$dir/status" ]; do
    i=$((i + 1)); [ $i -gt 100 ] && fail "make run: no exit status after Ctrl-C (still running, or the SIGINT took its shell too)"
    sleep 0.1
done
[ "$(cat "$dir/status")" = "exit 0" ] || fail "make run: $(cat "$dir/status")"
grep -q 'make.*\*\*\*' "$dir/out" && fail "make run: a make error"
echo "e2e: make run stopped with Ctrl-C exits 0"

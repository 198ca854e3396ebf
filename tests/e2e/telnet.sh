#!/bin/sh
# End to end with a real client: inetutils telnet running in tmux against
# w3d-server.  Keys are typed with `tmux send-keys`; the screen is read with
# `tmux capture-pane`.  It must show the view in the look of each
# terminal after the name prompt, tell one player of the other by name,
# react to W and quit on Q, y.
# Bounded: every wait gives up after a few seconds.  Uses its own tmux
# server (-L) so it never touches anyone's tmux sessions.
set -eu
build=${W3D_BUILD:-build}
log=$(mktemp)
sock="w3d-e2e-$$"
pid=
cleanup() {
    tmux -L "$sock" kill-server 2>/dev/null || true
    [ -n "$pid" ] && kill "$pid" 2>/dev/null || true
    rm -f "$log"
}
trap cleanup EXIT
fail() { echo "e2e: FAIL: $*" >&2; echo "--- screen ---" >&2; screen >&2 || true
         echo "--- server log ---" >&2; cat "$log" >&2; exit 1; }
screen() { tmux -L "$sock" capture-pane -p -t e2e; }
# wait_for PATTERN: until the screen matches (grep -E), at most 10 s
wait_for() {
    i=0
    while ! screen 2>/dev/null | grep -Eq "$1"; do
        i=$((i + 1)); [ $i -gt 100 ] && return 1; sleep 0.1
    done
}
stats() { screen | grep -Eo 'X=[0-9.]+ Y=[0-9.]+' | head -n 1; }

"$build/w3d-server" --bind 127.0.0.1 --port 0 --ssh-port 0 --seed 1 \
    --map tests/integration/maps/room.map 2>"$log" &
pid=$!
i=0
until grep -q 'listening on' "$log"; do
    i=$((i + 1)); [ $i -gt 100 ] && fail "server did not start"; sleep 0.1
done
port=$(sed -n 's/.*listening on .* port \([0-9]*\).*/\1/p' "$log" | head -n 1)

# Player A: a 256-colour terminal with UTF-8 (the half-block picture);
# player B, in a second window: a VT100 (the seed's ASCII shades).
tmux -L "$sock" new-session -d -s e2e -x 100 -y 30 \
    "env TERM=xterm-256color LANG=C.UTF-8 telnet 127.0.0.1 $port"
tmux -L "$sock" set-option -t e2e remain-on-exit on >/dev/null
wait_for 'Name: ' || fail "no name prompt"
tmux -L "$sock" send-keys -t e2e alice Enter
wait_for 'Player A \| X=' || fail "no stats line"
wait_for 'Online=1' || fail "no players-online field"
wait_for 'Q quit' || fail "no help line"
wait_for '(▀|▄)(▀|▄)(▀|▄)' || fail "no half blocks in the 3D view"
screen | tail -n 1 | grep -q 'Q quit' || fail "frame does not fill the 30 rows"
echo "e2e: A (xterm-256color) sees half blocks"

tmux -L "$sock" new-window -d -t e2e:1 -n b \
    "env TERM=vt100 LANG=C telnet 127.0.0.1 $port"
screen_b() { tmux -L "$sock" capture-pane -p -t e2e:1; }
i=0
until screen_b | grep -q 'Name: '; do
    i=$((i + 1)); [ $i -gt 100 ] && fail "B: no name prompt ($(screen_b))"
    sleep 0.1
done
tmux -L "$sock" send-keys -t e2e:1 bob Enter
i=0
until screen_b | grep -Eq '[#Xx%]{3}' && screen_b | grep -q 'Player B'; do
    i=$((i + 1)); [ $i -gt 100 ] && fail "B: no seed walls ($(screen_b))"
    sleep 0.1
done
screen_b | grep -q '▀\|┌' && fail "B (vt100) got UTF-8: $(screen_b)"
wait_for 'bob joined' || fail "A was not told that bob joined"
echo "e2e: B (vt100) sees ASCII shades; A is told bob joined"

before=$(stats)
tmux -L "$sock" send-keys -t e2e w w w
i=0
while [ "$(stats)" = "$before" ]; do
    i=$((i + 1)); [ $i -gt 50 ] && fail "W did not move ($before)"; sleep 0.1
done
echo "e2e: W moved the player: $before -> $(stats)"

tmux -L "$sock" send-keys -t e2e q
wait_for 'Quit\? \(y/n\)' || fail "no quit confirmation after Q"
tmux -L "$sock" send-keys -t e2e y
wait_for 'Goodbye' || fail "no goodbye after Q, y"
wait_for 'Connection closed' || fail "telnet was not disconnected"
grep -q 'reason="quit"' "$log" || fail "server did not log the quit"

kill -TERM "$pid"
status=0
wait "$pid" || status=$?
pid=
[ "$status" = 0 ] || fail "server exit status $status"
echo "e2e: telnet in tmux: two players, both looks, W and Q, y work"

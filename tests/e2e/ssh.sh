#!/bin/sh
# End to end with the real OpenSSH client running in tmux against
# w3d-server's SSH port: the view in the look for tmux's terminal type, W
# moves, a tmux resize changes the frame, Q (and y, if the game asks
# "Quit? (y/n)") restores the terminal and ssh exits 0, the player's name
# is the user name.  The host key lives in a temporary directory.  Bounded:
# every wait gives up after a few seconds.  Its own tmux server (-L).
set -eu
build=${W3D_BUILD:-build}
tmp=$(mktemp -d)
log="$tmp/log"
raw="$tmp/raw"
sock="w3d-e2e-ssh-$$"
pid=
had_default_key=$([ -e w3d_host_ed25519 ] && echo yes || echo no)
cleanup() {
    tmux -L "$sock" kill-server 2>/dev/null || true
    [ -n "$pid" ] && kill "$pid" 2>/dev/null || true
    rm -rf "$tmp"
}
trap cleanup EXIT
# (a signal, or a reader that went away, still cleans up)
trap 'exit 1' HUP INT TERM PIPE
screen() { tmux -L "$sock" capture-pane -p -t e2e; }
fail() { echo "e2e-ssh: FAIL: $*" >&2; echo "--- screen ---" >&2
         screen >&2 || true; echo "--- server log ---" >&2; cat "$log" >&2
         exit 1; }
# wait_for PATTERN: until the screen matches (grep -E), at most 10 s
wait_for() {
    i=0
    while ! screen 2>/dev/null | grep -Eq "$1"; do
        i=$((i + 1)); [ $i -gt 100 ] && return 1; sleep 0.1
    done
}
# wait_log PATTERN: until the server's log matches, at most 5 s
wait_log() {
    i=0
    while ! grep -Eq "$1" "$log"; do
        i=$((i + 1)); [ $i -gt 50 ] && return 1; sleep 0.1
    done
}
stats() { screen | grep -Eo 'X=[0-9.]+ Y=[0-9.]+' | head -n 1; }
pane() { tmux -L "$sock" list-panes -t e2e -F "$1"; }

# A port for SSH: one at random, another if it is taken.
for try in 1 2 3 4 5; do
    port=$((20000 + $(od -An -N2 -tu2 /dev/urandom | tr -d ' ') % 40000))
    "$build/w3d-server" --bind 127.0.0.1 --port 0 --ssh-port "$port" \
        --host-key "$tmp/host_ed25519" --seed 1 --log-level debug \
        --map tests/integration/maps/room.map 2>"$log" &
    pid=$!
    i=0
    while ! grep -q "port $port for ssh" "$log" && kill -0 "$pid" 2>/dev/null
    do
        i=$((i + 1)); [ $i -gt 100 ] && fail "server did not start"
        sleep 0.1
    done
    grep -q "port $port for ssh" "$log" && break
    wait "$pid" || true
    pid=
done
[ -n "$pid" ] || fail "no free port for SSH"
grep -q 'host-key .* ssh-ed25519 SHA256:.* (made now)' "$log" ||
    fail "no fingerprint logged"

# W3D_E2E_TERM=screen (say) plays in a tmux of that terminal type instead
# of its default.
tmux -L "$sock" start-server \; \
    ${W3D_E2E_TERM:+set-option -g default-terminal "$W3D_E2E_TERM" \;} \
    new-session -d -s e2e -x 100 -y 30 \
    "ssh -tt -p $port -o StrictHostKeyChecking=no \
     -o UserKnownHostsFile=/dev/null alice@127.0.0.1; echo \$? >'$tmp/status'"
tmux -L "$sock" set-option -t e2e remain-on-exit on >/dev/null
tmux -L "$sock" pipe-pane -t e2e "cat > '$raw'"
term=$(tmux -L "$sock" show-options -gv default-terminal)
# The name prompt offers the SSH user name: Enter takes it.
wait_for 'Name: alice' || fail "the prompt did not offer alice"
tmux -L "$sock" send-keys -t e2e Enter
wait_for 'Player A \| X=' || fail "no stats line"
wait_for 'Online=1' || fail "no players-online field"
screen | tail -n 1 | grep -q 'Q quit' || fail "frame does not fill the 30 rows"

# The look tmux's terminal type gives, by the table TTYPE uses.
case $term in
*-direct | *truecolor* | *-24bit*) want=truecolor ;;
*-256color | xterm* | putty*) want=256 ;;
ansi | linux | *-16color | *-color | rxvt*) want=ansi16 ;;
*) want=seed ;;
esac
wait_log "pty .* term=\"$term\" size=100x30 .*look=$want" ||
    fail "TERM=$term: not the $want look"
# and the colours on the wire: none beyond 16 in the seed look, the
# look's own SGR otherwise.
esc=$(printf '\033')
case $want in
seed) ! grep -Eq "$esc\[[0-9;]*[34]8;[25];" "$raw" ;;
ansi16) grep -Eq "$esc\[([0-9]*;)*(3[0-7]|9[0-7])m" "$raw" ;;
256) grep -Eq "$esc\[([0-9]*;)*[34]8;5;" "$raw" ;;
truecolor) grep -Eq "$esc\[([0-9]*;)*[34]8;2;" "$raw" ;;
esac || fail "the frames are not in the $want look's colours"
echo "e2e-ssh: TERM=$term gives the $want look"
wait_log 'join .* name=alice .*via=ssh user="alice"' || fail "not named alice"

before=$(stats)
tmux -L "$sock" send-keys -t e2e w w w
i=0
while [ "$(stats)" = "$before" ]; do
    i=$((i + 1)); [ $i -gt 50 ] && fail "W did not move ($before)"; sleep 0.1
done
echo "e2e-ssh: W moved the player: $before -> $(stats)"

tmux -L "$sock" resize-window -t e2e -x 90 -y 26
wait_log 'resize 127.0.0.1 [0-9]+ 90x26' || fail "no resize to 90x26"
i=0
until [ "$(screen | wc -l)" -eq 26 ] && screen | tail -n 1 | grep -q 'Q quit'
do
    i=$((i + 1)); [ $i -gt 50 ] && fail "frame not redrawn at 90x26"
    sleep 0.1
done
echo "e2e-ssh: a tmux resize redrew the frame at 90x26"

tmux -L "$sock" send-keys -t e2e q
i=0
until [ "$(pane '#{pane_dead}')" = 1 ]; do
    if screen | grep -q 'Quit? (y/n)'; then
        tmux -L "$sock" send-keys -t e2e y
    fi
    i=$((i + 1)); [ $i -gt 50 ] && fail "ssh did not exit after Q"
    sleep 0.1
done
[ "$(cat "$tmp/status")" = 0 ] || fail "ssh exited with $(cat "$tmp/status")"
screen | grep -q 'Goodbye' || fail "no goodbye after Q"
screen | grep -q 'closed by remote host' && fail "ssh saw the connection cut"
[ "$(pane '#{alternate_on}')" = 0 ] || fail "still on the alternate screen"
# The last word on the cursor and the alternate screen: shown, left.
last=$(grep -ao "$(printf '\033')\[?\(25\|1049\)[hl]" "$raw" | tail -n 2 |
       tr -d '\033' | tr '\n' ' ')
[ "$last" = "[?25h [?1049l " ] || fail "terminal not restored: $last"
wait_log 'reason="quit"' || fail "server did not log the quit"
echo "e2e-ssh: Q restored the terminal and ssh exited 0"

kill -TERM "$pid"
status=0
wait "$pid" || status=$?
pid=
[ "$status" = 0 ] || fail "server exit status $status"
[ "$had_default_key" = yes ] || [ ! -e w3d_host_ed25519 ] ||
    fail "a host key was written to the working directory"
echo "e2e-ssh: ssh in tmux: view, look, W, resize and Q work"

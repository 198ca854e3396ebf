#!/bin/sh
# End to end: w3d, the local program, in a real terminal.  tmux runs an
# interactive dash (job control on, and a shell that never resets the
# terminal itself: bash puts its own settings back after a job stops or is
# killed, which would hide a w3d that does not); w3d is started from it
# as a user starts it.  Keys go in with `tmux send-keys`, the screen comes
# out with `tmux capture-pane`, the terminal's state with
# `tmux display -p '#{alternate_on} #{cursor_flag}'` (game screen, cursor
# shown) and its termios with `stty -F` on the pane's terminal, from
# outside.  Every way out must leave the terminal exactly as the shell had
# it.  Bounded: every wait gives up after a few seconds.  Its own tmux
# server (-L), so it never touches anyone's tmux sessions.
set -eu
build=${W3D_BUILD:-build}
dir=$(mktemp -d)
sock="w3d-e2e-local-$$"
map=tests/integration/maps/room.map
cleanup() {
    tmux -L "$sock" kill-server 2>/dev/null || true
    rm -rf "$dir"
}
trap cleanup EXIT
t() { tmux -L "$sock" "$@"; }
screen() { t capture-pane -p -t e2e; }
flags() { t display -p -t e2e '#{alternate_on} #{cursor_flag}'; }
modes() { stty -F "$tty" -g; }
fail() {
    echo "e2e: FAIL: $*" >&2
    echo "--- screen (alternate_on cursor_flag: $(flags)) ---" >&2
    screen >&2 || true
    exit 1
}
# wait_for PATTERN: until the screen matches (grep -E), at most 10 s
wait_for() {
    i=0
    while ! screen 2>/dev/null | grep -Eq "$1"; do
        i=$((i + 1)); [ $i -gt 100 ] && return 1; sleep 0.1
    done
}
# wait_until COMMAND...: until it succeeds, at most 10 s
wait_until() {
    i=0
    while ! "$@"; do
        i=$((i + 1)); [ $i -gt 100 ] && return 1; sleep 0.1
    done
}
is_flags() { [ "$(flags)" = "$1" ]; }
at_prompt() { screen | grep -v '^$' | tail -n 1 | grep -q '^e2e\$ *$'; }
restored() { is_flags "0 1" && [ "$(modes)" = "$before" ]; }
# The termios of a game: what tty.c asks for, seen by stty.
is_raw() {
    m=$(stty -F "$tty" -a)
    for f in -icanon -echo -isig -iexten -opost -icrnl -ixon cs8; do
        echo "$m" | tr ' ;' '\n\n' | grep -qx -- "$f" || return 1
    done
}
stats() { screen | grep -Eo 'X=[0-9.]+ Y=[0-9.]+ Heading=[0-9.]+' | head -n 1; }

# The frame is W x H: its last row (the help line, centred) is the pane's
# last, centred in W columns.
frame_is() {
    s=$(screen)
    [ "$(echo "$s" | wc -l)" -eq "$2" ] || return 1
    last=$(echo "$s" | sed -n "$2p")
    [ -n "$last" ] || return 1
    lead=$(echo "$last" | sed 's/[^ ].*//' | awk '{ print length }')
    len=$(echo "$last" | sed 's/^ *//' | awk '{ print length }')
    [ $((2 * lead + len)) -ge $(($1 - 1)) ] && [ $((2 * lead + len)) -le "$1" ]
}

# start: w3d from the shell, on a cleared screen; its PID in $dir/pid
start() {
    rm -f "$dir/pid"
    t send-keys -t e2e "clear; sh -c 'echo \$\$ > $dir/pid; exec $build/w3d \
--seed 1 --map $map'" Enter
    wait_for 'Player A \| X=' || fail "no stats line"
    wait_until is_flags "1 0" || fail "not on the game screen, cursor hidden"
    wait_until is_raw || fail "not in raw mode: $(stty -F "$tty" -a)"
    pid=$(cat "$dir/pid")
}

# ended HOW STATUS: the terminal is back as it was, and the shell says
# the game ended with STATUS
ended() {
    wait_until restored || fail "$1: terminal not restored (flags $(flags); \
termios $(modes), was $before)"
    # (typed only once the shell is back at its prompt: typed earlier, the
    # terminal echoes the line before the prompt and the output joins it)
    wait_until at_prompt || fail "$1: no shell prompt"
    t send-keys -t e2e "echo status \$?" Enter
    wait_for "^status $2\$" || fail "$1: exit status not $2"
    echo "e2e: $1 restores the terminal, exit status $2"
}

# quit KEY: KEY quits (answering y if a "Quit? (y/n)" confirmation shows)
quit() {
    t send-keys -t e2e "$1"
    i=0
    while ! is_flags "0 1"; do
        i=$((i + 1)); [ $i -gt 100 ] && fail "$1 did not quit"
        [ $i = 5 ] && is_flags "1 0" && t send-keys -t e2e y
        sleep 0.1
    done
}

# --- not a terminal ---------------------------------------------------------
status=0
"$build/w3d" --map "$map" </dev/null >/dev/null 2>"$dir/err" || status=$?
[ "$status" = 2 ] || fail "w3d </dev/null: exit status $status, not 2"
grep -q 'standard input is not a terminal' "$dir/err" ||
    fail "w3d </dev/null said: $(cat "$dir/err")"
echo "e2e: w3d </dev/null exits 2: $(cat "$dir/err")"

# --- the shell ----------------------------------------------------------------
command -v dash >/dev/null || fail "dash is missing (Debian's /bin/sh)"
t new-session -d -s e2e -x 100 -y 30 "env PS1='e2e\$ ' ENV= LANG=C.UTF-8 dash -i"
t set-option -t e2e remain-on-exit on >/dev/null
tty=$(t display -p -t e2e '#{pane_tty}')
wait_for '^e2e\$' || fail "no shell prompt"
t send-keys -t e2e "cd '$PWD'; ulimit -c 0" Enter
wait_until is_flags "0 1" || fail "the shell's cursor"
before=$(modes)

# --- the game: view, stats line, minimap; W; a resize ------------------------------
start
screen | grep -Eq 'Online=1' || fail "no players-online field"
# (the 7x7 cells around the player, 2 columns each, in a box; UTF-8 here)
wait_for '^┌──────────────┐' || fail "no minimap"
wait_for '^│ *(↑|↗|→|↘|↓|↙|←|↖) *│' || fail "no arrow on the minimap"
wait_until frame_is 100 30 || fail "the frame is not 100x30"
before_w=$(stats)
moved() { [ "$(stats | cut -d' ' -f1,2)" != "$(echo "$before_w" | cut -d' ' -f1,2)" ]; }
t send-keys -t e2e w w w
wait_until moved || fail "W did not move ($before_w)"
echo "e2e: W moved: $before_w -> $(stats)"
t resize-window -t e2e -x 80 -y 24
wait_until frame_is 80 24 || fail "after resize-window 80x24 the frame is not"
t resize-window -t e2e -x 90 -y 28
wait_until frame_is 90 28 || fail "after resize-window 90x28 the frame is not"
echo "e2e: the frame follows resize-window: 100x30 -> 80x24 -> 90x28"

# --- Ctrl-Z and fg -------------------------------------------------------------
t send-keys -t e2e C-z
wait_for 'Stopped' || fail "Ctrl-Z: the shell did not report a stopped job"
wait_until restored || fail "Ctrl-Z: terminal not restored (flags $(flags))"
wait_until at_prompt || fail "Ctrl-Z: no shell prompt"
echo "e2e: Ctrl-Z shows the shell prompt, terminal restored"
t resize-window -t e2e -x 100 -y 30 # while stopped
t send-keys -t e2e "fg" Enter
wait_until is_flags "1 0" || fail "fg: not back on the game screen"
wait_until is_raw || fail "fg: not in raw mode"
wait_for 'Player A \| X=' || fail "fg: no stats line"
wait_until frame_is 100 30 || fail "fg: the whole frame (100x30) not redrawn"
wait_for '^┌──────────────┐' || fail "fg: no minimap"
echo "e2e: fg brings the game back, redrawn at the new size"

# --- every way out ----------------------------------------------------------------
quit q
ended "Q" 0
start
quit C-c
ended "Ctrl-C" 0
# (Linux's signal numbers: the shell says 128 + the number.)
for sig in TERM:15 HUP:1 INT:2 SEGV:11 ABRT:6; do
    start
    kill -"${sig%:*}" "$pid"
    ended "SIG${sig%:*}" $((128 + ${sig#*:}))
done
echo "e2e: w3d in tmux: view, W, resize, Ctrl-Z/fg, and every way out work"

#!/bin/sh
# screenshots.sh [SERVER] - pictures of every look in a real terminal
# emulator: docs/screenshot-LOOK.png for seed, ansi16, 256 and truecolor.
#
# For each look it starts SERVER (build/w3d-server) on 127.0.0.1 and a port
# the kernel picks (--port 0, read back from its log), with --seed, the map
# $MAP (maps/materials.map: the nine wall materials from the spawn point)
# and --look LOOK as the best allowed; starts Xvfb on a display it picks
# itself (-displayfd: never one that is in use); opens Debian's xterm in it
# (UTF-8, DejaVu Sans Mono, $COLS x $ROWS cells) running inetutils telnet
# with the TERM a user of that look would have (vt100, ansi, xterm-256color,
# xterm-direct), so the server chooses the look from telnet's terminal
# type and xterm's answer to the UTF-8 probe, as for anyone; answers the
# name prompt with Enter (xdotool, through the XTEST extension: xterm
# ignores synthetic key events); waits for the player to join and the
# first frames to arrive; and captures the xterm
# window with ImageMagick's import.  Everything it started is stopped on
# the way out, however it ends.
#
# Packages: tools/deps.sh screenshots (xterm, xvfb, imagemagick,
# fonts-dejavu-core, inetutils-telnet, xdotool).  Not part of make test: it needs
# an X server and takes about ten seconds a look.
set -eu

SERVER=${1:-build/w3d-server}
MAP=${MAP:-maps/materials.map}
OUT=${OUT:-docs}
SEED=${SEED:-1}
COLS=${COLS:-100}
ROWS=${ROWS:-32}
FONT=${FONT:-DejaVu Sans Mono}
FONT_SIZE=${FONT_SIZE:-11}
SETTLE=${SETTLE:-2}     # seconds between the join and the capture
WAIT_TICKS=100          # 0.1 s steps of any wait (10 s)

work=$(mktemp -d "${TMPDIR:-/tmp}/w3d-shots.XXXXXX")
server_pid="" xvfb_pid="" xterm_pid=""

stop() {
    # only what this script started, by pid
    for p in $xterm_pid $xvfb_pid; do
        kill "$p" 2>/dev/null || true
    done
    if [ -n "$server_pid" ]; then
        kill -TERM "$server_pid" 2>/dev/null || true
        wait "$server_pid" 2>/dev/null || true
    fi
    for p in $xterm_pid $xvfb_pid; do
        wait "$p" 2>/dev/null || true
    done
    server_pid="" xvfb_pid="" xterm_pid=""
}
trap 'stop; rm -rf "$work"' EXIT
trap 'exit 130' INT TERM HUP

die() {
    echo "screenshots: $*" >&2
    exit 1
}

# wait_for CMD...: run CMD every 0.1 s until it succeeds, at most 10 s.
wait_for() {
    i=0
    until "$@"; do
        i=$((i + 1))
        [ "$i" -le "$WAIT_TICKS" ] || return 1
        sleep 0.1
    done
}

has_line() { grep -q "$2" "$1" 2>/dev/null; }
nonempty() { [ -s "$1" ]; }

for tool in "$SERVER" xterm Xvfb import telnet xdotool; do
    command -v "$tool" >/dev/null 2>&1 || [ -x "$tool" ] ||
        die "$tool not found (sh tools/deps.sh screenshots; make)"
done
[ -r "$MAP" ] || die "$MAP: no such map"
mkdir -p "$OUT"

shoot() {
    look=$1 term=$2
    log=$work/server-$look.log

    "$SERVER" --bind 127.0.0.1 --port 0 --seed "$SEED" --map "$MAP" \
        --look "$look" --log-level debug 2>"$log" &
    server_pid=$!
    wait_for has_line "$log" "listening on" || die "$look: the server did not start"
    port=$(sed -n 's/.*listening on.* port \([0-9][0-9]*\).*/\1/p' "$log" | head -n 1)
    [ -n "$port" ] || die "$look: no port in the server's log"

    # Xvfb writes the display it chose to fd 3, here a file.
    rm -f "$work/display"
    Xvfb -displayfd 3 -screen 0 1600x1000x24 -nolisten tcp \
        3>"$work/display" 2>"$work/xvfb.log" &
    xvfb_pid=$!
    wait_for nonempty "$work/display" || die "Xvfb did not start"
    display=:$(head -n 1 "$work/display")

    # The shell in xterm notes the window's id for import, then becomes
    # telnet (inetutils sends TERM upper-cased as the terminal type).
    rm -f "$work/window"
    DISPLAY=$display LANG=C.UTF-8 LC_ALL=C.UTF-8 xterm -u8 \
        -fa "$FONT" -fs "$FONT_SIZE" -geometry "${COLS}x${ROWS}+0+0" \
        -bg black -fg grey90 +sb -bc -title "w3d $look" \
        -e sh -c 'echo "$WINDOWID" > "$1"; TERM=$2 exec telnet 127.0.0.1 "$3"' \
        sh "$work/window" "$term" "$port" 2>"$work/xterm.log" &
    xterm_pid=$!
    wait_for nonempty "$work/window" || die "$look: xterm did not start"
    wait_for has_line "$log" "ttype " || die "$look: telnet did not connect"
    sleep 0.5 # the name prompt is on screen
    DISPLAY=$display xdotool mousemove 10 10 key Return
    wait_for has_line "$log" "join " || die "$look: nobody joined the server"
    sleep "$SETTLE"
    got=$(sed -n 's/.*ttype .* look=\([a-z0-9]*\).*/\1/p' "$log" | tail -n 1)
    [ -z "$got" ] || [ "$got" = "$look" ] ||
        die "$look: TERM=$term gave the look $got"
    DISPLAY=$display import -window "$(cat "$work/window")" \
        "$OUT/screenshot-$look.png"
    echo "screenshots: $OUT/screenshot-$look.png (TERM=$term, port $port, display $display)"
    stop
}

shoot seed vt100
shoot ansi16 ansi
shoot 256 xterm-256color
shoot truecolor xterm-direct

#!/bin/sh
# run.sh COMMAND [ARGS...] - run a server from `make run` so that Ctrl-C
# stops it cleanly and make with it (exit status: the server's).
#
# Why: Ctrl-C sends SIGINT to the terminal's whole foreground process
# group, make included, and GNU make re-raises a SIGINT it receives on
# itself after its child exits: `make run` then fails however cleanly the
# server stopped, and no trap in a recipe changes that.  So while the
# server runs, the terminal's signal keys (intr, quit, susp: ^C, ^\, ^Z)
# are turned into plain bytes (stty -isig), which this script reads and
# forwards to the server as SIGINT, the signal it stops cleanly on.  make
# never sees a signal.  The terminal's settings are restored on every way
# out.  When stdin is not a terminal there are no such keys: plain exec.
set -u
[ $# -gt 0 ] || { echo "usage: run.sh COMMAND [ARGS...]" >&2; exit 2; }
[ -t 0 ] || exec "$@"

POLL_DS=3 # tenths of a second each read waits before looking at the server

# The byte (decimal) a control character of `stty -a` stands for, such as
# 3 for "intr = ^C"; nothing if it is undefined or not in ^X form.
key_of() {
    k=$(stty -a | tr ';' '\n' | sed -n "s/^ *$1 = //p")
    case $k in
    '^?') echo 127 ;;
    ^?) n=$(($(printf '%d' "'${k#^}") - 64))
        [ "$n" -ge 0 ] && [ "$n" -lt 32 ] && echo "$n" ;;
    esac
}

INTR=$(key_of intr) QUIT=$(key_of quit) SUSP=$(key_of susp)
saved=$(stty -g)
trap 'stty "$saved" 2>/dev/null' EXIT
stty -isig -icanon -echo min 0 time "$POLL_DS"

"$@" </dev/null &
pid=$!
# A signal this script gets (a kill, the terminal hanging up) goes on to
# the server; the loop below then sees it end.
trap 'kill -TERM "$pid" 2>/dev/null' TERM HUP
trap 'kill -INT "$pid" 2>/dev/null' INT

# Until the server ends: read a byte at a time (a read returns empty after
# POLL_DS), forward the signal keys.  Other keys are ignored.
while kill -0 "$pid" 2>/dev/null; do
    c=$(dd bs=1 count=1 2>/dev/null | od -An -tu1 | tr -d ' ')
    case $c in
    '') ;;
    "${INTR:-3}" | "${QUIT:-28}" | "${SUSP:-26}")
        kill -INT "$pid" 2>/dev/null ;;
    esac
done
wait "$pid"

#!/bin/sh
# profile.sh - where w3d-server's time goes under load: runs w3d-loadgen with
# every client turning (so every client wants a frame on every tick), samples
# the server it started with `perf record -e cpu-clock` (a software clock:
# this VM has no hardware counters), and writes the call-graph report.
#
#   sh bench/profile.sh [CLIENTS [SECONDS]]        (1000 clients, 5 s)
#
# Output in $W3D_BUILD/bench/profile/ (build/ by default): loadgen.txt (the
# load generator's report), perf.data and report.txt (inclusive times,
# entries above 1%).  Run it from the top of the tree after `make`.
set -eu
B=${W3D_BUILD:-build}
N=${1:-1000}
S=${2:-5}
OUT=$B/bench/profile
mkdir -p "$OUT"
command -v perf >/dev/null || { echo "profile: perf is not installed" >&2; exit 1; }

# The load runs S + 6 seconds: connecting and warming up take about 3.
"$B/w3d-loadgen" --server "$B/w3d-server" --map maps/big.map --clients "$N" \
    --mix 100,0,0,0 --seconds $((S + 6)) > "$OUT/loadgen.txt" 2>&1 &
LG=$!
sleep 3
SP=$(pgrep -P "$LG" w3d-server || true)
if [ -z "$SP" ]; then
    wait "$LG" || true
    cat "$OUT/loadgen.txt" >&2
    echo "profile: no server process under the load generator" >&2
    exit 1
fi
perf record -q -e cpu-clock --call-graph dwarf,16384 -p "$SP" \
    -o "$OUT/perf.data" -- sleep "$S" 2>/dev/null
wait "$LG"
perf report -i "$OUT/perf.data" --stdio --children --percent-limit 1 \
    2>/dev/null | grep -E '^ +[0-9]' > "$OUT/report.txt" || true
grep -E 'clients \(|server:|generator|^\| turn ' "$OUT/loadgen.txt"
echo "profile: $OUT/report.txt (inclusive %, samples of the server only):"
head -60 "$OUT/report.txt"

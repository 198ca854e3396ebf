#!/bin/sh
# bench/threads-e2e.sh - w3d-server --threads 1 against --threads 2 end to
# end: turning clients of w3d-loadgen over loopback, the two thread counts
# in turn at each client count, one line per run (docs/benchmarks.md,
# section 8).
#
#   sh bench/threads-e2e.sh [CLIENT COUNTS ...]     (default: 500 700 900)
#   REPS=2 SECS=5 sh bench/threads-e2e.sh 600
#   SERVER=/tmp/old/w3d-server sh bench/threads-e2e.sh   (another build)
#   LOOK=seed sh bench/threads-e2e.sh 1000    (the clients' look: 256)
#
# On a small machine the load generator needs a good part of a core, and a
# server thread on its core starves it: it then reads late, the kernel's
# queues fill and the server skips frames (latest frame wins), so what is
# measured is the load generator.  So the server is started here, apart
# (--threads 1 on CPU 1 as w3d-loadgen pins it; --threads 2 on CPUs 0 and
# 1), and the load generator runs at nice -10 on CPU 0 (as root), ahead of
# the server thread that shares its CPU.  Every server is stopped by its
# PID when its run ends; every run is bounded by SECS.
cd "$(dirname "$0")/.." || exit 1
NS=${*:-500 700 900}
REPS=${REPS:-1}
SECS=${SECS:-5}
SERVER=${SERVER:-build/w3d-server}
LOOK=${LOOK:-256}
LOG=$(mktemp /tmp/w3d-threads-e2e-XXXXXX)
field() { echo "$1" | grep "$2" | sed "$3"; }
for rep in $(seq 1 "$REPS"); do for n in $NS; do for t in 1 2; do
    cpus=1
    [ "$t" = 2 ] && cpus=0,1
    taskset -c $cpus "$SERVER" --bind 127.0.0.1 --port 0 --ssh-port 0 \
        --max-per-ip 0 --max-clients 3000 --seed 1 --map maps/big.map \
        --threads $t 2> "$LOG" &
    sp=$!
    port=
    for i in 1 2 3 4 5 6 7 8 9 10; do
        port=$(grep -o 'listening on .* port [0-9]*' "$LOG" | head -1 |
               grep -o '[0-9]*$')
        [ -n "$port" ] && break
        sleep 0.2
    done
    out=$(nice -n -10 build/w3d-loadgen --pid $sp --port "$port" --clients "$n" \
          --mix 100,0,0,0 --look "$LOOK" --seconds "$SECS" --probes 4 \
          --no-pin 2>&1)
    kill $sp
    wait $sp
    fps=$(echo "$out" | grep '^| turn' | awk -F'|' '{print $4 "/" $5}')
    scpu=$(field "$out" '^server: CPU' 's/server: CPU \([0-9.]*\)%.*/\1/')
    lcpu=$(field "$out" '^load generator: CPU' \
                 's/load generator: CPU \([0-9.]*\)%.*/\1/')
    ks=$(field "$out" '^key to screen' \
               's/.*p50 \([0-9.]*\) ms, p90 [0-9.inf]*, p99 \([0-9.inf]*\);.*/\1 \2/')
    echo "rep=$rep clients=$n threads=$t fps_p50/p5=$fps server_cpu=$scpu%" \
         "loadgen_cpu=$lcpu% key_to_screen_ms_p50/p99=$ks" \
         "loadavg=$(cut -d' ' -f1 /proc/loadavg)"
done; done; done
rm -f "$LOG"

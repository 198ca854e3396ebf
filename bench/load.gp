# load.gp - the plot of the load test (w3d-loadgen runs of `make bench`,
# docs/benchmarks.md): per-client frame rate, key-to-screen latency and the
# server's CPU share against the number of clients.
#
#   gnuplot -e "csv='docs/bench-load.csv'; out='docs/bench-load.png'" bench/load.gp
#
# CSV columns (from bench/loadgen.c): 1 label, 2 clients, 3 kind, 4 n,
# 5 fps_p50, 6 fps_p5, 7 fps_min, 8 lat_p50_ms, 9 lat_p99_ms (key to next
# frame), 10 lat_samples, 11 bytes_per_s_p50, 12 server_cpu_pct,
# 13 server_kib_per_client, 14 loadgen_cpu_pct, 15 seconds,
# 16 other_on_server_cpu_pct (what other processes took of the server's
# CPU during the run), 17 look (seed, 256, truecolor), 18 screen_p50_ms,
# 19 screen_p90_ms, 20 screen_p99_ms (key to screen: the probes' taps to
# the first frame that shows them; the same on every row of a run),
# 21 screen_samples, 22 screen_missed.  Rows used: label "mix" with kind
# "turn+walk" (the playing clients), label "turn" with kind "turn" (every
# client turning), each in the look of column 17.
if (!exists("csv")) csv = 'docs/bench-load.csv'
if (!exists("out")) out = 'docs/bench-load.png'

set terminal pngcairo size 1500,480 font ',10'
set output out
set datafile separator ','
# The rows of each series, filtered by awk so that the lines join up.
mix = "< awk -F, '$1 == \"mix\" && $3 == \"turn+walk\" && $17 == \"256\"' ".csv
turn = "< awk -F, '$1 == \"turn\" && $3 == \"turn\" && $17 == \"256\"' ".csv
seed = "< awk -F, '$1 == \"turn\" && $3 == \"turn\" && $17 == \"seed\"' ".csv

set multiplot layout 1,3 title "w3d-loadgen: one w3d-server thread, 80x24 clients on loopback, maps/big.map (256: the 256-colour look with half blocks)"
set logscale x
set grid
set xlabel 'clients (log)'
set key bottom left box opaque

set ylabel 'frames/s delivered per client'
set yrange [0:35]
plot mix using 2:5 with linespoints pt 7 lc 1 title 'mix, 256: playing clients p50', \
     mix using 2:6 with linespoints pt 6 lc 1 dt 2 title 'mix, 256: p5', \
     turn using 2:5 with linespoints pt 5 lc 7 title 'all turning, 256: p50', \
     turn using 2:6 with linespoints pt 4 lc 7 dt 2 title 'all turning, 256: p5', \
     seed using 2:5 with linespoints pt 9 lc 3 title 'all turning, seed: p50', \
     seed using 2:6 with linespoints pt 8 lc 3 dt 2 title 'all turning, seed: p5', \
     25 with lines lc 'black' dt 3 title 'target 25'

set ylabel 'key to screen, ms (probes)'
set yrange [0:*]
set key top left box opaque
plot mix using 2:18 with linespoints pt 7 lc 1 title 'mix, 256: p50', \
     mix using 2:20 with linespoints pt 6 lc 1 dt 2 title 'mix, 256: p99', \
     turn using 2:18 with linespoints pt 5 lc 7 title 'all turning, 256: p50', \
     turn using 2:20 with linespoints pt 4 lc 7 dt 2 title 'all turning, 256: p99', \
     seed using 2:18 with linespoints pt 9 lc 3 title 'all turning, seed: p50', \
     seed using 2:20 with linespoints pt 8 lc 3 dt 2 title 'all turning, seed: p99', \
     1000.0 / 30 + 20 with lines lc 'black' dt 3 title 'one tick + 20 ms (53.3 ms)'

set ylabel "CPU, % of the server's core"
set yrange [0:110]
plot mix using 2:12 with linespoints pt 7 lc 1 title 'server, mix, 256', \
     turn using 2:12 with linespoints pt 5 lc 7 title 'server, all turning, 256', \
     seed using 2:12 with linespoints pt 9 lc 3 title 'server, all turning, seed', \
     mix using 2:16 with linespoints pt 6 lc 1 dt 2 title 'other processes, mix runs', \
     turn using 2:16 with linespoints pt 4 lc 7 dt 2 title 'other processes, all turning, 256', \
     seed using 2:16 with linespoints pt 8 lc 3 dt 2 title 'other processes, all turning, seed'
unset multiplot

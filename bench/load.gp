# load.gp - the plot of the load test (w3d-loadgen runs of `make bench`,
# docs/benchmarks.md): per-client frame rate, input-to-frame latency and the
# server's CPU share against the number of clients.
#
#   gnuplot -e "csv='docs/bench-load.csv'; out='docs/bench-load.png'" bench/load.gp
#
# CSV columns (from bench/loadgen.c): 1 label, 2 clients, 3 kind, 4 n,
# 5 fps_p50, 6 fps_p5, 7 fps_min, 8 lat_p50_ms, 9 lat_p99_ms, 10 lat_samples,
# 11 bytes_per_s_p50, 12 server_cpu_pct, 13 server_kib_per_client,
# 14 loadgen_cpu_pct, 15 seconds, 16 other_on_server_cpu_pct (what other
# processes took of the server's CPU during the run).  Rows used: label
# "mix" with kind "turn+walk" (the playing clients), label "turn" with kind
# "turn" (every client turning).
if (!exists("csv")) csv = 'docs/bench-load.csv'
if (!exists("out")) out = 'docs/bench-load.png'

set terminal pngcairo size 1500,480 font ',10'
set output out
set datafile separator ','
# The rows of each series, filtered by awk so that the lines join up.
mix = "< awk -F, '$1 == \"mix\" && $3 == \"turn+walk\"' ".csv
turn = "< awk -F, '$1 == \"turn\" && $3 == \"turn\"' ".csv

set multiplot layout 1,3 title "w3d-loadgen: one w3d-server thread, 80x24 clients on loopback, maps/big.map"
set logscale x
set grid
set xlabel 'clients (log)'
set key bottom left box opaque

set ylabel 'frames/s delivered per client'
set yrange [0:35]
plot mix using 2:5 with linespoints pt 7 lc 1 title 'mix: playing clients p50', \
     mix using 2:6 with linespoints pt 6 lc 1 dt 2 title 'mix: p5', \
     turn using 2:5 with linespoints pt 5 lc 7 title 'all turning: p50', \
     turn using 2:6 with linespoints pt 4 lc 7 dt 2 title 'all turning: p5', \
     25 with lines lc 'black' dt 3 title 'target 25'

set ylabel 'input-to-frame latency, ms'
set yrange [0:*]
set key top left box opaque
plot mix using 2:8 with linespoints pt 7 lc 1 title 'mix: p50', \
     mix using 2:9 with linespoints pt 6 lc 1 dt 2 title 'mix: p99', \
     turn using 2:8 with linespoints pt 5 lc 7 title 'all turning: p50', \
     turn using 2:9 with linespoints pt 4 lc 7 dt 2 title 'all turning: p99', \
     1000.0 * 2 / 30 with lines lc 'black' dt 3 title 'two ticks (66.7 ms)'

set ylabel "CPU, % of the server's core"
set yrange [0:110]
plot mix using 2:12 with linespoints pt 7 lc 1 title 'server, mix', \
     turn using 2:12 with linespoints pt 5 lc 7 title 'server, all turning', \
     mix using 2:16 with linespoints pt 6 lc 1 dt 2 title 'other processes, mix runs', \
     turn using 2:16 with linespoints pt 4 lc 7 dt 2 title 'other processes, all-turning runs'
unset multiplot

# rays.gp - the plots of `w3d-bench rays` (docs/benchmarks.md): for every
# caster and map, mean distance error (left) and the share of wrong screen
# columns at 120x40 (right) against the time per ray, log-log.
#
#   gnuplot -e "csv='docs/bench-rays.csv'; out='docs/bench-rays.png'" bench/rays.gp
#
# CSV columns (from bench/rays.c): 1 map, 2 algo, 3 kind, 4 step, 5 rays,
# 6 ns_per_ray, 7 x_dda, 8 steps_per_ray, 9 mean_err, 10 max_err,
# 11 wrong_cells, 12 wrong_cols, 13 corner_rays, 14 leaks.
# Zeros cannot sit on a log scale: they are drawn at the floor of each axis
# (1e-17 for the error, 1e-4 % for wrong columns) and the label says so.
if (!exists("csv")) csv = 'docs/bench-rays.csv'
if (!exists("out")) out = 'docs/bench-rays.png'

set terminal pngcairo size 1500,640 font ',10'
set output out
set datafile separator ','
array M[4] = ['default', 'random 1024', 'default at 1e5', 'default at 1e6']
array C[4] = ['#1f77b4', '#d62728', '#2ca02c', '#9467bd']
errfloor = 1e-17
colfloor = 1e-4
fe(v) = v > errfloor ? v : errfloor
fc(v) = v > colfloor ? v : colfloor
is(m, k) = strcol(1) eq m && strcol(3) eq k

set multiplot layout 1,2 title "w3d-bench rays: error against time (CPU ns per ray, median)"
set logscale xy
set grid
set xlabel 'ns per ray (log)'
set format y '10^{%L}'
set key bottom right box opaque

set ylabel 'mean |distance error|, map units (log; 0 drawn at 1e-17)'
set yrange [errfloor/3:100]
plot for [i=1:4] csv every ::1 using (is(M[i], 'march') ? $6 : 1/0):(fe($9)) \
       with linespoints lc rgb C[i] pt 7 title 'march 1..0.001: '.M[i], \
     for [i=1:4] csv every ::1 using (is(M[i], 'bisect') ? $6 : 1/0):(fe($9)) \
       with points lc rgb C[i] pt 9 ps 1.8 notitle, \
     for [i=1:4] csv every ::1 using (is(M[i], 'float') ? $6 : 1/0):(fe($9)) \
       with points lc rgb C[i] pt 5 ps 1.8 notitle, \
     for [i=1:4] csv every ::1 using (is(M[i], 'dda') ? $6 : 1/0):(fe($9)) \
       with points lc rgb C[i] pt 3 ps 2.5 lw 2 notitle, \
     csv every ::1 using (is(M[1], 'march') ? $6 : 1/0):(fe($9)):(sprintf(' %g', $4)) \
       with labels left offset 0.5,0.6 font ',8' notitle, \
     1/0 with points lc 'black' pt 9 ps 1.8 title 'march 0.1 + bisection', \
     1/0 with points lc 'black' pt 5 ps 1.8 title 'DDA float', \
     1/0 with points lc 'black' pt 3 ps 2.5 lw 2 title 'DDA double (engine)'

set ylabel 'wrong columns at 120x40, % (log; 0 drawn at 1e-4 %)'
set yrange [colfloor/3:100]
set format y '%g'
plot for [i=1:4] csv every ::1 using (is(M[i], 'march') ? $6 : 1/0):(fc(100*$12)) \
       with linespoints lc rgb C[i] pt 7 title 'march 1..0.001: '.M[i], \
     for [i=1:4] csv every ::1 using (is(M[i], 'bisect') ? $6 : 1/0):(fc(100*$12)) \
       with points lc rgb C[i] pt 9 ps 1.8 notitle, \
     for [i=1:4] csv every ::1 using (is(M[i], 'float') ? $6 : 1/0):(fc(100*$12)) \
       with points lc rgb C[i] pt 5 ps 1.8 notitle, \
     for [i=1:4] csv every ::1 using (is(M[i], 'dda') ? $6 : 1/0):(fc(100*$12)) \
       with points lc rgb C[i] pt 3 ps 2.5 lw 2 notitle, \
     csv every ::1 using (is(M[1], 'march') ? $6 : 1/0):(fc(100*$12)):(sprintf(' %g', $4)) \
       with labels left offset 0.5,0.6 font ',8' notitle, \
     1/0 with points lc 'black' pt 9 ps 1.8 title 'march 0.1 + bisection', \
     1/0 with points lc 'black' pt 5 ps 1.8 title 'DDA float', \
     1/0 with points lc 'black' pt 3 ps 2.5 lw 2 title 'DDA double (engine)'
unset multiplot

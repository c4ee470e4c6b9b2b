# gnuplot p1-seeds.gp (from bench/results/issue22/impact): p1-seeds.png, from p1-seeds.csv
# (docs/validation-spheric2-impact.md): P1's first max and its impulse over 80 ms, three seeds
# per resolution, the defaults and free slip, against the experiment
set terminal pngcairo size 1200,460 font ',10'
set output 'p1-seeds.png'
set datafile separator ','
set grid
set logscale x
set xrange [1700:24000]
set xtics ('2k' 2000, '5k' 5000, '10k' 10000, '15k' 15000, '20k' 20000)
set xlabel 'fluid particles'
set key top left font ',9'
set multiplot layout 1,2 title 'SPHERIC Test 2, P1: three seeds of the start''s 1 % jitter per resolution (20k to 0.6 s)'
set title 'first max (Pa)'
set yrange [0:60000]
plot 'p1-seeds.csv' every ::2 using 1:(strcol(2) eq 'default' ? $4 : 1/0) with points pt 7 ps 1.2 lc rgb '#c03030' title 'defaults (walls with artificial viscosity)', \
     '' every ::2 using 1:(strcol(2) eq 'freeslip' ? $4 : 1/0) with points pt 5 ps 1.2 lc rgb '#3060c0' title 'free slip (--wall-rules 15)', \
     10822 with lines lw 2 dt 2 lc rgb 'black' title 'experiment, 10 822 Pa'
set title 'impulse over 80 ms from the arrival (Pa s)'
set yrange [0:1000]
set key bottom right
plot 'p1-seeds.csv' every ::2 using 1:(strcol(2) eq 'default' ? $5 : 1/0) with points pt 7 ps 1.2 lc rgb '#c03030' title 'defaults', \
     '' every ::2 using 1:(strcol(2) eq 'freeslip' ? $5 : 1/0) with points pt 5 ps 1.2 lc rgb '#3060c0' title 'free slip', \
     666 with lines lw 2 dt 2 lc rgb 'black' title 'experiment, 666 Pa s'
unset multiplot

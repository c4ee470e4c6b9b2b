# gnuplot speeds-8k-10s.gp (from bench/results/issue22/still5): the 8 k packed still tank's
# speed percentiles against time, from speeds-8k-10s.csv
set terminal pngcairo size 900,520 font ',10'
set output 'speeds-8k-10s.png'
set datafile separator ','
set logscale y
set grid
set xlabel 't (s)'
set ylabel 'speed (mm/s)'
set key bottom left
set title 'Still tank, 8125 particles, packed start: speed percentiles over the fluid'
plot 'speeds-8k-10s.csv' every ::2 using 2:($7*1e3) with lines lw 2 title 'max', \
     '' every ::2 using 2:($6*1e3) with lines lw 2 title '99.9 %', \
     '' every ::2 using 2:($5*1e3) with lines lw 2 title '99 %', \
     '' every ::2 using 2:($4*1e3) with lines lw 2 title '90 %', \
     '' every ::2 using 2:($3*1e3) with lines lw 2 title '50 %', \
     5 dt 2 lc 'black' title 'goal 5 mm/s'

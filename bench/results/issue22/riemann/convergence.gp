# gnuplot convergence.gp (in bench/results/issue22/riemann): convergence.png from convergence.csv,
# the study lines of study-default.txt, study-riemann.txt, study-freeslip.txt and study-30k.txt
# (the 30 k artificial rows: ../study2-summary.txt, "final", and ../freeslip/runs-2.txt, "freeslip")
set terminal pngcairo size 1300,480 font ',10'
set output 'convergence.png'
set datafile separator ','
set grid
set logscale x
set xrange [1500:40000]
set xtics ('2k' 2000, '8k' 8000, '30k' 30000)
set xlabel 'fluid particles'
set multiplot layout 1,3 title 'Dam break, T <= 3: the artificial viscosity against the Riemann dissipation, with and without its wall term'
set title 'linked front, mean error vs Martin and Moyce, raw'
set key bottom right font ',9'
set ylabel '%'
set yrange [0:18]
plot 'convergence.csv' every ::1 using 2:($1==0?$3:1/0) with linespoints pt 7 lw 2 title 'artificial (default)', \
     '' every ::1 using 2:($1==1?$3:1/0) with linespoints pt 5 lw 2 title 'riemann', \
     '' every ::1 using 2:($1==2?$3:1/0) with linespoints pt 6 dt 2 title 'artificial, free slip', \
     '' every ::1 using 2:($1==3?$3:1/0) with linespoints pt 4 dt 2 title 'riemann, free slip', \
     5 with lines dt 3 lc 'black' title 'goal at 30k: 5 %'
set title 'linked front, with the +0.175 shift of T'
set key top left font ',9'
set yrange [-2:8]
plot 'convergence.csv' every ::1 using 2:($1==0?$4:1/0) with linespoints pt 7 lw 2 title 'artificial (default)', \
     '' every ::1 using 2:($1==1?$4:1/0) with linespoints pt 5 lw 2 title 'riemann', \
     '' every ::1 using 2:($1==2?$4:1/0) with linespoints pt 6 dt 2 title 'artificial, free slip', \
     '' every ::1 using 2:($1==3?$4:1/0) with linespoints pt 4 dt 2 title 'riemann, free slip', \
     2 with lines dt 3 lc 'black' title 'goal: 2 %'
set title 'energy lost by T = 3'
set key top right font ',9'
set ylabel '% of M g a'
set yrange [0:26]
plot 'convergence.csv' every ::1 using 2:($1==0?$7:1/0) with linespoints pt 7 lw 2 title 'artificial (default)', \
     '' every ::1 using 2:($1==1?$7:1/0) with linespoints pt 5 lw 2 title 'riemann', \
     '' every ::1 using 2:($1==2?$7:1/0) with linespoints pt 6 dt 2 title 'artificial, free slip', \
     '' every ::1 using 2:($1==3?$7:1/0) with linespoints pt 4 dt 2 title 'riemann, free slip', \
     3 with lines dt 3 lc 'black' title 'goal at 30k: 3 %'
unset multiplot

# gnuplot causes.gp (from bench/results/issue22): causes.png
set terminal pngcairo size 1200,500 font ',10'
set output 'causes.png'
set datafile separator ','
set style data histograms
set style histogram clustered gap 1
set style fill solid 0.8 border -1
set grid ytics
set key top left
set xtics rotate by -25 offset -1,0
set multiplot layout 1,2 title 'Dam break: issue 22 candidates, one setting changed (WCSPH, T <= 3)'
set title 'linked front (2 nb within 1.5 s) vs Martin and Moyce'
set ylabel 'mean error (%)'
set yrange [0:16]
plot 'causes-table.csv' every ::1 using 2:xtic(1) title '2k', '' every ::1 using 3 title '8k'
set title 'energy lost by T = 3'
set ylabel '% of M g a'
set yrange [0:16]
plot 'causes-table.csv' every ::1 using 4:xtic(1) title '2k', '' every ::1 using 5 title '8k', 3 with lines dt 2 lc 'black' title 'goal (30k): 3 %'
unset multiplot

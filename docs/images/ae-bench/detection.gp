# Drawn by ae-bench --report; `gnuplot detection.gp` in this folder draws it again.
set terminal pngcairo noenhanced size 1000,600 font 'sans,11'
set encoding utf8
set output 'detection.png'
set datafile separator comma
set datafile columnheaders
set grid
set title 'AprilTag detection ratio (mean of the starts)'
set ylabel 'frames with the tag found / frames with it in view'
set yrange [0:1]
set style data histogram
set style histogram clustered gap 2
set style fill solid 0.8 border -1
set xtics rotate by -25
set key outside right top
set rmargin at screen 0.78
plot 'detection.csv' using 2:xtic(1) lc rgb '#0072B2' title 'mean', \
     '' using 3 lc rgb '#56B4E9' title 'detection-focus', \
     '' using 4 lc rgb '#D55E00' title 'gamma-linear', \
     '' using 5 lc rgb '#009E73' title 'gamma-nonlinear', \
     '' using 6 lc rgb '#CC79A7' title 'gradient-ascent', \
     '' using 7 lc rgb '#E69F00' title 'noise-aware'

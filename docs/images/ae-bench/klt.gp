# Drawn by ae-bench --report; `gnuplot klt.gp` in this folder draws it again.
set terminal pngcairo noenhanced size 1000,600 font 'sans,11'
set encoding utf8
set output 'klt.png'
set datafile separator comma
set datafile columnheaders
set grid
set title 'KLT tracks passing the RANSAC homography check (mean ± sd per frame pair, converged part)'
set ylabel 'RANSAC inliers per frame pair'
set yrange [0:*]
set style data histogram
set style histogram errorbars gap 2 lw 1
set style fill solid 0.8 border -1
set xtics rotate by -25
set key outside right top
set rmargin at screen 0.78
plot 'klt.csv' using 2:3:xtic(1) lc rgb '#0072B2' title 'mean', \
     '' using 4:5 lc rgb '#D55E00' title 'gamma-linear', \
     '' using 6:7 lc rgb '#009E73' title 'gamma-nonlinear', \
     '' using 8:9 lc rgb '#CC79A7' title 'gradient-ascent', \
     '' using 10:11 lc rgb '#E69F00' title 'noise-aware'

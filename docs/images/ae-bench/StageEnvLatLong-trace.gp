# Drawn by ae-bench --report; `gnuplot StageEnvLatLong-trace.gp` in this folder draws it again.
set terminal pngcairo noenhanced size 1000,760 font 'sans,11'
set encoding utf8
set output 'StageEnvLatLong-trace.png'
set datafile separator comma
set datafile columnheaders
set grid
set multiplot layout 2,1 title 'StageEnvLatLong: every run frame by frame (solid: from 1/100×, dashed: from 100×)'
set lmargin 12
set rmargin at screen 0.76
set xlabel 'frame'
set key outside right top
set ylabel 'exposure value (ms, shutter × gain)'
set logscale y
plot 'StageEnvLatLong-trace.csv' using 1:($2/1000) with lines lw 2 lc rgb '#0072B2' dt 1 title 'mean from 1/100×', \
     '' using 1:($4/1000) with lines lw 2 lc rgb '#0072B2' dt 2 title 'mean from 100×', \
     '' using 1:($6/1000) with lines lw 2 lc rgb '#D55E00' dt 1 title 'gamma-linear from 1/100×', \
     '' using 1:($8/1000) with lines lw 2 lc rgb '#D55E00' dt 2 title 'gamma-linear from 100×', \
     '' using 1:($10/1000) with lines lw 2 lc rgb '#009E73' dt 1 title 'gamma-nonlinear from 1/100×', \
     '' using 1:($12/1000) with lines lw 2 lc rgb '#009E73' dt 2 title 'gamma-nonlinear from 100×', \
     '' using 1:($14/1000) with lines lw 2 lc rgb '#CC79A7' dt 1 title 'gradient-ascent from 1/100×', \
     '' using 1:($16/1000) with lines lw 2 lc rgb '#CC79A7' dt 2 title 'gradient-ascent from 100×', \
     '' using 1:($18/1000) with lines lw 2 lc rgb '#E69F00' dt 1 title 'noise-aware from 1/100×', \
     '' using 1:($20/1000) with lines lw 2 lc rgb '#E69F00' dt 2 title 'noise-aware from 100×'
unset logscale y
set ylabel 'metric / oracle metric'
plot 'StageEnvLatLong-trace.csv' using 1:3 with lines lw 2 lc rgb '#0072B2' dt 1 notitle, \
     '' using 1:5 with lines lw 2 lc rgb '#0072B2' dt 2 notitle, \
     '' using 1:7 with lines lw 2 lc rgb '#D55E00' dt 1 notitle, \
     '' using 1:9 with lines lw 2 lc rgb '#D55E00' dt 2 notitle, \
     '' using 1:11 with lines lw 2 lc rgb '#009E73' dt 1 notitle, \
     '' using 1:13 with lines lw 2 lc rgb '#009E73' dt 2 notitle, \
     '' using 1:15 with lines lw 2 lc rgb '#CC79A7' dt 1 notitle, \
     '' using 1:17 with lines lw 2 lc rgb '#CC79A7' dt 2 notitle, \
     '' using 1:19 with lines lw 2 lc rgb '#E69F00' dt 1 notitle, \
     '' using 1:21 with lines lw 2 lc rgb '#E69F00' dt 2 notitle
unset multiplot

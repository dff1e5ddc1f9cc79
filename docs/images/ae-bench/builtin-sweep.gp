# Drawn by ae-bench --report; `gnuplot builtin-sweep.gp` in this folder draws it again.
set terminal pngcairo noenhanced size 1000,640 font 'sans,11'
set encoding utf8
set output 'builtin-sweep.png'
set datafile separator comma
set datafile columnheaders
set grid
set title 'builtin: metric against exposure, frame 0 at the oracle''s gain'
set xlabel 'exposure value (ms, shutter × gain)'
set logscale x
set ylabel 'metric / oracle metric (mean: brightness / target)'
set yrange [-0.5:1.5]
set rmargin at screen 0.76
set key outside right top
plot 'builtin-sweep.csv' using (strcol(1) eq 'mean' && strcol(2) eq 'sweep' ? $4/1000 : NaN):5 with lines lw 2 lc rgb '#0072B2' title 'mean', \
     '' using (strcol(1) eq 'mean' && strcol(2) eq 'oracle' ? $4/1000 : NaN):5 with points pt 7 ps 2 lc rgb '#0072B2' notitle, \
     '' using (strcol(1) eq 'mean' && strcol(2) eq 'settled' && strcol(3) eq '1/100×' ? $4/1000 : NaN):5 with points pt 9 ps 2 lc rgb '#0072B2' notitle, \
     '' using (strcol(1) eq 'mean' && strcol(2) eq 'settled' && strcol(3) eq '100×' ? $4/1000 : NaN):5 with points pt 11 ps 2 lc rgb '#0072B2' notitle, \
     '' using (strcol(1) eq 'gamma-linear' && strcol(2) eq 'sweep' ? $4/1000 : NaN):5 with lines lw 2 lc rgb '#D55E00' title 'gamma-linear', \
     '' using (strcol(1) eq 'gamma-linear' && strcol(2) eq 'oracle' ? $4/1000 : NaN):5 with points pt 7 ps 2 lc rgb '#D55E00' notitle, \
     '' using (strcol(1) eq 'gamma-linear' && strcol(2) eq 'settled' && strcol(3) eq '1/100×' ? $4/1000 : NaN):5 with points pt 9 ps 2 lc rgb '#D55E00' notitle, \
     '' using (strcol(1) eq 'gamma-linear' && strcol(2) eq 'settled' && strcol(3) eq '100×' ? $4/1000 : NaN):5 with points pt 11 ps 2 lc rgb '#D55E00' notitle, \
     '' using (strcol(1) eq 'gamma-nonlinear' && strcol(2) eq 'sweep' ? $4/1000 : NaN):5 with lines lw 2 lc rgb '#009E73' title 'gamma-nonlinear', \
     '' using (strcol(1) eq 'gamma-nonlinear' && strcol(2) eq 'oracle' ? $4/1000 : NaN):5 with points pt 7 ps 2 lc rgb '#009E73' notitle, \
     '' using (strcol(1) eq 'gamma-nonlinear' && strcol(2) eq 'settled' && strcol(3) eq '1/100×' ? $4/1000 : NaN):5 with points pt 9 ps 2 lc rgb '#009E73' notitle, \
     '' using (strcol(1) eq 'gamma-nonlinear' && strcol(2) eq 'settled' && strcol(3) eq '100×' ? $4/1000 : NaN):5 with points pt 11 ps 2 lc rgb '#009E73' notitle, \
     '' using (strcol(1) eq 'gradient-ascent' && strcol(2) eq 'sweep' ? $4/1000 : NaN):5 with lines lw 2 lc rgb '#CC79A7' title 'gradient-ascent', \
     '' using (strcol(1) eq 'gradient-ascent' && strcol(2) eq 'oracle' ? $4/1000 : NaN):5 with points pt 7 ps 2 lc rgb '#CC79A7' notitle, \
     '' using (strcol(1) eq 'gradient-ascent' && strcol(2) eq 'settled' && strcol(3) eq '1/100×' ? $4/1000 : NaN):5 with points pt 9 ps 2 lc rgb '#CC79A7' notitle, \
     '' using (strcol(1) eq 'gradient-ascent' && strcol(2) eq 'settled' && strcol(3) eq '100×' ? $4/1000 : NaN):5 with points pt 11 ps 2 lc rgb '#CC79A7' notitle, \
     '' using (strcol(1) eq 'noise-aware' && strcol(2) eq 'sweep' ? $4/1000 : NaN):5 with lines lw 2 lc rgb '#E69F00' title 'noise-aware', \
     '' using (strcol(1) eq 'noise-aware' && strcol(2) eq 'oracle' ? $4/1000 : NaN):5 with points pt 7 ps 2 lc rgb '#E69F00' notitle, \
     '' using (strcol(1) eq 'noise-aware' && strcol(2) eq 'settled' && strcol(3) eq '1/100×' ? $4/1000 : NaN):5 with points pt 9 ps 2 lc rgb '#E69F00' notitle, \
     '' using (strcol(1) eq 'noise-aware' && strcol(2) eq 'settled' && strcol(3) eq '100×' ? $4/1000 : NaN):5 with points pt 11 ps 2 lc rgb '#E69F00' notitle, \
     keyentry with points pt 7 ps 2 lc rgb 'black' title 'oracle', \
     keyentry with points pt 9 ps 2 lc rgb 'black' title 'settled from 1/100×', \
     keyentry with points pt 11 ps 2 lc rgb 'black' title 'settled from 100×'

# Fig. 6: position error after calibration against the number of poses, random and planned
# Data: fig6_planned_vs_random.csv (columns series,name,x,y,y_error,label; the rows of each series together, in order).
# Draw again from the folder holding both files: gnuplot fig6_planned_vs_random.gp
if (!exists("csv_file")) csv_file = "fig6_planned_vs_random.csv"
if (!exists("png_file")) png_file = "fig6_planned_vs_random.png"
if (!exists("svg_file")) svg_file = "fig6_planned_vs_random.svg"
set encoding utf8
set datafile separator ","
set title "Fig. 6: position error after calibration against the number of poses, random and planned\nirb140-paper, 6 trials, 500 candidates, criterion d, noise uniform [-0.5, 0.5] mm; error bars: std over trials" noenhanced
set xlabel "number of measured poses" noenhanced
set xtics 2
set xrange [9:31]
set ylabel "mean position error against the true robot (mm)" noenhanced
set yrange [0:1.5]
set grid xtics ytics lc rgb "#d0d0d0" lw 1, lc rgb "#ececec" lw 1
set key top right box opaque spacing 1.2
set border lw 1.2
set terminal pngcairo size 900,600 enhanced font "Sans,11" background rgb "white"
set output png_file
plot csv_file skip 1 every ::0::7 using 3:4:5 with yerrorlines lw 2 lc rgb "#c0392b" ps 1.1 title "random poses" noenhanced, \
     '' skip 1 every ::8::15 using 3:4:5 with yerrorlines lw 2 lc rgb "#1f618d" ps 1.1 title "planned poses (d)" noenhanced, \
     '' skip 1 every ::16::17 using 3:4 with lines lw 1 lc rgb "#7f8c8d" dt 2 title "30 random poses" noenhanced, \
     '' skip 1 every ::18::18 using 3:4 with points lw 2 lc rgb "#2ca02c" pt 6 ps 1.1 title "fewest planned poses as accurate as 30 random: 21" noenhanced
set output
set terminal svg size 900,600 dynamic enhanced font "Sans,11" background rgb "white"
set output svg_file
replot
set output

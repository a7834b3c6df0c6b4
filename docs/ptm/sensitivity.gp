set datafile separator ','
set terminal pngcairo size 1100,450
set output 'sensitivity.png'
set multiplot layout 1,2
set xlabel 'string noise e [mm]'
set key top left
set ylabel 'position error of the tip [mm]'
set title 'max (solid), mean (dashed)'
plot 'sensitivity.csv' every ::1 using 2:(strcol(1) eq '1-1-1-1-1-1' ? $3 : NaN) with linespoints lc 1 title '1-1-1-1-1-1', '' every ::1 using 2:(strcol(1) eq '1-1-1-1-1-1' ? $4 : NaN) with lines dt 2 lc 1 notitle, 'sensitivity.csv' every ::1 using 2:(strcol(1) eq '3-2-1/A' ? $3 : NaN) with linespoints lc 2 title '3-2-1/A', '' every ::1 using 2:(strcol(1) eq '3-2-1/A' ? $4 : NaN) with lines dt 2 lc 2 notitle, 'sensitivity.csv' every ::1 using 2:(strcol(1) eq '3-2-1/B' ? $3 : NaN) with linespoints lc 3 title '3-2-1/B', '' every ::1 using 2:(strcol(1) eq '3-2-1/B' ? $4 : NaN) with lines dt 2 lc 3 notitle, 'sensitivity.csv' every ::1 using 2:(strcol(1) eq '2-2-2/A' ? $3 : NaN) with linespoints lc 4 title '2-2-2/A', '' every ::1 using 2:(strcol(1) eq '2-2-2/A' ? $4 : NaN) with lines dt 2 lc 4 notitle, 'sensitivity.csv' every ::1 using 2:(strcol(1) eq '2-2-2/B' ? $3 : NaN) with linespoints lc 5 title '2-2-2/B', '' every ::1 using 2:(strcol(1) eq '2-2-2/B' ? $4 : NaN) with lines dt 2 lc 5 notitle
set ylabel 'orientation error [deg]'
plot 'sensitivity.csv' every ::1 using 2:(strcol(1) eq '1-1-1-1-1-1' ? $6 : NaN) with linespoints lc 1 title '1-1-1-1-1-1', '' every ::1 using 2:(strcol(1) eq '1-1-1-1-1-1' ? $7 : NaN) with lines dt 2 lc 1 notitle, 'sensitivity.csv' every ::1 using 2:(strcol(1) eq '3-2-1/A' ? $6 : NaN) with linespoints lc 2 title '3-2-1/A', '' every ::1 using 2:(strcol(1) eq '3-2-1/A' ? $7 : NaN) with lines dt 2 lc 2 notitle, 'sensitivity.csv' every ::1 using 2:(strcol(1) eq '3-2-1/B' ? $6 : NaN) with linespoints lc 3 title '3-2-1/B', '' every ::1 using 2:(strcol(1) eq '3-2-1/B' ? $7 : NaN) with lines dt 2 lc 3 notitle, 'sensitivity.csv' every ::1 using 2:(strcol(1) eq '2-2-2/A' ? $6 : NaN) with linespoints lc 4 title '2-2-2/A', '' every ::1 using 2:(strcol(1) eq '2-2-2/A' ? $7 : NaN) with lines dt 2 lc 4 notitle, 'sensitivity.csv' every ::1 using 2:(strcol(1) eq '2-2-2/B' ? $6 : NaN) with linespoints lc 5 title '2-2-2/B', '' every ::1 using 2:(strcol(1) eq '2-2-2/B' ? $7 : NaN) with lines dt 2 lc 5 notitle
unset multiplot

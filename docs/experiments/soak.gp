set terminal pngcairo size 900,700
set datafile separator ','
set key autotitle columnhead
set output 'soak.png'
set multiplot layout 2,1 title 'The continuous run hour by hour'
set xlabel 'hour'
set ylabel 'error [mm], [deg]'
plot 'soak_hours.csv' using 1:3 with linespoints title 'RMS error [mm]', '' using 1:5 with linespoints title 'RMS error [deg]', '' using 1:4 with linespoints title 'max error [mm]'
set ylabel 'CPU [us]'
plot 'soak_hours.csv' using 1:13 with linespoints title 'estimate (largest)', '' using 1:12 with linespoints title 'sample (largest)', '' using 1:17 with linespoints title 'control (largest)'
unset multiplot

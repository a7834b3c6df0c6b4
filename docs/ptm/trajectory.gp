set datafile separator ','
set terminal pngcairo size 1100,450
set output 'trajectory.png'
set multiplot layout 1,2
set title 'tip path (1 s samples)'
set xlabel 'x [mm]'
set ylabel 'y [mm]'
set zlabel 'z [mm]'
splot 'trajectory_trace.csv' every ::1 using 2:3:4 with lines lw 0.5 notitle
set title 'estimation error (1 s samples)'
set xlabel 't [s]'
set ylabel 'error'
set logscale y
plot 'trajectory_trace.csv' every ::1 using 1:($5 > 0 ? $5 : 1e-16) with lines title 'position [mm]', '' every ::1 using 1:($6 > 0 ? $6 : 1e-16) with lines title 'orientation [deg]'
unset multiplot

set datafile separator ','
set terminal pngcairo size 1400,380
set output 'workspace.png'
set multiplot layout 1,4
set size ratio -1
set palette defined (0 '#d0d0d0', 1 '#3060c0')
unset colorbox
set xrange [-20:20]
set yrange [-20:20]
set object 1 circle at 0,0 size 6.5 front fs empty border lc rgb 'red' lw 2
set title 'z = -14 mm (S1 circle red)'
set xlabel 'x [mm]'
set ylabel 'y [mm]'
plot 'workspace_slice_z-14.csv' every ::1 using 1:2:4 with image notitle
set title 'z = 0 mm (S1 circle red)'
set xlabel 'x [mm]'
set ylabel 'y [mm]'
plot 'workspace_slice_z0.csv' every ::1 using 1:2:4 with image notitle
set title 'z = +14 mm (S1 circle red)'
set xlabel 'x [mm]'
set ylabel 'y [mm]'
plot 'workspace_slice_z+14.csv' every ::1 using 1:2:4 with image notitle
unset object 1
set object 2 rect from -6.5,-14 to 6.5,14 front fs empty border lc rgb 'red' lw 2
set title 'y = 0 (along the file axis)'
set xlabel 'x [mm]'
set ylabel 'z [mm]'
plot 'workspace_slice_y0.csv' every ::1 using 1:3:4 with image notitle
unset multiplot

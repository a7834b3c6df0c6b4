set datafile separator ','
set terminal pngcairo size 1400,450
set output 'interference.png'
set style fill empty
set boxwidth 0.5
set bmargin 5
set xtics rotate by 90 right font ',9'
unset key
set ylabel 'distance [mm]'
set title 'min / quartiles / max over the trajectory'
set yrange [0:*]
plot 'interference.csv' every ::1 using 0:4:3:7:6:xtic(1) with candlesticks whiskerbars notitle, '' every ::1 using 0:5:5:5:5 with candlesticks lc rgb 'black' notitle

set terminal pngcairo size 900,600
set output '../bench/results/accuracy_study_1Hz.png'
set datafile separator ','
set logscale xy
set grid
set key top right
set xlabel 'wall time per frequency point [s]'
set ylabel '|phase error| vs converged reference [deg]'
set title 'DSR point at 1 Hz, 2472 states: error vs cost'
plot '../bench/results/accuracy_study_1Hz.csv' using (strcol(1) eq 'cvode' ? $6 : 1/0):7 with linespoints pt 7 title 'CVODE (rtol 1e-3..1e-8)', \
     '../bench/results/accuracy_study_1Hz.csv' using (strcol(1) eq 'explicit' ? $6 : 1/0):7 with linespoints pt 5 title 'explicit Verlet (safety 0.9..0.225)'

# mu_eff(I) and phi_s(I) of monodisperse frictional spheres (mu_p = 0.3, e_n = 0.5, kt/kn = 2/7,
# kappa = 1e3): shear-sim in the sawtooth cell against LAMMPS (same contact model, periodic
# Lees-Edwards box, validation/lammps/) and published curves (docs/validation.md):
#   Jop, Forterre & Pouliquen, Nature 441, 727 (2006): glass-bead experiments, mu(I) law with
#     mu_s = tan 20.9 deg, mu_2 = tan 32.76 deg, I_0 = 0.279;
#   da Cruz et al., PRE 72, 021309 (2005): 2D DEM disks, mu_p = 0.4: mu = 0.25 + I (shape only).
# Usage: gnuplot -e "cell='a.tsv'; small='b.tsv'; lmp='c.tsv'; le='d.tsv'; lep='e.tsv'; c12='f.tsv'; out='muI.png'" validation/mu_of_I.gp
# cell, small: tab-separated with header row, columns I mu_eff mu_err phi_s phi_err
# lmp: tab-separated with header row, columns I mu phi
# le, lep, c12 (shear-sim's Lees-Edwards box at constant volume / at sigma_zz = 1 kPa, the 12 d x
# 12 d cell; validation/run-le.sh): header row, columns I mu mu_err phi p_zz
set terminal pngcairo size 1100,460 font ",11" noenhanced
set output out
set datafile separator tab
set multiplot layout 1,2
set logscale x
set xrange [5e-4:0.6]
set xlabel "I = rate d sqrt(rho/P)"
set key top left font ",9"
set grid
mus = tan(20.9*pi/180); mu2 = tan(32.76*pi/180); I0 = 0.279
set ylabel "mu_eff = tau / sigma_n"
set yrange [0.15:0.6]
set key bottom right font ",9"
plot mus + (mu2 - mus)/(I0/x + 1) w l lw 2 dt 2 lc rgb "gray40" t "Jop et al. 2006, glass beads (experiment)", \
     (x < 0.3 ? 0.25 + x : 1/0) w l lw 1.5 dt 3 lc rgb "gray60" t "da Cruz et al. 2005, 2D disks mu_p=0.4", \
     lmp u 1:2 every ::0 w lp pt 5 ps 1.3 lw 1.5 lc rgb "#d62728" t "LAMMPS, Lees-Edwards, N=1000", \
     le u 1:2:3 every ::0 w yerrorlines pt 9 ps 1.6 lw 1.5 lc rgb "#2ca02c" t "shear-sim, Lees-Edwards, constant volume, N=1000", \
     lep u 1:2:3 every ::0 w yerrorlines pt 8 ps 1.6 lw 1.5 dt 2 lc rgb "#9467bd" t "shear-sim, Lees-Edwards, sigma_zz = 1 kPa, N=1000", \
     cell u 1:2:3 every ::0 w yerrorlines pt 7 ps 1.2 lw 1.5 lc rgb "#1f77b4" t "shear-sim, 8d x 8d cell, N=900", \
     c12 u 1:2:3 every ::0 w yerrorbars pt 13 ps 1.8 lc rgb "#17becf" t "shear-sim, 12d x 12d cell, N=2025", \
     small u 1:2:4 every ::0 w yerrorlines pt 6 ps 1.2 lw 1 lc rgb "#7f7f7f" t "shear-sim, 5d x 5d cell, N=300 (earlier)"
set ylabel "phi_s"
set yrange [0.53:0.63]
set key top right font ",9"
plot lmp u 1:3 every ::0 w lp pt 5 ps 1.3 lw 1.5 lc rgb "#d62728" t "LAMMPS (imposed phi)", \
     le u 1:4 every ::0 w lp pt 9 ps 1.6 lw 1.5 lc rgb "#2ca02c" t "shear-sim LE (imposed phi)", \
     lep u 1:4 every ::0 w lp pt 8 ps 1.6 lw 1.5 dt 2 lc rgb "#9467bd" t "shear-sim LE, sigma_zz = 1 kPa", \
     c12 u 1:4 every ::0 w p pt 13 ps 1.8 lc rgb "#17becf" t "shear-sim, 12d x 12d", \
     cell u 1:4:5 every ::0 w yerrorlines pt 7 ps 1.2 lw 1.5 lc rgb "#1f77b4" t "shear-sim, 8d x 8d", \
     small u 1:3:5 every ::0 w yerrorlines pt 6 ps 1.2 lw 1 lc rgb "#7f7f7f" t "shear-sim, 5d x 5d (earlier)"
unset multiplot

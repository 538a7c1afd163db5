# Figure 3 of the paper, micromechanics and the critical solid fraction: (a) histograms of the
# contact number N_c of the D3, eta = 1 runs (plateau means, fraction of the slab's grains) at
# their I_cw; (b) Z_c = <N_c> against phi_s; (c) Z_c2 (grains with N_c >= 2) against phi_s, inset
# against phi_s/phi_c; (d) volume fraction of rattlers (N_c <= 1) against I_cw; (e) granular
# temperature T_g/(rate d_aw)^2 against phi_s, inset against |phi_c - phi_s| with the fitted power
# law; (f) phi_c of each GSD against I_GVD with eq. (phic) fitted per friction coefficient.
# Input: data (scripts/fig-data.sh tables), hist (scripts/fig-data.sh hist table), histgsd (its
# GSD, e.g. "D3 1"), curves (fit-phic --curves), constants, out, profile.
# Writes out.png.tmp and out.pdf.tmp.
load "figures/fig-common.gp"
T_g = curves."/T_g.tsv"; phic_IGVD = curves."/phic_IGVD.tsv"
nu_T = const("nu_T"); nu_T_err = consterr("nu_T"); C_T = const("C_T")
beta = const("beta"); beta_err = consterr("beta"); I_g0 = const("I_g0")
# Histograms: runs in increasing I_cw.
nh = int(system(sprintf("awk -F'\\t' 'NR > 1 { if ($1 + 1 > n) n = $1 + 1 } END { print n + 0 }' '%s'", hist)))
array HI[nh > 0 ? nh : 1]
do for [i=1:nh] { HI[i] = real(system(sprintf("awk -F'\\t' 'NR > 1 && $1 == %d { print $2; exit }' '%s'", i - 1, hist))) }
hcol(i) = (nh > 1 ? sprintf("#%02x%02x%02x", 252 - int(200.0 * (i - 1) / (nh - 1)), 146 - int(146.0 * (i - 1) / (nh - 1)), 114 - int(100.0 * (i - 1) / (nh - 1))) : "#a50f15")
histname = sprintf("%s, {/Symbol h} = %s", word(histgsd, 1), word(histgsd, 2))
# Frictions with a phi_c(I_GVD) fit.
mus = system(sprintf("awk -F'\\t' 'NR > 1 && $13 >= 0 && !s[$6]++ { printf \"%%s \", $6 }' '%s'", gsds))
nmu = words(mus)
mucol(j) = word("black #6a3d9a #b15928 #1f78b4 #33a02c", (j - 1) % 5 + 1)

px(c) = 0.06 + c * 0.325
py(r) = (r == 0 ? 0.58 : 0.13)
pw = 0.25; ph = 0.33
panel(c, r) = sprintf("set lmargin at screen %g; set rmargin at screen %g; set bmargin at screen %g; set tmargin at screen %g", px(c), px(c) + pw, py(r), py(r) + ph)
inset(c, r, fx, fy, fw, fh) = sprintf("set lmargin at screen %g; set rmargin at screen %g; set bmargin at screen %g; set tmargin at screen %g", px(c) + fx * pw, px(c) + (fx + fw) * pw, py(r) + fy * ph, py(r) + (fy + fh) * ph)
insetstyle = "set xlabel font ',9' offset 0, 0.5; set ylabel font ',9' offset 1.5, 0; set xtics font ',8' offset 0, 0.3; set ytics font ',8' offset 0.5, 0; unset title; set object 1 rect from graph 0, graph 0 to graph 1, graph 1 behind fc rgb 'white' fs solid 1.0 noborder"
mainstyle = "set xlabel font ',11' offset 0, 0; set ylabel font ',11' offset 0, 0; set xtics font ',11' offset 0, 0; set ytics font ',11' offset 0, 0; unset object 1"

do for [fmt in "png pdf"] {
  if (fmt eq "png") { set terminal pngcairo size 1650,1000 font "Sans,11" } else { set terminal pdfcairo size 1650/72.0,1000/72.0 font "Sans,11" fontscale 1 }
  set output out.".".fmt.".tmp"
  eval fresh
  set multiplot title figtitle("Fig. 3", "contacts, rattlers, granular temperature and the critical solid fraction")
  set grid lc "grey90"
  unset key
  # --- (a) contact-number histograms ------------------------------------------------------------
  eval panel(0, 0)
  set title sprintf("(a) histogram of N_c, %s", histname)
  set xlabel "N_c (contacts of a grain)"
  set ylabel "fraction of grains"
  set xtics 1
  set xrange [-0.7:*]
  set yrange [0:*]
  set offsets 0, 0, graph 0.05, 0
  set style fill solid 0.85 border -1
  if (nh > 0) {
    bw = 0.8 / nh
    set key top right font ",9" title "I_{cw}" samplen 1.5
    plot for [i=1:nh] hist u ($1 == i - 1 ? $3 - 0.4 + (i - 0.5) * bw : NaN):4:(bw) w boxes lc rgb hcol(i) t sprintf("%.3g", HI[i])
    set key notitle
    unset key
  } else {
    set label 1 sprintf("no %s runs in this profile", histname) at graph 0.5, graph 0.5 center
    plot [0:10][0:1] NaN notitle
    unset label 1
  }
  set autoscale x; set autoscale y; set xtics autofreq; set offsets 0, 0, 0, 0
  # --- (b) Z_c against phi_s ---------------------------------------------------------------------
  eval panel(1, 0)
  set title "(b) coordination number Z_c against {/Symbol f}_s"
  set xlabel "{/Symbol f}_s"
  set ylabel "Z_c = <N_c>"
  if (nvalid("phi_s Z_c", 0) > 0) {
    plot for [g=1:ng] runs u (sel(g) ? column("phi_s") : NaN):(sel(g) ? column("Z_c") : NaN):"phi_s_err":"Z_c_err" w xyerrorbars pt PT[g] ps 1.2 lc rgb COL[g] notitle, \
         for [g=1:ng] runs u (selu(g) ? column("phi_s") : NaN):(selu(g) ? column("Z_c") : NaN):"phi_s_err":"Z_c_err" w xyerrorbars pt PT[g]-1 ps 1.2 lc rgb COL[g] notitle
  } else {
    eval nodata("no Z_c in runs.tsv")
  }
  # --- (c) Z_c2 against phi_s, inset against phi_s/phi_c -------------------------------------------
  eval panel(2, 0)
  set title "(c) Z_{c{/Symbol \263}2} (grains with N_c {/Symbol \263} 2) against {/Symbol f}_s"
  set ylabel "Z_{c{/Symbol \263}2}"
  set offsets 0, 0, 0, graph 0.8
  if (nvalid("phi_s Z_c2", 0) > 0) {
    plot for [g=1:ng] runs u (sel(g) ? column("phi_s") : NaN):(sel(g) ? column("Z_c2") : NaN):"phi_s_err":"Z_c2_err" w xyerrorbars pt PT[g] ps 1.2 lc rgb COL[g] notitle, \
         for [g=1:ng] runs u (selu(g) ? column("phi_s") : NaN):(selu(g) ? column("Z_c2") : NaN):"phi_s_err":"Z_c2_err" w xyerrorbars pt PT[g]-1 ps 1.2 lc rgb COL[g] notitle
  } else {
    eval nodata("no Z_{c2} in runs.tsv")
  }
  set offsets 0, 0, 0, 0
  if (nvalid("phi_ratio Z_c2", 1) > 0) {
    eval inset(2, 0, 0.5, 0.2, 0.48, 0.36)
    eval insetstyle
    set xlabel "{/Symbol f}_s/{/Symbol f}_c"; set ylabel "Z_{c{/Symbol \263}2}"
    plot for [g=1:ng] runs u (sel(g) ? column("phi_ratio") : NaN):(sel(g) ? column("Z_c2") : NaN):"phi_ratio_err":"Z_c2_err" w xyerrorbars pt PT[g] ps 0.7 lc rgb COL[g] notitle
    eval mainstyle
  }
  # --- (d) rattler volume fraction against I_cw -------------------------------------------------------
  eval panel(0, 1)
  set title "(d) volume fraction of rattlers (N_c {/Symbol \243} 1)"
  set logscale x; set format x "10^{%L}"; set mxtics 10
  set xlabel "I_{cw}"
  set ylabel "V_{p01}/V_p"
  if (nvalid("I_cw rattler_vol_frac", 0) > 0) {
    plot for [g=1:ng] runs u (sel(g) ? column("I_cw") : NaN):(sel(g) ? column("rattler_vol_frac") : NaN):"I_cw_err":"rattler_vol_frac_err" w xyerrorbars pt PT[g] ps 1.2 lc rgb COL[g] notitle, \
         for [g=1:ng] runs u (selu(g) ? column("I_cw") : NaN):(selu(g) ? column("rattler_vol_frac") : NaN):"I_cw_err":"rattler_vol_frac_err" w xyerrorbars pt PT[g]-1 ps 1.2 lc rgb COL[g] notitle
  } else {
    eval nodata("no rattler volume fraction in runs.tsv")
  }
  unset logscale x; set format x "%g"; unset mxtics
  # --- (e) granular temperature ----------------------------------------------------------------------
  eval panel(1, 1)
  set title "(e) granular temperature against {/Symbol f}_s"
  set xlabel "{/Symbol f}_s"
  set ylabel "T_g / (shear rate · d_{aw})^2"
  set logscale y; set format y "10^{%L}"
  set offsets 0, 0, graph 1.0, 0
  if (nvalid("phi_s theta", 0) > 0) {
    plot for [g=1:ng] runs u (sel(g) ? column("phi_s") : NaN):(sel(g) ? column("theta") : NaN):"phi_s_err":"theta_err" w xyerrorbars pt PT[g] ps 1.2 lc rgb COL[g] notitle, \
         for [g=1:ng] runs u (selu(g) ? column("phi_s") : NaN):(selu(g) ? column("theta") : NaN):"phi_s_err":"theta_err" w xyerrorbars pt PT[g]-1 ps 1.2 lc rgb COL[g] notitle
  } else {
    eval nodata("no T_g in runs.tsv")
  }
  set offsets 0, 0, 0, 0
  if (nvalid("dphi theta", 1) > 0) {
    eval inset(1, 1, 0.5, 0.54, 0.48, 0.44)
    eval insetstyle
    set logscale x; set format x "10^{%L}"
    # (the x label inside the inset, bottom left, where the law leaves no points: below the
    # inset it fell on the main panel's points)
    set xlabel ""; set ylabel ""
    set label 3 "|{/Symbol f}_c - {/Symbol f}_s|" at graph 0.04, graph 0.1 left font ",9" front
    set label 2 (nu_T == nu_T ? sprintf("{/Symbol \265} |{/Symbol f}_c - {/Symbol f}_s|^{-%.2f ± %.2f}", nu_T, nu_T_err) : "power law not fitted") at graph 0.96, graph 0.86 right font ",8" front
    plot for [g=1:ng] runs u (sel(g) ? column("dphi") : NaN):(sel(g) ? column("theta") : NaN):"theta_err" w yerrorbars pt PT[g] ps 0.7 lc rgb COL[g] notitle, \
         T_g u 1:2 w l lw 1.5 dt 2 lc rgb "black" notitle
    unset label 2; unset label 3
    unset logscale x; unset logscale y; set format x "%g"; set format y "%g"
    eval mainstyle
  }
  unset logscale x; unset logscale y; set format x "%g"; set format y "%g"
  # --- (f) phi_c against I_GVD --------------------------------------------------------------------------
  eval panel(2, 1)
  set title "(f) critical solid fraction {/Symbol f}_c against I_{GVD}"
  set xlabel "I_{GVD} = {/Symbol d}_v + S_v {/Symbol d}_v^2"
  set ylabel "{/Symbol f}_c"
  set logscale x; set format x "%g"; set mxtics 10
  pcmin = real(system(sprintf("awk -F'\\t' 'NR > 1 && $13 >= 0 && (m == \"\" || $10 < m) { m = $10 } END { print m }' '%s'", gsds)))
  pcmax = real(system(sprintf("awk -F'\\t' 'NR > 1 && $13 >= 0 && $10 > m { m = $10 } END { print m }' '%s'", gsds)))
  igmin = real(system(sprintf("awk -F'\t' 'NR > 1 && $13 >= 0 && (m == \"\" || $7 < m) { m = $7 } END { print m }' '%s'", gsds)))
  igmax = real(system(sprintf("awk -F'\t' 'NR > 1 && $13 >= 0 && $7 > m { m = $7 } END { print m }' '%s'", gsds)))
  if (nmu > 0) {
    set xrange [igmin / 2 : igmax * 2]
    set yrange [pcmin - 0.6 * (pcmax - pcmin + 0.01) : pcmax + 0.3 * (pcmax - pcmin + 0.01)]
    set key top left font ",9" samplen 1.5 spacing 1.1
    plot for [g=1:ng] gsds u ($1 == g - 1 && FIT[g] >= 0 ? $7 : NaN):10:11 w yerrorbars pt PT[g] ps 1.3 lc rgb COL[g] notitle, \
         for [j=1:nmu] phic_IGVD u ($1 == real(word(mus, j)) ? $2 : NaN):3 w l lw 2 dt 2 lc rgb mucol(j) \
           t (beta == beta ? sprintf("{/Symbol m}_p = %s: {/Symbol f}_{c0} = %.3f ± %.3f", word(mus, j), constg("phi_c0", word(mus, j)), real(system(sprintf("awk -F'\\t' '$1 == \"phi_c0\" && $7 == \"%s\" { print $3 }' '%s'", word(mus, j), constants)))) : ""), \
         NaN w l lc rgb "white" t (beta == beta ? sprintf("{/Symbol b} = %.3f ± %.3f, I_{g0} = %g", beta, beta_err, I_g0) : "eq. (phic) not fitted (too few GSDs)")
    unset key
  } else {
    set label 1 "no GSD with a fitted {/Symbol f}_c" at graph 0.5, graph 0.5 center
    plot [1:10][0:1] NaN notitle
    unset label 1
  }
  set autoscale y; set autoscale x
  unset logscale x
  # --- shared legend -------------------------------------------------------------------------------
  set lmargin at screen 0.05; set rmargin at screen 0.98; set bmargin at screen 0.005; set tmargin at screen 0.055
  unset border; unset xtics; unset ytics; unset xlabel; unset ylabel; unset grid; unset title
  set key at screen 0.5, screen 0.045 center center horizontal maxrows 1 font ",10" samplen 1.5
  set label 4 "(f): lines eq. (phic), {/Symbol f}_c = 1 - (1 - {/Symbol f}_{c0})/[1 + {/Symbol b} ln(1 + I_{GVD}/I_{g0})]".(n_unsteady > 0 ? "; ".unsteady_note : "") at screen 0.5, screen 0.015 center font ",10"
  plot [0:1][0:1] for [g=1:ng] NaN w p pt PT[g] ps 1.3 lc rgb COL[g] t LAB[g]
  unset label 4
  unset multiplot
  unset output
}

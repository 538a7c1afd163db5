# Error against cost per knob of the trade-off study (issue 9): one panel per knob, log-log.
# Input: table (tradeoff/analyse.sh output), out (path without suffix), title_extra. Writes
# out.png.tmp and out.pdf.tmp. y: |deviation from the knob's most accurate setting| in combined
# standard errors (floored at 0.03 so that agreements stay visible; the reference is the black
# label at the bottom); x: CPU seconds of the run
# (a cut of a run is charged its share). The dashed line is 2 standard errors. The output-interval
# panel plots the standard error relative to that of the finest interval against the interval.
set datafile separator tab
set datafile commentschars "#"
if (!exists("title_extra")) title_extra = ""
knobs = "kappa dt box height servo strain window"
kt(k) = k eq "kappa" ? "stiffness {/Symbol k} (labels)" : k eq "dt" ? "time step dt/t_c (labels)" : \
        k eq "box" ? "box side / d_{max} (labels)" : k eq "height" ? "gap height / d_{max} (labels)" : k eq "servo" ? "servo time / default (labels)" : \
        k eq "strain" ? "run length (strain, labels)" : "averaging window W (strain, labels)"
qs = "phi_s mu_eff Z_c T_g"
qt(i) = i == 1 ? "{/Symbol f}_s" : i == 2 ? "{/Symbol m}_{eff}" : i == 3 ? "Z_c" : "T_g"
qc(i) = word("#1b9e77 #d95f02 #7570b3 #e7298a", i)
pts = "A B C D"
pp(j) = int(word("7 5 9 11", j))
ly(j) = 0.025 * 1.5**(j - 1)   # label rows: A lowest, then B, C, D
pn(j) = word("A:D1,I=0.1 B:D3,I=0.1 C:D1,I=3e-3 D:D3,I=3e-3", j)
sel(k, p, q) = sprintf("< awk -F'\t' 'NR==1{for(i=1;i<=NF;i++)c[$i]=i;next} $c[\"knob\"]==\"%s\" && $c[\"point\"]==\"%s\" && $c[\"z_%s\"]!=0 && $c[\"z_%s\"]!=\"nan\" {z=$c[\"z_%s\"]; if(z<0)z=-z; if(z<0.03)z=0.03; print $c[\"cpu\"] \"\t\" z \"\t\" $c[\"value\"]}' %s | sort -g", k, p, q, q, q, table)
selr(k, p) = sprintf("< awk -F'\t' 'NR==1{for(i=1;i<=NF;i++)c[$i]=i;next} $c[\"knob\"]==\"%s\" && $c[\"point\"]==\"%s\" && $c[\"z_phi_s\"]==0 {print $c[\"cpu\"] \"\t\" $c[\"value\"]}' %s", k, p, table)
selo(p, q) = sprintf("< awk -F'\t' 'NR==1{for(i=1;i<=NF;i++)c[$i]=i;next} $c[\"knob\"]==\"output\" && $c[\"point\"]==\"%s\" {if($c[\"value\"]+0<m||m==\"\"){m=$c[\"value\"]+0}; v[NR]=$c[\"value\"]; e[NR]=$c[\"%s_err\"]; if($c[\"value\"]+0==m)e0=$c[\"%s_err\"]} END{for(r in v) print v[r] \"\t\" e[r]/e0}' %s | sort -g", p, q, q, table)
do for [fmt in "png pdf"] {
  if (fmt eq "png") { set terminal pngcairo size 1600,1260 font "Sans,10" } else { set terminal pdfcairo size 16cm,12.6cm font "Sans,5" }
  set output out.".".fmt.".tmp"
  set multiplot layout 3,3 title "Trade-off study: deviation from the most accurate setting against CPU cost".title_extra
  set grid lc "grey90"
  set logscale xy
  set xrange [1:3000]
  set yrange [0.02:100]
  set arrow 1 from graph 0, first 2 to graph 1, first 2 nohead dt 2 lc "black"
  set format y "10^{%L}"
  set ylabel "|deviation| / standard error"
  set xlabel "CPU seconds"
  set key off
  do for [k in knobs] {
    set title kt(k)
    plot for [j=1:4] for [i=1:4] sel(k, word(pts,j), word(qs,i)) u 1:2 w lp pt pp(j) ps 1.2 lw 0.5 lc rgb qc(i) notitle, \
         for [j=1:4] sel(k, word(pts,j), "phi_s") u 1:(ly(j)):3 w labels font ",7" tc "grey30" notitle, \
         for [j=1:4] selr(k, word(pts,j)) u 1:(ly(j)):(sprintf("%s ref %s", word(pts,j), strcol(2))) w labels font ",7" tc "black" notitle
  }
  set title "output interval (standard error / finest)"
  set xlabel "output interval (strain)"
  set ylabel "err / err(finest)"
  unset arrow 1
  set xrange [0.004:1]
  set yrange [0.5:10]
  unset format y
  plot for [j=1:4] for [i=1:4] selo(word(pts,j), word(qs,i)) u 1:2 w lp pt pp(j) lc rgb qc(i) notitle, 1 w l dt 2 lc "black" notitle
  # legend panel
  unset logscale; unset grid; unset border; unset tics; unset xlabel; unset ylabel; unset title
  set xrange [0:1]; set yrange [0:1]
  set key at screen 0.97, 0.31 right top font ",9" box
  plot for [i=1:4] NaN w p pt 7 ps 1.5 lc rgb qc(i) t qt(i), for [j=1:4] NaN w p pt pp(j) lc "black" t pn(j), \
       NaN w l dt 2 lc "black" t "2 standard errors", \
       NaN w p pt 0 lc "white" t "grey: setting (rows A-D", NaN w p pt 0 lc "white" t "from the bottom)", \
       NaN w p pt 0 lc "white" t "black: the reference", NaN w p pt 0 lc "white" t "(most accurate) setting"
  unset multiplot
  unset output
}

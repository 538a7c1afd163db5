#!/usr/bin/env bash
# The time-step check over an ensemble of packings (docs/extremes.md, "Time step, frictionless
# D3_e2_r3"): points of tradeoff/extremes-design.sh TIER=ens whose ids differ only in "-ensN".
#
#   tradeoff/ensemble-dt.sh RUNS.tsv > ensemble-dt.tsv
#
# RUNS.tsv: the per-run table of tradeoff/analyse-extremes.sh (RUNS_OUT=FILE). For each point and
# each of phi_s, mu_eff, Z_c, Tg: the mean over the n seeds at DT (twin 0) and at DT/2 (twin 1),
# and z = |mean_DT - mean_DT/2| / sqrt(s_DT^2/n_DT + s_DT/2^2/n_DT/2), s the seed-to-seed standard
# deviation (it holds the within-run noise too). A single run's error bar cannot see the spread
# between packings; this z can. z_max is the largest of the four; pass = z_max <= Z_TOL (3; with
# n = 3-4 per side the statistic has 4-6 degrees of freedom, so |t| > 3 has a probability of
# 2-4 % by chance). Also the spread itself: sd_phi (seed-to-seed SD of phi_s at DT) against the
# mean within-run error of phi_s. And the paired view: a seed draws the grains and the column of
# both twins, so the difference DT/2 - DT of each seed removes the spread of the grain samples
# (not that of the compaction, which diverges between the twins): dphi_paired is the mean paired
# difference of phi_s and z_paired the largest over the four quantities of |mean| / (SD / sqrt(n))
# (n - 1 degrees of freedom: a flag, not the verdict).
set -euo pipefail
runs=$1
Z_TOL=${Z_TOL:-3}
awk -F'\t' -v OFS='\t' -v zt="$Z_TOL" '
  NR == 1 { for (i = 1; i <= NF; i++) c[$i] = i; next }
  $c["point"] !~ /-ens[0-9]+/ || $c["exit"] != 0 { next }
  { p = $c["point"]; sub(/-ens[0-9]+/, "", p); t = $c["twin"]
    if (!(p in seen)) { seen[p] = 1; order[++np] = p }
    n[p, t]++
    split("phi_s mu_eff Z_c Tg", q, " ")
    for (k = 1; k <= 4; k++) { v = $c[q[k]]; S[p, t, k] += v; SS[p, t, k] += v * v }
    E[p, t] += $c["phi_s_err"]
    sd_ = $c["point"]; sub(/.*-ens/, "", sd_); sub(/[^0-9].*/, "", sd_)
    for (k = 1; k <= 4; k++) X[p, sd_, t, k] = $c[q[k]]
    if (!((p, sd_) in hasseed)) { hasseed[p, sd_] = 1; seeds[p] = seeds[p] " " sd_ } }
  function sd(p, t, k,   m) { m = S[p, t, k] / n[p, t]; return sqrt((SS[p, t, k] - n[p, t] * m * m) / (n[p, t] - 1)) }
  END {
    print "point", "n_dt", "n_half", "phi_s_dt", "phi_s_half", "z_phi_s", "z_mu_eff", "z_Z_c", "z_Tg", "z_max", "sd_phi_seeds", "mean_phi_err_run", "pass", "n_pairs", "dphi_paired", "dphi_paired_se", "z_paired"
    for (j = 1; j <= np; j++) { p = order[j]
      if (n[p, 0] < 2 || n[p, 1] < 2) continue
      zm = 0; line = ""
      for (k = 1; k <= 4; k++) {
        d = S[p, 0, k] / n[p, 0] - S[p, 1, k] / n[p, 1]; e = sqrt(sd(p, 0, k)^2 / n[p, 0] + sd(p, 1, k)^2 / n[p, 1])
        z = (e > 0) ? (d < 0 ? -d : d) / e : 0; if (z > zm) zm = z; line = line sprintf("%.3g", z) OFS }
      # paired differences (seeds with both twins)
      ns = split(seeds[p], sl, " "); zpm = 0; np2 = 0; dm1 = 0; se1 = 0
      for (k = 1; k <= 4; k++) { a = 0; a2 = 0; m2 = 0
        for (i = 1; i <= ns; i++) if (((p, sl[i], 0, k) in X) && ((p, sl[i], 1, k) in X)) {
          d = X[p, sl[i], 1, k] - X[p, sl[i], 0, k]; a += d; a2 += d * d; m2++ }
        if (m2 < 2) continue
        mean = a / m2; v = (a2 - m2 * mean * mean) / (m2 - 1); se = sqrt(v > 0 ? v : 0) / sqrt(m2)
        zp = (se > 0) ? (mean < 0 ? -mean : mean) / se : 0; if (zp > zpm) zpm = zp
        if (k == 1) { np2 = m2; dm1 = mean; se1 = se } }
      printf "%s\t%d\t%d\t%.4f\t%.4f\t%s%.3g\t%.4f\t%.4f\t%s\t%d\t%.4f\t%.4f\t%.3g\n", p, n[p, 0], n[p, 1], S[p, 0, 1] / n[p, 0], S[p, 1, 1] / n[p, 1], line, zm,
             sd(p, 0, 1), E[p, 0] / n[p, 0], (zm <= zt ? "pass" : "FAIL"), np2, dm1, se1, zpm } }' "$runs"

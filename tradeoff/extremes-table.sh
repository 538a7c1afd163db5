#!/usr/bin/env bash
# Markdown table of the extremes verdicts (tradeoff/analyse-extremes.sh output).
#   tradeoff/extremes-table.sh extremes.tsv
# (column `run`: the session whose run gives the row, tradeoff/merge-extremes.sh; s4 = this one)
set -euo pipefail
awk -F'\t' 'NR == 1 { for (i = 1; i <= NF; i++) c[$i] = i
    print "| GSD | mu_p | e_n | I_cw | P (Pa) | kappa | N | exit | max overlap | omega | omega_L | energy residual | phi_s | mu_eff | Z_c | z_dt | z_P | pass | fails | run |"
    print "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|"; next }
  function f(x, fmt) { return (x == "nan" || x == "") ? "-" : sprintf(fmt, x) }
  { printf "| %s | %s | %s | %s | %s | %s | %s | %s | %s | %s | %s | %s | %s | %s | %s | %s | %s | %s | %s | %s |\n",
      ($c["scene"] == "le" ? $c["gsd"] " (LE box)" : $c["gsd"]), $c["mu_p"], $c["en"], $c["I_cw"], $c["pressure"], $c["kappa"], $c["n_particles"], $c["exit"],
      f($c["max_overlap"], "%.3g"), f($c["omega"], "%.3g"), f($c["omega_L"], "%.3g"), f($c["energy_res"], "%.2g"),
      ($c["phi_s"] == "nan" ? "-" : sprintf("%.3f ± %.3f", $c["phi_s"], $c["phi_s_err"])),
      ($c["mu_eff"] == "nan" ? "-" : sprintf("%.3f ± %.3f", $c["mu_eff"], $c["mu_eff_err"])),
      ($c["Z_c"] == "nan" ? "-" : sprintf("%.2f ± %.2f", $c["Z_c"], $c["Z_c_err"])),
      f($c["z_dt"], "%.2g"), f($c["z_P"], "%.2g"), ($c["pass"] == 1 ? "pass" : $c["pass"] == "refused" ? "refused" : $c["pass"] == "warned" ? "warned" : "FAIL"), $c["fails"],
      (!("session" in c) || $c["session"] == "new") ? "s4" : "s" $c["session"] }' "$1"

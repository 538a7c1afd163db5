#!/usr/bin/env bash
# Analysis of the trade-off study: one row per (point, knob, setting) with its cost and the plateau
# means of phi_s, mu_eff, Z_c, T_g (steady-extract), and their deviation from the most accurate
# setting of that knob in units of the combined standard error.
#
#   tradeoff/analyse.sh DESIGN RUNS_DIR [BIN_DIR] > tradeoff.tsv
#
# Rows per point: every simulated setting (knob kappa, dt, box, height, servo; the base run cut at the
# knob rows' strain is the centre of every knob), and, cut from the base run (A, B: run LONG x the
# knob strain), the knobs
#   strain   run length: the series truncated at S (automatic plateau start);
#   window   averaging window W after a fixed discard of 1 strain (--from-strain 1, cut at 1 + W);
#   output   output interval: every k-th row of the whole base run (k = 1, 2, 5, 10, 25), and a
#            run with a finer interval (design row `output`), compared whole.
# Cost: cpu = user + system CPU seconds of shear-sim (/usr/bin/time); a cut run is charged the
# compaction steps plus the kept shear steps at the run's CPU seconds per step. The summary line's
# wall seconds are reported as `wall`. Deviations: z_Q = (Q - Q_ref)/sqrt(e^2 + e_ref^2) for
# independent runs; for cuts of one run (strain, window) the reference contains the cut, and the
# difference has the variance e^2 - e_ref^2 (nested means), so z_Q = (Q - Q_ref)/sqrt(|e^2 - e_ref^2|).
# Reference = the most accurate setting: the largest kappa, box, height, strain, window; the smallest dt
# and output interval; servo factor 1 (the default).
set -euo pipefail
design=$1 runs=$2 bin=${3:-build/bin}
Q="phi_s mu_eff Z_c T_g"
tmp=$(mktemp -d); trap 'rm -rf "$tmp"' EXIT
col() { awk -F'\t' -v id="$2" -v k="$3" '/^#/ {next} !h {for (i = 1; i <= NF; i++) c[$i] = i; h = 1; next} $c["id"] == id {print $c[k]}' "$1"; }
# extract TSV SPEC: SPEC = "all", "cut S", "from F cut S", "every K"; prints the steady-extract row
extract() {
  local tsv=$1 mode=$2 a=${3:-} b=${4:-}
  local args=()
  case $mode in
    all) cat "$tsv" ;;
    cut) awk -F'\t' -v s="$a" '/^#/ {print; next} !h {for (i = 1; i <= NF; i++) if ($i == "strain") c = i; h = 1; print; next} $c <= s + 1e-9' "$tsv" ;;
    every) awk -F'\t' -v k="$a" '/^#/ {print; next} !h {h = 1; print; next} (n++ % k) == 0' "$tsv" ;;
  esac >"$tmp/in.tsv"
  [[ $mode == cut && -n $b ]] && args=(--from-strain "$b")
  "$bin/steady-extract" "${args[@]}" "$tmp/in.tsv" 2>"$tmp/warn" | awk -F'\t' '/^#/ {next} {print}'
}
# cost RUN FRACTION: CPU seconds charged to the first FRACTION of the run's shear steps
cost() {
  local id=$1 frac=$2
  awk -v f="$frac" -v cpu="$(tail -n 1 "$runs/$id.cpu" | awk '{print $1 + $2}')" '
    /shear-sim: done:/ { tot = $3 + 0; for (i = 1; i <= NF; i++) { if ($i == "shear:") sh = $(i + 1) + 0; if ($i == "s;" && !w) w = $(i - 1) + 0 } }
    END { comp = tot - sh; printf "%.6g\t%.6g\t%.6g\n", cpu * (comp + f * sh) / tot, w * (comp + f * sh) / tot, comp + f * sh }' "$runs/$id.err"
}
FIELDS="n_particles kappa kn dt d_aw I_cw phi_s phi_s_err mu_eff mu_eff_err Z_c Z_c_err T_g T_g_err sigma_n sigma_n_err max_overlap elastic_energy plateau_start n_eff steady"
pick() {  # stdin: the header and the row of steady-extract; prints the FIELDS of the row
  awk -F'\t' -v f="$FIELDS" 'BEGIN {n = split(f, F, " ")} NR == 1 {for (i = 1; i <= NF; i++) c[$i] = i; next}
    {s = ""; for (k = 1; k <= n; k++) s = s (k > 1 ? "\t" : "") (F[k] in c ? $c[F[k]] : "nan"); print s}'
}
emit() {  # emit POINT KNOB VALUE RUN NESTED FRAC extract-args...
  local pt=$1 knob=$2 val=$3 id=$4 nested=$5 frac=$6; shift 6
  local out
  out=$(extract "$runs/$id.tsv" "$@") || { echo "analyse.sh: warning: $pt $knob $val: steady-extract failed: $(cat "$tmp/warn")" >&2; return 0; }
  printf '%s\t%s\t%s\t%s\t%s\t%s\t%s\n' "$pt" "$knob" "$val" "$id" "$nested" "$(cost "$id" "$frac")" "$(echo "$out" | pick)"
}
{
printf 'point\tknob\tvalue\trun\tnested\tcpu\twall\tsteps\t%s\n' "$(echo "$FIELDS" | tr ' ' '\t')"
for pt in $(awk -F'\t' '/^#/ {next} NR > 1 {print $2}' "$design" | sort -u); do
  base=$pt-base
  [[ -f $runs/$base.rc && $(cat "$runs/$base.rc") == 0 ]] || { echo "analyse.sh: warning: $base not done" >&2; continue; }
  s_long=$(col "$design" "$base" strain)
  s_knob=$(awk -F'\t' -v p="$pt" '/^#/ {next} NR > 1 && $2 == p && $3 != "base" && $3 != "output" {print $15; exit}' "$design")
  [[ -n $s_knob ]] || s_knob=$s_long
  fk=$(awk -v a="$s_knob" -v b="$s_long" 'BEGIN {print a / b}')
  # the centre of every knob: the base run cut at the knob rows' strain
  while IFS=$'\t' read -r knob v0; do
    emit "$pt" "$knob" "$v0" "$base" 0 "$fk" cut "$s_knob"
  done < <(printf 'kappa\t%s\ndt\t%s\nbox\t%s\nheight\t%s\nservo\t1\n' "$(col "$design" "$base" kappa)" "$(col "$design" "$base" dt_frac)" "$(col "$design" "$base" box_dmax)" "$(col "$design" "$base" height_dmax)")
  # simulated settings
  while IFS=$'\t' read -r id knob val; do
    [[ -f $runs/$id.rc ]] || continue
    if [[ $(cat "$runs/$id.rc") != 0 ]]; then echo "analyse.sh: warning: $id exited $(cat "$runs/$id.rc")" >&2; continue; fi
    if [[ $knob == output ]]; then emit "$pt" "$knob" "$val" "$id" 2 1 all
    else emit "$pt" "$knob" "$val" "$id" 0 1 cut "$s_knob"; fi
  done < <(awk -F'\t' -v p="$pt" '/^#/ {next} NR > 1 && $2 == p && $3 != "base" {print $1 "\t" $3 "\t" $4}' "$design")
  # cuts of the base run: run length, averaging window, output interval
  for f in 0.2 0.3 0.5 0.7 1; do
    s=$(awk -v f="$f" -v s="$s_long" 'BEGIN {print f * s}')
    emit "$pt" strain "$s" "$base" 1 "$f" cut "$s"
  done
  for w in 0.5 1 2 4 8 16; do
    awk -v w="$w" -v s="$s_long" 'BEGIN {exit !(1 + w <= s + 1e-9)}' || continue
    emit "$pt" window "$w" "$base" 1 "$(awk -v w="$w" -v s="$s_long" 'BEGIN {print (1 + w) / s}')" cut "$(awk -v w="$w" 'BEGIN {print 1 + w}')" 1
  done
  oe=$(col "$design" "$base" output_every)
  for k in 1 2 5 10 25; do
    emit "$pt" output "$(awk -v k="$k" -v o="$oe" 'BEGIN {print k * o}')" "$base" 2 1 every "$k"
  done
done
} >"$tmp/rows.tsv"
# deviations from the reference of each (point, knob)
awk -F'\t' -v OFS='\t' -v q="$Q" '
  BEGIN { nq = split(q, QN, " ") }
  NR == 1 { for (i = 1; i <= NF; i++) c[$i] = i; h = $0; for (k = 1; k <= nq; k++) h = h OFS "z_" QN[k]; print h; next }
  { row[NR] = $0; key = $c["point"] SUBSEP $c["knob"]; v = $c["value"] + 0; kn = $c["knob"]
    better = (kn == "kappa" || kn == "box" || kn == "height" || kn == "strain" || kn == "window") ? v : (kn == "servo") ? -(v > 1 ? v : 1 / v) : -v
    if (!(key in best) || better > best[key]) { best[key] = better; ref[key] = NR }
    for (k = 1; k <= nq; k++) { val[NR, k] = $c[QN[k]]; err[NR, k] = $c[QN[k] "_err"] }
    K[NR] = key; nest[NR] = $c["nested"] }
  END { for (r = 2; r <= NR; r++) { s = row[r]; f = ref[K[r]]
          for (k = 1; k <= nq; k++) {
            if (r == f) { s = s OFS 0; continue }
            d = val[r, k] - val[f, k]
            e2 = (nest[r] == 1) ? err[r, k]^2 - err[f, k]^2 : err[r, k]^2 + err[f, k]^2
            if (e2 < 0) e2 = -e2
            s = s OFS ((e2 > 0) ? sprintf("%.4g", d / sqrt(e2)) : "nan") }
          print s } }' "$tmp/rows.tsv"

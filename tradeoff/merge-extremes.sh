#!/usr/bin/env bash
# One verdict table from this session's analysis and an earlier session's, for the points of the
# design that were not rerun (their rows are taken as they were, marked with that session):
#
#   tradeoff/merge-extremes.sh DESIGN NEW.tsv OLD.tsv OLD_SESSION > extremes.tsv
#
# NEW.tsv: tradeoff/analyse-extremes.sh output (has omega_L and scene); OLD.tsv: an earlier one
# (tradeoff/results/extremes-session3.tsv). Output: NEW's columns plus `session` (NEW rows: "new";
# OLD rows: OLD_SESSION, omega_L "nan", scene "cell"), in the order of the design's points; a
# design point in neither table is left out.
set -euo pipefail
design=$1 new=$2 old=$3 sess=$4
awk -F'\t' -v OFS='\t' -v sess="$sess" '
  FNR == 1 { f++ }
  f == 1 { if (FNR > 1 && $3 == 0 && !($2 in seen)) { seen[$2] = 1; order[++n] = $2 }; next }
  f == 2 && FNR == 1 { nh = NF; for (i = 1; i <= NF; i++) { hn[i] = $i; cn[$i] = i }; head = $0; next }
  f == 2 { N[$2] = $0; next }
  f == 3 && FNR == 1 { for (i = 1; i <= NF; i++) co[$i] = i; next }
  f == 3 { O[$2] = $0; next }
  END {
    print head, "session"
    for (k = 1; k <= n; k++) { p = order[k]
      if (p in N) { print N[p], "new"; continue }
      if (!(p in O)) continue
      split(O[p], v, "\t"); line = ""
      for (i = 1; i <= nh; i++) {
        x = (hn[i] in co) ? v[co[hn[i]]] : (hn[i] == "scene" ? "cell" : "nan")
        line = line (i > 1 ? OFS : "") x }
      print line, sess } }' <(grep -v '^#' "$design") "$new" "$old"

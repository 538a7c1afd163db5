#!/usr/bin/env bash
# The Verlet list against brute force through whole runs (validation/list-check.cpp): the
# Lees-Edwards box (constant volume and with its barostat) and the sawtooth cell, on the
# benchmark's 10:1 mix (d in [1, 10] cm, pdf ~ d^-2) and a 3:1 one (d in [1, 3] cm), in boxes of
# 300 to 2000 grains, where a level of the neighbour grid has few cells per side and grains cross
# the periodic boundaries often. Every check is O(N^2): about 45 minutes on one core.
#
# Usage: validation/run-list-check.sh BUILD_DIR [OUT_DIR]
#   BUILD_DIR: a CMake build directory (list-check is built there if missing).
#   OUT_DIR [BUILD_DIR/list-check]: the diameter tables and one log per case.
# Exit 0 when every case lists every overlapping pair; 1 otherwise (the failing cases named).
set -euo pipefail
case "${1:-}" in
  -h | --help) sed -n '2,11p' "$0" | sed 's/^# \{0,1\}//'; exit 0 ;;
  "") sed -n '2,11p' "$0" | sed 's/^# \{0,1\}//' >&2; exit 2 ;;
esac
BUILD=$1
OUT=${2:-$BUILD/list-check}
[ -x "$BUILD/bin/list-check" ] || cmake --build "$BUILD" --target list-check >/dev/null
[ -x "$BUILD/bin/gsd-gen" ] || cmake --build "$BUILD" --target gsd-gen >/dev/null
mkdir -p "$OUT"
gen() {  # name dmax n seed
  local f="$OUT/$1.tsv"
  [ -s "$f" ] || "$BUILD/bin/gsd-gen" --dist D3 --eta 1 --dmin 0.01 --dmax "$2" -n "$3" --seed "$4" -o "$f" 2>/dev/null
  echo "$f"
}
failed=()
run() {  # name args...
  local name=$1
  shift
  if nice -n 10 "$BUILD/bin/list-check" "$@" >"$OUT/$name.log" 2>&1; then
    echo "ok      $name: $(tail -1 "$OUT/$name.log")"
  else
    echo "FAILED  $name: $(tail -1 "$OUT/$name.log")"
    failed+=("$name")
  fi
}
for n in 300 500 1000 2000; do
  run "le-d10-$n" le "$(gen d10-$n 0.1 $n 2)"
  run "le-d3-$n" le "$(gen d3-$n 0.03 $n 3)"
done
for n in 500 1000; do
  run "lep-d10-$n" lep "$(gen d10-$n 0.1 $n 2)"
  run "lep-d3-$n" lep "$(gen d3-$n 0.03 $n 3)"
  run "le2-d10-$n" le "$(gen d10-$n 0.1 $n 2)" --threads 2
  run "le2-d3-$n" le "$(gen d3-$n 0.03 $n 3)" --threads 2
done
# (the cell of 1000 grains of the 10:1 mix has no measuring slab between its 10 cm teeth)
run "cell-d10-2000" cell "$(gen d10-2000 0.1 2000 2)" --every 50 --strain 0.5
for n in 1000 2000; do
  run "cell-d3-$n" cell "$(gen d3-$n 0.03 $n 3)" --every 50 --strain 0.5
done
if [ ${#failed[@]} -gt 0 ]; then
  echo "run-list-check: ${#failed[@]} case(s) missed a pair or failed: ${failed[*]}" >&2
  exit 1
fi
echo "run-list-check: every case listed every overlapping pair"

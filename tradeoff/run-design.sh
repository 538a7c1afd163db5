#!/usr/bin/env bash
# Runs the simulations of a design table (tradeoff/design.sh or tradeoff/extremes-design.sh), one
# after the other, each under `nice -n 19` (the study shares the machine):
#
#   tradeoff/run-design.sh DESIGN OUT_DIR [BIN_DIR] [GSD_TABLE]
#
# DESIGN columns: id gsd mu_p en pressure I_cw kappa dt_frac box_dmax height_dmax strain
# output_every servo_factor seed, optional scene (cell, the default, or le), keep_compacted (1:
# also save the packing at the start of the shear, OUT/<id>.compacted.ckpt) and twin_of (an id
# whose compacted packing this run shears, `shear-sim --resume ... --dt-frac dt_frac`: the twin
# differs from it only in the shear phase; it must come after that id); further columns are ignored. gsd is an id of the GSD table
# (data/gsd_table.tsv) or mono_D (one size D in m). The rate is I_cw sqrt(P/rho)/d_aw (d_aw of the
# law, as in data/sweeps), the box lx = ly = box_dmax d_max, the grains fill a column
# box_dmax^2 height_dmax d_max^3 at solid fraction 0.6 (as scripts/run-step.sh). servo_factor f != 1
# passes --servo-tau f t_s0 with t_s0 = sqrt(t_c/rate) kappa^(-1/4) the simulator's default
# (docs/shear-sim.md; t_c of two d_aw grains).
#
# Per run: OUT/<id>.tsv (shear-sim --tsv: the series with provenance), .err (stderr incl. the
# summary line), .cpu (user and system CPU seconds of shear-sim, /usr/bin/time), .rc (exit code;
# its presence marks the run done: re-running skips it). ONLY=REGEX restricts to matching ids;
# NICE (default 19) the niceness; a file OUT_DIR/STOP stops the list before the next run.
set -euo pipefail
design=$1 out=$2 bin=${3:-build/bin} table=${4:-data/gsd_table.tsv}
NICE=${NICE:-19}
ONLY=${ONLY:-.}
RHO=2500
mkdir -p "$out"
col() { awk -F'\t' -v k="$2" '!/^#/ && !h {for (i = 1; i <= NF; i++) if ($i == k) c = i; h = 1; next} !/^#/ && c {print $c}' "$1"; }
gsdrow() {  # gsdrow ID -> "dist eta dmin dmax d_aw" (mono_D: "mono - D D D")
  case $1 in
    mono_*) local d=${1#mono_}; echo "mono - $d $d $d" ;;
    *) awk -F'\t' -v id="$1" '/^#/ {next} !h {for (i = 1; i <= NF; i++) c[$i] = i; h = 1; next}
         $c["id"] == id {print $c["dist"], $c["eta"], $c["dmin"], $c["dmax"], $c["d_aw"]; f = 1}
         END {if (!f) {print "run-design.sh: error: GSD " id " is not in the table" > "/dev/stderr"; exit 2}}' "$table" ;;
  esac
}
{ read -r header <&3; IFS=$'\t' read -r -a H <<<"$header"
  while IFS=$'\t' read -r -a V <&3; do
    [[ ${#V[@]} -eq 0 || ${V[0]} == \#* ]] && continue
    declare -A r=()
    for i in "${!H[@]}"; do r[${H[$i]}]=${V[$i]:-}; done
    id=${r[id]}
    [[ $id =~ $ONLY ]] || continue
    [[ -f $out/$id.rc ]] && continue
    [[ -f $out/STOP ]] && { echo "run-design.sh: $out/STOP exists: stopping before $id" >&2; break; }
    read -r dist eta dmin dmax daw < <(gsdrow "${r[gsd]}")
    diam=$out/diam-${r[gsd]}-b${r[box_dmax]}-h${r[height_dmax]}-s${r[seed]}.tsv
    if [[ ! -s $diam ]]; then
      vol=$(awk -v b="${r[box_dmax]}" -v h="${r[height_dmax]}" -v d="$dmax" 'BEGIN {printf "%.10g", 0.6*b*b*h*d*d*d}')
      if [[ $dist == mono ]]; then
        n=$(awk -v v="$vol" -v d="$dmax" 'BEGIN {printf "%d", v/(3.14159265358979*d*d*d/6) + 0.5}')
        "$bin/gsd-gen" --dist mono --diameter "$dmax" -n "$n" -o "$diam.tmp"
      else
        "$bin/gsd-gen" --dist "$dist" --eta "$eta" --dmin "$dmin" --dmax "$dmax" --solid-volume "$vol" \
          --seed "${r[seed]}" -o "$diam.tmp"
      fi
      mv "$diam.tmp" "$diam"
    fi
    read -r rate lx servo < <(awk -v I="${r[I_cw]}" -v P="${r[pressure]}" -v rho=$RHO -v daw="$daw" \
      -v b="${r[box_dmax]}" -v dmax="$dmax" -v kap="${r[kappa]}" -v en="${r[en]}" -v f="${r[servo_factor]:-1}" 'BEGIN {
        pi = 3.14159265358979; rate = I * sqrt(P / rho) / daw
        l = log(en); xi = -l / sqrt(pi * pi + l * l); kn = kap * P * daw
        meff = rho * pi / 6 * daw * daw * daw / 2; tc = pi * sqrt(meff / kn) / sqrt(1 - xi * xi)
        printf "%.10g %.10g %.10g\n", rate, b * dmax, f * sqrt(tc / rate) * kap ^ -0.25 }')
    extra=()
    [[ ${r[servo_factor]:-1} != 1 ]] && extra=(--servo-tau "$servo")
    # scene = le: the Lees-Edwards box at constant sigma_zz = pressure (no walls, no --lx/--kappa):
    # kn = kappa P d_aw, compressed to solid fraction 0.62 before the shear (docs/shear-sim.md).
    geom=(--lx "$lx" --ly "$lx" --kappa "${r[kappa]}")
    if [[ ${r[scene]:-cell} == le ]]; then
      geom=(--scene le --phi 0.62 --kn "$(awk -v k="${r[kappa]}" -v P="${r[pressure]}" -v d="$daw" 'BEGIN {printf "%.10g", k * P * d}')")
      extra=()
    fi
    [[ ${r[keep_compacted]:-0} == 1 ]] && extra+=(--save-compacted "$out/$id.compacted.ckpt")
    rc=0
    if [[ -n ${r[twin_of]:-} ]]; then
      src=$out/${r[twin_of]}.compacted.ckpt
      [[ -f $src ]] || { echo "run-design.sh: error: $id: no packing $src (run ${r[twin_of]} first, keep_compacted 1)" >&2; exit 1; }
      /usr/bin/time -f '%U %S' -o "$out/$id.cpu" nice -n "$NICE" "$bin/shear-sim" --resume "$src" \
        --dt-frac "${r[dt_frac]}" --tsv --quiet >"$out/$id.tsv.tmp" 2>"$out/$id.err" || rc=$?
    else
    /usr/bin/time -f '%U %S' -o "$out/$id.cpu" nice -n "$NICE" "$bin/shear-sim" --diameters "$diam" \
      --mu "${r[mu_p]}" --en "${r[en]}" --density $RHO --pressure "${r[pressure]}" --rate "$rate" \
      "${geom[@]}" --dt-frac "${r[dt_frac]}" --strain "${r[strain]}" \
      --output-every "${r[output_every]}" --seed "${r[seed]}" --run-id "$id" "${extra[@]}" \
      --tsv --quiet >"$out/$id.tsv.tmp" 2>"$out/$id.err" || rc=$?
    fi
    mv "$out/$id.tsv.tmp" "$out/$id.tsv"
    echo "$rc" >"$out/$id.rc"
    echo "run-design.sh: $id exit $rc, cpu $(tail -n 1 "$out/$id.cpu" 2>/dev/null | awk '{print $1 + $2}') s: $(grep -o 'shear: [0-9]* steps' "$out/$id.err" || true)" >&2
    unset r
  done
} 3< <(grep -v '^#' "$design") </dev/null

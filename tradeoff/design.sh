#!/usr/bin/env bash
# The trade-off study's run list (issue 9): reference points x knobs, one knob at a time.
#
#   tradeoff/design.sh > design.tsv      (environment variables below set the size of the study)
#
# Reference points (mu_p = 0.3, e_n = 0.5, P = 1000 Pa): A = D1_e1_r3 (narrow D1) and B = D3_e2_r3
# (the widest D3 of the quick sweep) at the inertial I_cw = 0.1; C and D = the same GSDs at the
# quasi-static I_cw = 3e-3. Base setting of A, B: kappa = KAPPA (1e4), dt-frac DT (0.02), box
# BOX x BOX d_max (4), gap HEIGHT d_max (5), output every 0.02 strain, default servo; the base run
# is LONG x STRAIN long (2 x 5): the run-length, averaging-window and output-interval knobs are cut
# from it by the analysis (no extra simulation). C, D (20-30x dearer per strain) use QS_KAPPA
# (1e3), QS_DT (0.05), QS_BOX (3) and QS_STRAIN (3) as their base.
# Knobs around the base: kappa in 1e2 ... 1e5 (1e2 is refused by shear-sim's static-overlap
# bound 6 at these GSDs, which needs kappa >= 107-110; 2e2 is the softest point that runs), dt-frac in 0.005 ... 0.08 (0.1 before issue 9; now beyond the dashpot bound 0.0853 at e_n = 0.5), box side in d_max,
# gap height in d_max (tier 2: 4, 8, 10 at A, 8 at B, the box side held at BOX), servo
# time x {0.3, 3, 10}; one run of A as long as its base run with output every 0.005 strain (the
# finest output interval; coarser ones are cut from the base run). Each row has a tier: TIER=1 (default) writes the reduced study that fits in
# about an hour of one core; TIER=2 the full one. Rows come cheapest-first within a tier.
set -euo pipefail
TIER=${TIER:-1}
KAPPA=${KAPPA:-1e4} DT=${DT:-0.02} BOX=${BOX:-4} HEIGHT=${HEIGHT:-5} STRAIN=${STRAIN:-5} LONG=${LONG:-2}
QS_KAPPA=${QS_KAPPA:-1e3} QS_DT=${QS_DT:-0.05} QS_BOX=${QS_BOX:-3} QS_STRAIN=${QS_STRAIN:-3}
OUT_EVERY=${OUT_EVERY:-0.02}
printf 'id\tpoint\tknob\tvalue\ttier\tgsd\tmu_p\ten\tpressure\tI_cw\tkappa\tdt_frac\tbox_dmax\theight_dmax\tstrain\toutput_every\tservo_factor\tseed\n'
rows() {  # rows POINT GSD I KAPPA DT BOX STRAIN SEED "KNOB VALUE TIER ..." (triples)
  local pt=$1 gsd=$2 I=$3 k0=$4 dt0=$5 b0=$6 s0=$7 seed=$8; shift 8
  local knob val tier
  while [[ $# -ge 3 ]]; do
    knob=$1 val=$2 tier=$3; shift 3
    [[ $tier -le $TIER ]] || continue
    local k=$k0 dt=$dt0 b=$b0 h=$HEIGHT s=$s0 f=1 oe=$OUT_EVERY id=$pt-$knob-$val
    case $knob in
      base) s=$(awk -v s="$s0" -v l="$LONG" -v p="$pt" 'BEGIN {print (p == "A" || p == "B") ? s * l : s}'); id=$pt-base ;;
      kappa) k=$val ;; dt) dt=$val ;; box) b=$val ;; height) h=$val ;; servo) f=$val ;;
      output) oe=$val; s=$(awk -v s="$s0" -v l="$LONG" 'BEGIN {print s * l}') ;;  # as long as the base run
    esac
    printf '%s\t%s\t%s\t%s\t%s\t%s\t0.3\t0.5\t1000\t%s\t%s\t%s\t%s\t%s\t%s\t%s\t%s\t%s\n' \
      "$id" "$pt" "$knob" "$val" "$tier" "$gsd" "$I" "$k" "$dt" "$b" "$h" "$s" "$oe" "$f" "$seed"
  done
}
# Tier 1 in priority order: A's cheap knobs and C's base first, the dear settings last.
rows A D1_e1_r3 0.1 "$KAPPA" "$DT" "$BOX" "$STRAIN" 1 base - 1 kappa 1e2 1 kappa 2e2 1 kappa 1e3 1 dt 0.08 1 dt 0.05 1 box 3 1
rows C D1_e1_r3 0.003 "$QS_KAPPA" "$QS_DT" "$QS_BOX" "$QS_STRAIN" 3 base - 1 kappa 1e2 1 kappa 2e2 1
rows A D1_e1_r3 0.1 "$KAPPA" "$DT" "$BOX" "$STRAIN" 1 servo 3 1 servo 0.3 1 dt 0.01 1
rows B D3_e2_r3 0.1 "$KAPPA" "$DT" "$BOX" "$STRAIN" 2 base - 1 kappa 1e3 1 dt 0.08 1 dt 0.05 1 box 3 1
rows A D1_e1_r3 0.1 "$KAPPA" "$DT" "$BOX" "$STRAIN" 1 box 6 1 kappa 1e5 1
rows C D1_e1_r3 0.003 "$QS_KAPPA" "$QS_DT" "$QS_BOX" "$QS_STRAIN" 3 dt 0.08 1 kappa 1e4 1 dt 0.02 1
rows D D3_e2_r3 0.003 "$QS_KAPPA" "$QS_DT" "$QS_BOX" "$QS_STRAIN" 4 base - 1 kappa 1e2 1 kappa 2e2 1 dt 0.08 1
rows A D1_e1_r3 0.1 "$KAPPA" "$DT" "$BOX" "$STRAIN" 1 output 0.005 1
# Tier 2: the rest of the full study.
rows A D1_e1_r3 0.1 "$KAPPA" "$DT" "$BOX" "$STRAIN" 1 servo 10 2 box 5 2 height 4 2 height 8 2 dt 0.005 2 height 10 2 box 8 2
rows B D3_e2_r3 0.1 "$KAPPA" "$DT" "$BOX" "$STRAIN" 2 kappa 1e2 2 kappa 2e2 2 servo 3 2 servo 0.3 2 dt 0.01 2 box 6 2 height 8 2 kappa 1e5 2 dt 0.005 2 box 8 2
rows C D1_e1_r3 0.003 "$QS_KAPPA" "$QS_DT" "$QS_BOX" "$QS_STRAIN" 3 servo 3 2 box 4 2 box 6 2 kappa 1e5 2 dt 0.01 2 dt 0.005 2
rows D D3_e2_r3 0.003 "$QS_KAPPA" "$QS_DT" "$QS_BOX" "$QS_STRAIN" 4 kappa 1e4 2 dt 0.02 2 servo 3 2 box 4 2 kappa 1e5 2 dt 0.01 2

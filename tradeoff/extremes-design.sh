#!/usr/bin/env bash
# The stability grid of issue 9 ("extremes"): mu_p x e_n x GSD x I_cw x pressure, each point also
# at half the time step.
#
#   tradeoff/extremes-design.sh > extremes-design.tsv
#
# Full grid (TIER=2): mu_p {1e-4, 0.1, 0.3, 0.9, 2} x e_n {0.05, 0.5, 0.99} x GSD {mono (size ratio
# 1), D3_e2_r3 (3.16, the widest D3 of the quick sweep), D1_e1_r1 (10), D3_e2_r1 (10, the widest
# D3)} x I_cw {1e-4, 1e-3, 1e-2, 0.1, 1} x P {1000, 50} Pa, each at dt-frac DT and DT/2.
# TIER=ens: the ensemble time-step check of the frictionless D3_e2_r3 points (seeds 7-9, 7-10 at
# I = 0.01; 20 runs, about 40 CPU-minutes), analysed by tradeoff/ensemble-dt.sh. TIER=twins: the
# same with each half-step twin sheared from its point's compacted packing.
# The default (TIER=1) is a reduced subset, ordered by priority (run-design.sh runs it top down,
# so a stopped run keeps the most important points): the whole mu_p x e_n plane for mono at
# I = 0.1 (half-step twins at its corners), the I range 1e-4 ... 1 for mono at mu_p = 0.3,
# e_n = 0.5, the corners of the plane for D3_e2_r3 at I = 1 and 0.01, two points of each 10:1 GSD,
# the pressure pair at one point per GSD, then the corners of the plane at I = 1 for the 10:1 GSDs
# and at I = 1e-3 for every GSD (mono with twins at strain STRAIN/2; D1_e1_r1, D3_e2_r3 with
# twins, D3_e2_r1 at strain STRAIN/8, the 10:1 GSDs without twins).
# e_n = 0.05 runs at DT_LOW_EN (0.02) and its half: shear-sim refuses DT above the dashpot bound
# (0.022 at e_n = 0.05, docs/extremes.md, bound 1); one point at DT shows the refusal (exit 2).
# Tiny systems: box BOX (3) d_max, gap HEIGHT (5) d_max (mono: MONO_BOX (5) x MONO_HEIGHT (8), 229
# grains, so that the cell does not crystallise; the 10:1 GSDs: 2.1 x 4 d_max, the smallest
# periodic box); strain STRAIN (2) for I >= 0.01, STRAIN/2 at 1e-3, STRAIN/8 at 1e-4 (output
# every strain/100); kappa KAPPA (1e3), 1e2 at I = 1e-4 (the soft end the issue allows).
set -euo pipefail
TIER=${TIER:-1}
BOX=${BOX:-3} HEIGHT=${HEIGHT:-5} STRAIN=${STRAIN:-2} KAPPA=${KAPPA:-1e3} DT=${DT:-0.05}
MONO_BOX=${MONO_BOX:-5} MONO_HEIGHT=${MONO_HEIGHT:-8} DT_LOW_EN=${DT_LOW_EN:-0.02}
printf 'id\tpoint\ttwin\ttier\tgsd\tmu_p\ten\tpressure\tI_cw\tkappa\tdt_frac\tbox_dmax\theight_dmax\tstrain\toutput_every\tservo_factor\tseed\tscene\tkeep_compacted\ttwin_of\n'
# row GSD MU EN I P [KAPPA]: one point at DT (DT_LOW_EN at e_n = 0.05; DT_ROW overrides both) and
# its half-step twin; TWIN=0 skips the twin, TWIN_ONLY=1 the point; SHORT=1 runs strain STRAIN/8,
# STRAIN_ROW=S strain S; BOX_ROW, HEIGHT_ROW the cell; SCENE=le the Lees-Edwards box; SEED the
# seed (7; it also draws the grains) (PSFX names the variant in the point id); SHARED=1 shears the
# half-step twin from the point's own compacted packing (keep_compacted, twin_of: run-design.sh).
row() {
  local g=$1 mu=$2 en=$3 I=$4 P=$5 k=${6:-} b=$BOX h=$HEIGHT s DT=$DT
  case $g in *_r1) b=2.1 h=4 ;; mono_*) b=$MONO_BOX h=$MONO_HEIGHT ;; esac
  [[ -n ${BOX_ROW:-} ]] && b=$BOX_ROW
  [[ -n ${HEIGHT_ROW:-} ]] && h=$HEIGHT_ROW
  [[ $en == 0.05 ]] && DT=$DT_LOW_EN
  [[ -n ${DT_ROW:-} ]] && DT=$DT_ROW
  s=$(awk -v s="$STRAIN" -v I="$I" -v sh="${SHORT:-0}" 'BEGIN {print (sh == 1) ? s / 8 : (I >= 0.01) ? s : (I >= 1e-3) ? s / 2 : s / 8}')
  [[ -n ${STRAIN_ROW:-} ]] && s=$STRAIN_ROW
  [[ -n $k ]] || k=$(awk -v I="$I" -v k="$KAPPA" 'BEGIN {print (I < 1e-3) ? 1e2 : k}')
  local pt=$g-mu$mu-en$en-I$I-P$P-k$k${PSFX:-} oe
  oe=$(awk -v s="$s" 'BEGIN {print s / 100}')
  local dts=("$DT") ; [[ ${TWIN:-1} == 1 ]] && dts+=("$(awk -v d="$DT" 'BEGIN {print d / 2}')")
  local tw=0 keep=0 of=
  [[ ${SHARED:-0} == 1 ]] && keep=1
  for dt in "${dts[@]}"; do
    [[ ${TWIN_ONLY:-0} == 1 && $tw == 0 ]] && { tw=1; continue; }
    printf '%s\t%s\t%s\t%s\t%s\t%s\t%s\t%s\t%s\t%s\t%s\t%s\t%s\t%s\t%s\t1\t%s\t%s\t%s\t%s\n' "$pt-dt$dt" "$pt" "$tw" "${T:-1}" \
      "$g" "$mu" "$en" "$P" "$I" "$k" "$dt" "$b" "$h" "$s" "$oe" "${SEED:-7}" "${SCENE:-cell}" "$keep" "$of"
    [[ ${SHARED:-0} == 1 ]] && keep=0 of=$pt-dt$dt
    tw=1
  done
}
if [[ $TIER == ens ]]; then
  # The time-step check of the frictionless D3_e2_r3 points over an ensemble of packings (session
  # 5; tradeoff/ensemble-dt.sh): each seed draws other grains and another column, so the twins at
  # DT and DT/2 are compared through the seed-to-seed spread, which the single pairs of the
  # reduced grid could not see (docs/extremes.md, "Time step, frictionless D3_e2_r3").
  T=ens
  for seed in 7 8 9; do
    for en in 0.05 0.99; do SEED=$seed PSFX=-ens$seed row D3_e2_r3 1e-4 $en 1e-3 1000; done
    SEED=$seed PSFX=-ens$seed row D3_e2_r3 1e-4 0.99 0.01 1000
  done
  SEED=10 PSFX=-ens10 row D3_e2_r3 1e-4 0.99 0.01 1000
  exit 0
fi
if [[ $TIER == twins ]]; then
  # The same points and seeds, each half-step twin sheared from its point's own compacted packing
  # (`shear-sim --resume COMPACTED --dt-frac DT/2`, session 6): a paired difference then comes from
  # the shear alone, not from the compaction (docs/extremes.md, "Time step, frictionless
  # D3_e2_r3"). Analysed by tradeoff/ensemble-dt.sh like TIER=ens (ids "-ensN-pk").
  T=twins
  for seed in 7 8 9; do
    for en in 0.05 0.99; do SHARED=1 SEED=$seed PSFX=-ens$seed-pk row D3_e2_r3 1e-4 $en 1e-3 1000; done
    SHARED=1 SEED=$seed PSFX=-ens$seed-pk row D3_e2_r3 1e-4 0.99 0.01 1000
  done
  SHARED=1 SEED=10 PSFX=-ens10-pk row D3_e2_r3 1e-4 0.99 0.01 1000
  exit 0
fi
if [[ $TIER -ge 2 ]]; then
  T=2
  for g in mono_0.05 D3_e2_r3 D1_e1_r1 D3_e2_r1; do for I in 1 0.1 0.01 1e-3 1e-4; do
    for mu in 1e-4 0.1 0.3 0.9 2; do for en in 0.05 0.5 0.99; do for P in 1000 50; do
      row $g $mu $en $I $P
    done; done; done
  done; done
  exit 0
fi
T=1
# mono: the whole mu_p x e_n plane at I = 0.1 (half-step twins at the corners), then the I range.
for mu in 1e-4 0.1 0.3 0.9 2; do for en in 0.05 0.5 0.99; do
  TWIN=0; [[ ($mu == 1e-4 || $mu == 2) && $en != 0.5 ]] && TWIN=1
  TWIN=$TWIN row mono_0.05 $mu $en 0.1 1000
done; done
TWIN=0 DT_ROW=$DT PSFX=-dtmax row mono_0.05 0.3 0.05 0.1 1000   # above the dashpot bound: refused up front
for I in 1 0.01 1e-3 1e-4; do row mono_0.05 0.3 0.5 $I 1000; done
TWIN=0 row mono_0.05 0.3 0.5 1 1000 1e2
TWIN=0 row mono_0.05 0.3 0.5 1 1000 1e4
# 3.16:1 (D3_e2_r3): corners of the mu_p x e_n plane at I = 1 and 0.01.
# (mu_p = 1e-4, e_n = 0.99 at I = 0.01 also at strain 3 STRAIN, and at DT/2 against DT/4: its
# 2-strain twins differed by 5.6 errors in phi_s in session 3, a slow transient or a time-step effect.)
for I in 1 0.01; do for mu in 1e-4 2; do for en in 0.05 0.99; do row D3_e2_r3 $mu $en $I 1000; done; done; done
STRAIN_ROW=$(awk -v s="$STRAIN" 'BEGIN {print 3 * s}') PSFX=-long row D3_e2_r3 1e-4 0.99 0.01 1000
DT_ROW=$(awk -v d="$DT" 'BEGIN {print d / 2}') PSFX=-fine row D3_e2_r3 1e-4 0.99 0.01 1000  # DT/2 against DT/4
SEED=8 PSFX=-seed8 row D3_e2_r3 1e-4 0.99 0.01 1000  # other grains and column: a realisation?
# 10:1: uniform D1 and the widest D3 at I = 0.1 and 1 (kappa 1e3; 1e4 at I = 1 for the widest).
for I in 0.1 1; do TWIN=0 row D1_e1_r1 0.3 0.5 $I 1000; TWIN=0 row D3_e2_r1 0.3 0.5 $I 1000; done
TWIN=0 row D3_e2_r1 0.3 0.5 1 1000 1e4
# The pressure pair (50 / 1000 Pa) at one point per GSD (D1_e1_r1 in a 4 x 4 x 6 d_max cell of
# about 330 grains: the 60-grain cell holds about one largest grain, its two runs differed by 3.6
# errors in phi_s in session 3, a realisation, not a pressure effect).
TWIN=0 row mono_0.05 0.3 0.5 0.1 50
TWIN=0 row D3_e2_r3 0.3 0.5 0.01 1000
TWIN=0 row D3_e2_r3 0.3 0.5 0.01 50
TWIN=0 row D3_e2_r1 0.3 0.5 0.1 50
for P in 1000 50; do TWIN=0 BOX_ROW=4 HEIGHT_ROW=6 PSFX=-big row D1_e1_r1 0.3 0.5 0.1 $P; done
# Corners at I = 1 for the 10:1 GSDs and at I = 1e-3 for every GSD (the expensive end).
for g in D1_e1_r1 D3_e2_r1; do for mu in 1e-4 2; do for en in 0.05 0.99; do TWIN=0 row $g $mu $en 1 1000; done; done; done
# Mono at mu_p = 1e-4 (frictionless equal spheres crystallise in the cell at I = 1e-3: phi_s
# 0.716, Z_c 9.1 in session 3) runs in the Lees-Edwards box (SCENE=le) at sigma_zz = P, which has
# no walls to template the order; the frictional mono corners stay in the cell.
for en in 0.05 0.99; do SCENE=le PSFX=-le row mono_0.05 1e-4 $en 1e-3 1000; done
for en in 0.05 0.99; do row mono_0.05 2 $en 1e-3 1000; done
# D3_e2_r3 at STRAIN/2 with twins (the 0.25-strain runs of session 3 compared two compacted states).
for mu in 1e-4 2; do for en in 0.99 0.05; do row D3_e2_r3 $mu $en 1e-3 1000; done; done
for mu in 1e-4 2; do for en in 0.05 0.99; do TWIN=0 SHORT=1 row D1_e1_r1 $mu $en 1e-3 1000; done; done
# D3_e2_r1 (1205 grains) at STRAIN/8, no twin: the lead runs these corners to steady state (issue 3).
for mu in 1e-4 2; do for en in 0.99 0.05; do TWIN=0 SHORT=1 row D3_e2_r1 $mu $en 1e-3 1000; done; done

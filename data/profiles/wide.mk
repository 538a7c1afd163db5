# Profile "wide": the quick sweep (same GSDs, I_cw, seeds, gap, stiffness, time step, strain) in a
# cell 7 x 7 d_max wide instead of 5 x 5 (about twice the grains). Its constants against quick's
# measure what quick's system size costs in alpha_phi, beta and phi_c (issue 9, docs/tradeoff.md).
# About 2x quick's CPU time (make estimate PROFILE=wide).
# sweep: scripts/make-sweep.sh data/gsd_table.tsv "D1_e1_r3 D1_e0.3_r3 D2_e1.5_r3 D2_e0.5_r3 \
#   D3_e1_r3 D3_e2_r3" "0.005 0.02 0.08 0.3" 0.3 1000 7 5 1000 0.05 5 0.02 > data/sweeps/wide.tsv
RCP_RODS    := 200000
RCP_REPEATS := 10
STEADY_ARGS := --min-n-eff 8
FIT_ARGS    := --skip-small-groups

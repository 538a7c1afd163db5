# Profile "tall": the quick sweep (same GSDs, I_cw, seeds, box side, stiffness, time step, strain)
# in a gap 10 d_max high instead of 5 (about twice the grains). The trade-off study (issue 9,
# docs/tradeoff.md, knob "height") found the gap to be a knob for phi_s: at I_cw = 0.1 the narrow
# D1 is 0.009 less dense in a 5 d_max gap than in a 10 d_max one (7 standard errors), the wide D3
# 0.005 (5 against 8 d_max). Its constants against quick's measure what quick's gap costs in
# alpha_phi, beta and phi_c. About 2x quick's CPU time (make estimate PROFILE=tall).
# sweep: scripts/make-sweep.sh data/gsd_table.tsv "D1_e1_r3 D1_e0.3_r3 D2_e1.5_r3 D2_e0.5_r3 \
#   D3_e1_r3 D3_e2_r3" "0.005 0.02 0.08 0.3" 0.3 1000 5 10 1000 0.05 5 0.02 > data/sweeps/tall.tsv
RCP_RODS    := 200000
RCP_REPEATS := 10
STEADY_ARGS := --min-n-eff 8
FIT_ARGS    := --skip-small-groups

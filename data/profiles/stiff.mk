# Profile "stiff": the quick sweep (same GSDs, I_cw, seeds, box, strain, time step) with grains
# ten times stiffer (kappa 1e4 instead of 1e3), the knob the trade study (docs/tradeoff.md) found
# to move the answers most. Its constants against quick's measure what quick's softness costs in
# alpha_phi, beta and phi_c (issue 9). About 3x quick's CPU time (make estimate PROFILE=stiff).
# sweep: scripts/make-sweep.sh data/gsd_table.tsv "D1_e1_r3 D1_e0.3_r3 D2_e1.5_r3 D2_e0.5_r3 \
#   D3_e1_r3 D3_e2_r3" "0.005 0.02 0.08 0.3" 0.3 1000 5 5 10000 0.05 5 0.02 > data/sweeps/stiff.tsv
RCP_RODS    := 200000
RCP_REPEATS := 10
STEADY_ARGS := --min-n-eff 8
FIT_ARGS    := --skip-small-groups

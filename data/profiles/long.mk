# Profile "long": the quick sweep (same GSDs, I_cw, seeds, box, stiffness, time step) sheared three
# times as far, to strain 15 instead of 5. Its rows are quick's bit for bit up to strain 5 (a
# longer --strain changes no earlier row; only quick's end row, a fraction of a step past 5,
# stands where long has its next output step), so its constants against quick's measure what
# quick's run length costs in alpha_phi, beta and phi_c (issue 9, docs/tradeoff.md: beta 0.124
# at strain 5, 0.094 +- 0.014 at 10, 0.096 +- 0.009 at 15 with the fixed discard below). 2770 s on the shared 2-core machine; about 3x quick's
# shear time (make estimate PROFILE=long).
# sweep: scripts/make-sweep.sh data/gsd_table.tsv "D1_e1_r3 D1_e0.3_r3 D2_e1.5_r3 D2_e0.5_r3 \
#   D3_e1_r3 D3_e2_r3" "0.005 0.02 0.08 0.3" 0.3 1000 5 5 1000 0.05 15 0.02 > data/sweeps/long.tsv
RCP_RODS    := 200000
RCP_REPEATS := 10
# The plateau starts at a fixed strain 3 (the latest automatic start of quick's runs), not at
# steady-extract's automatic start: with it all 24 runs of strain 15 are steady (18 with the
# automatic start, whose start lies past half the run where a slow early drift inflates the
# inefficiency); beta 0.096 +- 0.009, alpha_phi 0.318 +- 0.021 (docs/tradeoff.md, "A fixed
# discard against the automatic start").
STEADY_ARGS := --min-n-eff 8 --from-strain 3
FIT_ARGS    := --skip-small-groups

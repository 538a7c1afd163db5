# Profile "paper": the paper's ranges (its methodology section and appendices): sigma 50-1000 Pa,
# rate 0.01-1 1/s (I_cw 8.7e-4 to 0.62), D1/D2/D3 with three eta each on the three size ranges
# [1, 10], [2, 10], [3.16, 10] cm (the 27 GSDs of data/gsd_set.tsv), mu_p in {1e-4, 0.1, 0.3, 0.9}:
# a full grid of 27 x 4 x 5 pressures x 5 rates = 2700 runs (data/sweeps/paper.tsv). The paper
# states neither the grid points, the system size, the stiffness nor the time step; ours: pressures
# 50 100 200 500 1000 Pa, rates 0.01 0.0316 0.1 0.316 1 1/s (log-spaced), a 5 d_max x 5 d_max box
# 10 d_max high (shear-sim's default box), kappa = k_n/(P d_aw) = 1e4, dt = t_c/20, strain 15,
# the plateau from strain 3. Set by the trade-off study (issue 9, docs/tradeoff.md, "Recommended
# settings"): kappa 1e4 (phi_s within 0.002 of 1e5, quasi-static mu_eff 0.01-0.03 below 1e3's);
# t_c/20 (no time-step effect down to t_c/200; t_c/50, the former setting, cost 2.5x for
# nothing); the 10 d_max gap (a 5 d_max gap puts phi_s 0.008 low); box side 5 (no effect from 3
# to 8 d_max at I = 0.1); strain 15 with a fixed discard of 3 (all of long's runs steady, beta
# converged within its error). Regenerate the sweep with
#   scripts/make-sweep.sh --grid data/gsd_table.tsv "$(grep -v '^#' data/gsd_set.tsv | tail -n +2 | cut -f1 | paste -sd' ')" \
#     "50 100 200 500 1000" "0.01 0.0316 0.1 0.316 1" "0.0001 0.1 0.3 0.9" 5 10 10000 0.05 15 0.02 \
#     > data/sweeps/paper.tsv
# `make -f Makefile.workflow PROFILE=paper` prints the number of runs and the estimated CPU-hours
# first and asks before it starts (YES=1 to skip the question); `make ... estimate PROFILE=paper`
# prints the estimate alone.
CONFIRM_RUNS := yes
RCP_RODS    := 1000000
RCP_REPEATS := 10
STEADY_ARGS := --from-strain 3
FIT_ARGS    := --skip-small-groups

# polyshear workflow: from nothing to every figure and fitted constant of the paper.
#
#   make -f Makefile.workflow            build the tools, run the default profile (quick)
#   make -f Makefile.workflow test       build the tools and run the test suite (ctest)
#   make -f Makefile.workflow PROFILE=smoke|quick|stiff|long|wide|tall|paper
#   make -f Makefile.workflow progress [PROFILE=...]     runs done / running / left, CPU time left
#   make -f Makefile.workflow check [PROFILE=...]        the paper checks and the regression check
#   make -f Makefile.workflow reference-update PROFILE=quick   store the regression reference
# (docs/workflow.md describes every target, the products and the cost model.)
#
# Conventions (Maneage-like): one processing step per rule, each commented with what it does and
# why; outputs are written to a temporary name and moved into place; a failed rule deletes its
# target (.DELETE_ON_ERROR); every product of a profile lives under build/<profile>/.
SHELL := bash
.SHELLFLAGS := -eu -o pipefail -c
.DELETE_ON_ERROR:
.SUFFIXES:
MAKEFLAGS += --no-builtin-rules

PROFILE ?= quick
BUILD   ?= build
BIN     := $(BUILD)/bin
OUT     := $(BUILD)/$(PROFILE)
JOBS    ?= 2
CTEST_ARGS ?=

STAMPS  := $(BUILD)/stamps
TOOLS   := gsd-gen paper-check rcp-estimate fit-phic steady-extract shear-sim
GSD_SET := data/gsd_set.tsv
GSD_GEN := $(BIN)/gsd-gen
# A product depends on the fingerprint of the tool that made it ($(STAMPS)/<tool>.sha, see
# scripts/tool-stamp.sh), not on the binary: the binary changes with every commit (its version
# string), the fingerprint only when the tool's code does.
GSD_GEN_STAMP := $(STAMPS)/gsd-gen.sha
RCP_STAMP     := $(STAMPS)/rcp-estimate.sha
FIT_STAMP     := $(STAMPS)/fit-phic.sha
CHECK_STAMP   := $(STAMPS)/paper-check.sha
SIM_STAMP     := $(STAMPS)/shear-sim.sha
STEADY_STAMP  := $(STAMPS)/steady-extract.sha

# LAUNCH prefixes every simulation (empty: run here). Under SLURM, e.g. LAUNCH='srun -n1 -c2'.
LAUNCH  ?=

# The profile's settings (everything that is not a sweep row): data/profiles/<profile>.mk.
PROFILES := smoke quick stiff long wide tall paper
ifeq ($(filter $(PROFILE),$(PROFILES)),)
  $(error PROFILE=$(PROFILE) is not one of: $(PROFILES))
endif
include data/profiles/$(PROFILE).mk

.PHONY: steady-bound all deps tools test validation bench figures check gsd-table-update clean-profile \
        products confirm progress estimate reference-update check-table
.SECONDARY:
.DEFAULT_GOAL := all

# The default goal: build (or update) the tools first, then run the profile's DAG in a sub-make, so
# that the DAG sees the tools' fresh timestamps (a rebuilt tool reruns what it produced). A profile
# that sets CONFIRM_RUNS (paper) first prints the number of runs and the estimated CPU-hours and
# asks; YES=1 (or CONFIRM=no) starts without asking; without a terminal it stops instead of hanging.
all: tools
	$(MAKE) -f Makefile.workflow --no-print-directory confirm PROFILE=$(PROFILE)
	$(MAKE) -j$(JOBS) -f Makefile.workflow --no-print-directory products PROFILE=$(PROFILE)

# The question of `all` for a profile with CONFIRM_RUNS (nothing for the others).
confirm:
	$(if $(and $(CONFIRM_RUNS),$(RUN_IDS)),scripts/progress.sh --confirm $(SWEEP) data/gsd_table.tsv $(RUNS) $(BIN) $(PROFILE),@true)

# Debian packages (apt-get as root, once; skipped when present).
deps:
	bash scripts/install-deps.sh

# Configure and build in Release (cmake only relinks what changed), then fingerprint each tool.
tools: deps
	cmake -S . -B $(BUILD) -DCMAKE_BUILD_TYPE=Release > /dev/null
	cmake --build $(BUILD) -j $(JOBS)
	for t in $(TOOLS); do scripts/tool-stamp.sh $(BIN)/$$t $(STAMPS)/$$t.sha; done

# The test suite: unit, cli and slow labels of ctest (validation runs are a separate target).
test: tools
	cd $(BUILD) && ctest --output-on-failure -j $(JOBS) $(CTEST_ARGS)

# Every product of the profile: the figures, the check table and the report page.
products: figures $(OUT)/report.html

# A tool's fingerprint when the DAG runs without the `tools` target (e.g. the test suite's smoke
# run with BIN pointing at its build): made once when missing; `tools` keeps it up to date.
$(STAMPS)/%.sha: | $(BIN)/%
	scripts/tool-stamp.sh $(BIN)/$* $@

# The sweep of the profile: data/sweeps/<profile>.tsv, one row per simulation (nothing about a
# sweep is written anywhere else). A profile without a sweep file runs the GSD and RCP parts only.
SWEEP   := data/sweeps/$(PROFILE).tsv
RUN_IDS := $(if $(wildcard $(SWEEP)),$(shell grep -v '^\#' $(SWEEP) | tail -n +2 | cut -f1))
RUNS    := $(OUT)/runs
RUN_CONSTANTS := $(if $(RUN_IDS),$(OUT)/constants.tsv)

# shear-sim's validation runs (issue 3; docs/validation.md): stability at the extremes and the
# monodisperse mu(I); summary in build/validation/summary.tsv. PROFILE=budget (default, about 40
# core-minutes), smoke (minutes) or full (core-hours); validation/lammps/run-lammps.sh is the
# LAMMPS cross-check.
validation: tools
	validation/run-validation.sh $(BIN) $(BUILD)/validation

# The steady-state bound at constant pressure (issue 9, docs/extremes.md bound 5): nearly elastic
# grains below and near the kinetic-theory bound I_max (about 8 CPU-minutes; with the current
# shear-sim the cases above the bound are refused and listed as such).
steady-bound: tools
	validation/run-steady-bound.sh $(BIN) $(BUILD)/validation/steady-bound

# shear-sim throughput (issue 4): fixed-length runs on compacted packings, table of particle-steps/s,
# neighbours, contacts, memory and time split (bench/run-bench.sh; docs/performance.md).
bench: tools
	BIN=$(BIN) bench/run-bench.sh

include mk/figures.mk
figures: $(OUT)/figures/figA2.png $(OUT)/figures/figA3.png $(FIG_RUN_PNGS) $(OUT)/gsd_table.tsv $(OUT)/check.tsv

# The paper checks: reproduced constants against paper_checks/expected.tsv (printed as a table).
# With the profile's stored reference (REF_ARG, below) the regression rows follow in the same table.
check: tools
	$(MAKE) -f Makefile.workflow --no-print-directory $(OUT)/check.tsv PROFILE=$(PROFILE)
	$(BIN)/paper-check --markdown $(OUT)/constants_all.tsv $(REF_ARG)

# Progress of the profile's runs (done, running, left) and the CPU time left from the cost model
# (scripts/cost.sh, constants in data/profiles/cost_model.tsv). Safe while the workflow runs.
progress:
	$(if $(RUN_IDS),scripts/progress.sh $(SWEEP) data/gsd_table.tsv $(RUNS) $(BIN) $(PROFILE),@echo "profile $(PROFILE) has no sweep ($(SWEEP)): no simulations")

# The number of runs and the estimated CPU-hours, without starting anything.
estimate:
	$(if $(RUN_IDS),scripts/progress.sh --estimate $(SWEEP) data/gsd_table.tsv $(RUNS) $(BIN) $(PROFILE),@echo "profile $(PROFILE) has no sweep ($(SWEEP)): no simulations")

# Store this profile's constants as its regression reference (after a run whose physics is
# trusted; commit the file). Every later run of the profile is compared with it (check.tsv).
reference-update: $(OUT)/constants_all.tsv
	mkdir -p $(dir $(REFERENCE))
	cp $< $(REFERENCE)
	@echo "stored $(REFERENCE) from $<; commit it (git add $(REFERENCE))"

# The README's check table (Markdown) from check.tsv: constant, paper, reproduced, verdict.
check-table: $(OUT)/check.tsv
	@scripts/check-table.sh $< $(PROFILE)

# ---------------------------------------------------------------------------------------------
# Grain size distributions
# ---------------------------------------------------------------------------------------------

# Exact statistics (d_aw, S_v, delta_v, I_GVD, ...) of every GSD of the set, by quadrature. Later
# steps read the GSD parameters from here; data/gsd_table.tsv is the committed copy.
$(OUT)/gsd_table.tsv: $(GSD_SET) $(GSD_GEN_STAMP) scripts/gsd-table.sh
	mkdir -p $(@D)
	scripts/gsd-table.sh $(GSD_SET) $(GSD_GEN) > $@.tmp
	mv $@.tmp $@

# Refresh the committed copy under data/ (a test checks that it matches the generator).
gsd-table-update: $(OUT)/gsd_table.tsv
	cp $< data/gsd_table.tsv

# PDF and CDF curves of every GSD, for the appendix figure. The directory stamp is the target.
$(OUT)/gsd/curves.stamp: $(GSD_SET) $(GSD_GEN_STAMP) scripts/gsd-curves.sh
	rm -rf $(OUT)/gsd/curves
	scripts/gsd-curves.sh $(GSD_SET) $(GSD_GEN) $(OUT)/gsd/curves
	touch $@

# ---------------------------------------------------------------------------------------------
# Simulations: sweep row -> params -> diameters -> run.h5 -> plateau row -> runs.tsv -> fits
# ---------------------------------------------------------------------------------------------

# Split the sweep into one params.tsv per run (the row joined with its GSD). Only the files of
# rows that changed are rewritten, so editing one row reruns that run and what depends on it.
$(RUNS)/.split.stamp: $(SWEEP) data/gsd_table.tsv scripts/run-step.sh
	scripts/run-step.sh split $(SWEEP) data/gsd_table.tsv $(RUNS)
	touch $@
$(RUNS)/%/params.tsv: $(RUNS)/.split.stamp ;

# The grains of a run: gsd-gen fills the run's box column (box_dmax^2 x height_dmax d_max^3 at
# solid fraction 0.6) with diameters drawn with the run's seed.
$(RUNS)/%/diameters.tsv: $(RUNS)/%/params.tsv $(GSD_GEN_STAMP)
	scripts/run-step.sh diameters $< $(BIN) $@

# The simulation (the expensive step): compaction under the pressure, then shear to the strain.
# Checkpoints go to run.h5.ckpt; a killed run resumes from there when make is started again.
$(RUNS)/%/run.h5: $(RUNS)/%/params.tsv $(RUNS)/%/diameters.tsv $(SIM_STAMP)
	scripts/run-step.sh simulate $< $(BIN) $(RUNS)/$*/diameters.tsv $@ $(LAUNCH)
	scripts/progress.sh --line $(SWEEP) data/gsd_table.tsv $(RUNS) $(BIN) $(PROFILE) || true

# The steady plateau of a run: one runs.tsv row (means and autocorrelation-corrected errors).
$(RUNS)/%/row.tsv: $(RUNS)/%/run.h5 $(STEADY_STAMP) data/profiles/$(PROFILE).mk
	$(BIN)/steady-extract $(STEADY_ARGS) $< -o $@ 2> $(RUNS)/$*/steady.log || { cat $(RUNS)/$*/steady.log; exit 1; }

# All rows of the profile in one table (one header).
$(OUT)/runs.tsv: $(foreach r,$(RUN_IDS),$(RUNS)/$(r)/row.tsv)
	{ cat $(firstword $^); for f in $(wordlist 2,100000,$^); do grep -v '^#' $$f | tail -n +2; done; } > $@.tmp
	mv $@.tmp $@

# The paper's fits (phi_c, alpha_phi, mu(I), d_ac, T_g exponent, phi_c(I_GVD)) with bootstrap
# errors, and the fitted curves for the figures.
$(OUT)/constants.tsv: $(OUT)/runs.tsv $(FIT_STAMP) data/profiles/$(PROFILE).mk
	rm -rf $(OUT)/curves
	$(BIN)/fit-phic $(FIT_ARGS) $< -o $@.tmp --curves $(OUT)/curves
	mv $@.tmp $@

# ---------------------------------------------------------------------------------------------
# Random close packing (the paper's appendix C)
# ---------------------------------------------------------------------------------------------

# phi_RCP of lognormal and Gamma laws spanning I_GVD 0.1-100, by the 1D method of Farr & Groot
# (rcp-estimate); rods and repeats per profile.
$(OUT)/rcp/rcp_table.tsv: scripts/rcp-table.sh $(RCP_STAMP) data/profiles/$(PROFILE).mk
	mkdir -p $(@D)
	scripts/rcp-table.sh $(BIN) $(RCP_RODS) $(RCP_REPEATS) > $@.tmp
	mv $@.tmp $@

# The paper's phi_c(I_GVD) law fitted to that table: phi_c0 (paper 0.645), with the curve.
$(OUT)/rcp/constants.tsv: $(OUT)/rcp/rcp_table.tsv $(FIT_STAMP)
	rm -rf $(@D)/curves
	$(BIN)/fit-phic --rcp $< -o $@.tmp --curves $(@D)/curves
	mv $@.tmp $@

# ---------------------------------------------------------------------------------------------
# Constants and the paper checks
# ---------------------------------------------------------------------------------------------

# Every reproduced constant of the profile in one table: the runs' fits and the RCP fit.
$(OUT)/constants_all.tsv: $(RUN_CONSTANTS) $(OUT)/rcp/constants.tsv
	{ cat $(firstword $^); for f in $(wordlist 2,99,$^); do grep -v '^#' $$f | tail -n +2; done; } > $@.tmp
	mv $@.tmp $@

# The regression reference of the profile (paper_checks/reference/<profile>.tsv, a constants_all.tsv
# stored once by `reference-update`); a profile without one gets the paper verdicts only.
REFERENCE := paper_checks/reference/$(PROFILE).tsv
REF_FILE  := $(wildcard $(REFERENCE))
REF_ARG   := $(if $(REF_FILE),--reference $(REF_FILE))

# The verdict table: paper value, reproduced value ± err, agrees or differs by N sigma; then one
# regression row per stored constant (same within 3 combined sigma, or MOVED). A moved constant
# fails the rule (the table is printed and kept as check.tsv.failed): the physics changed.
$(OUT)/check.tsv: $(OUT)/constants_all.tsv paper_checks/expected.tsv $(CHECK_STAMP) $(REF_FILE)
	$(BIN)/paper-check $< $(REF_ARG) -o $@.tmp || { \
	  mv $@.tmp $@.failed; $(BIN)/paper-check --markdown $< $(REF_ARG) >&2 || true; \
	  echo "check: regression failed for profile $(PROFILE) (table above, $@.failed); if the change is" \
	       "intended: make -f Makefile.workflow reference-update PROFILE=$(PROFILE)" >&2; exit 1; }
	rm -f $@.failed
	mv $@.tmp $@

# The report page: every figure under figures/ (a new PNG appears without editing this rule), the
# check table with its verdicts, and the provenance (version, profile, date, machine, commit).
$(OUT)/report.html: figures $(OUT)/check.tsv scripts/report.sh
	scripts/report.sh $(OUT) $(PROFILE) $(BIN) $(SWEEP) > $@.tmp
	mv $@.tmp $@

# ---------------------------------------------------------------------------------------------
# Figures (PNG + PDF from one gnuplot script each; the script writes both)
# ---------------------------------------------------------------------------------------------

# Appendix figure A2 (a-f): PDFs and CDFs of D1, D2, D3 on [1, 10] cm and [3.16, 10] cm.
$(OUT)/figures/figA2.png: figures/figA2.gp $(OUT)/gsd/curves.stamp
	mkdir -p $(@D)
	gnuplot -e "dir='$(OUT)/gsd/curves'; out='$(basename $@)'; profile='$(PROFILE)'" $<
	mv $(basename $@).png.tmp $@
	mv $(basename $@).pdf.tmp $(basename $@).pdf

# Appendix figure A3: phi_RCP against I_GVD (lognormal, Gamma) with the fitted phi_c(I_GVD) law.
$(OUT)/figures/figA3.png: figures/figA3.gp $(OUT)/rcp/constants.tsv
	mkdir -p $(@D)
	gnuplot -e "table='$(OUT)/rcp/rcp_table.tsv'; curve='$(OUT)/rcp/curves/rcp_IGVD.tsv'; constants='$(OUT)/rcp/constants.tsv'; out='$(basename $@)'; profile='$(PROFILE)'" $<
	mv $(basename $@).png.tmp $@
	mv $(basename $@).pdf.tmp $(basename $@).pdf

clean-profile:
	rm -rf $(OUT)
include mk/tradeoff.mk

#pragma once
/// One runs.tsv row from one run: run parameters and GSD statistics (from the run's attributes),
/// the plateau analysis of every series quantity, and the derived quantities of the paper
/// (I_ca, I_cw with the imposed rate and the measured plateau sigma_n; eta_eff = tau / rate).
/// Column contract: COMMON.md / DESIGN.md (runs.tsv); details in docs/steady-extract.md.
#include <string>
#include <utility>
#include <vector>

#include "polyshear/io/run_reader.h"
#include "polyshear/series/plateau.h"

namespace polyshear::series {

/// The analysis of one run, ready to be written as a row.
struct SteadyRow {
  std::string run;  ///< run_id attribute, or the source file name when it has none
  io::RunSeries input;  ///< attributes (series dropped after the analysis to save memory)
  PlateauAnalysis analysis;
  /// Plateau mean and error of every quantity, including the derived eta_eff (and mu_eff when the
  /// input had only tau and sigma_n).
  std::vector<std::pair<std::string, PlateauEstimate>> quantities;
  double I_ca = 0, I_ca_err = 0, I_cw = 0, I_cw_err = 0;
  std::vector<std::string> warnings;  ///< analysis warnings plus missing-attribute notes
};

/// The run as if it had stopped at strain `to_strain`: every series keeps its samples up to the
/// first one with strain > to_strain + half the mean sample spacing (output rows sit on steps: a
/// run's last row lies a fraction of a step beyond its --strain, a longer run's rows up to half an
/// output interval from it). Throws UsageError without a strain series.
io::RunSeries cut_to_strain(io::RunSeries run, double to_strain);

/// Analyses a run (cut first at opt.to_strain when it is set): quantities are every series except time and strain; eta_eff = tau/rate is added
/// when tau and a finite non-zero rate exist (and the run has no eta_eff series of its own);
/// mu_eff = tau/sigma_n is added when the run has tau and sigma_n but no mu_eff. I_ca = rate d_mean
/// sqrt(density / sigma_n) and I_cw = rate d_aw sqrt(density / sigma_n) with sigma_n the plateau mean;
/// their errors propagate sigma_n's: err = I sigma_n_err / (2 sigma_n). Throws UsageError (message
/// prefixed with the source) for series the analysis rejects.
SteadyRow extract_steady(io::RunSeries run, const PlateauOptions& opt = {});

/// The quantity columns for a set of rows: the contract's series order (time and strain excluded,
/// eta_eff after mu_eff), then any further quantities in order of first appearance.
std::vector<std::string> quantity_order(const std::vector<SteadyRow>& rows);

/// Header of runs.tsv for the given quantity order: run dist <numeric attributes> I_ca I_ca_err
/// I_cw I_cw_err {q q_err}... plateau_start n_eff steady version command.
std::vector<std::string> steady_columns(const std::vector<std::string>& quantities);

/// The cells of one row under steady_columns(quantities). Missing numbers are nan, missing strings
/// "unknown"; tabs and newlines inside strings become spaces; integral n_particles and seed are
/// printed exactly.
std::vector<std::string> steady_cells(const SteadyRow& row, const std::vector<std::string>& quantities);

}  // namespace polyshear::series

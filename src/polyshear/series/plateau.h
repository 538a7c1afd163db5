#pragma once
/// The steady-plateau analysis of one run: a common start for all series quantities, chosen on a
/// primary set, then for each quantity its plateau mean and error, and a verdict `steady` from the
/// drift test and the minimum number of effective samples. Pure; warnings are returned, not printed.
#include <cstddef>
#include <limits>
#include <string>
#include <vector>

#include "polyshear/series/timeseries.h"

namespace polyshear::series {

/// Thresholds of the analysis (docs/steady-extract.md).
struct PlateauOptions {
  /// Quantities whose individual Chodera starts decide the common start (the latest of them).
  /// Those absent from the run are ignored; when none is present, every quantity is primary.
  std::vector<std::string> primary = {"phi_s", "tau", "sigma_n"};
  /// Start at the first sample with strain >= from_strain instead of detecting it (NaN = automatic).
  double from_strain = std::numeric_limits<double>::quiet_NaN();
  /// Use only the samples with strain <= to_strain (within half the mean sample spacing: output
  /// rows sit on steps), as if the run had stopped there (NaN = the whole run). Applied by
  /// extract_steady before everything else, so every rule (half-run, n_eff) sees the cut series.
  double to_strain = std::numeric_limits<double>::quiet_NaN();
  /// A primary quantity drifts when |slope / slope_err| over the plateau exceeds this.
  double drift_z = 3.0;
  /// The plateau needs at least this many effective samples (min over the primary set).
  double min_n_eff = 20.0;
  /// An automatic start later than this fraction of the samples means no plateau long enough:
  /// steady = 0 (the search itself goes up to EquilibrationOptions::max_start_fraction). A drifting
  /// series makes N_eff(t0) grow towards late starts, so this rule catches drifts that are too slow
  /// to be significant within the short tail the search ends on.
  double max_steady_start_fraction = 0.5;
  /// Fewest samples accepted in the series and in the plateau (fewer: UsageError).
  std::size_t min_samples = 16;
  /// Accept a series that shear-sim marked as stopped by a signal (`# stopped:`, cut short);
  /// otherwise such a series is a UsageError.
  bool allow_stopped = false;
  EquilibrationOptions equilibration{};
};

/// One series quantity of a run.
struct QuantityResult {
  std::string name;
  bool primary = false;
  std::size_t own_start = 0;  ///< its individual Chodera start (sample index), automatic mode only
  PlateauEstimate estimate;   ///< mean and error over the common plateau
  Drift drift;                ///< drift test over the common plateau
};

/// The analysis of one run.
struct PlateauAnalysis {
  std::size_t start = 0;        ///< first plateau sample (index)
  double plateau_start = 0;     ///< strain at that sample
  std::size_t n_plateau = 0;    ///< samples in the plateau
  double n_eff = 0;             ///< min over the primary set of n / g
  bool steady = true;
  std::vector<QuantityResult> quantities;  ///< in the order given
  std::vector<std::string> warnings;       ///< why it is not steady, block disagreements, ...
};

/// Analyses the series `values[k]` (named `names[k]`, all of the length of `strain`). Throws
/// UsageError when the series are too short, have different lengths, contain NaN/inf, or when
/// --from-strain leaves fewer than min_samples samples.
PlateauAnalysis analyse_plateau(const std::vector<double>& strain, const std::vector<std::string>& names,
                                const std::vector<std::vector<double>>& values,
                                const PlateauOptions& opt = {});

}  // namespace polyshear::series

#pragma once
/// fit-phic's pipeline: runs.tsv -> groups -> fits 1..6 -> named constants, with the parametric
/// bootstrap over the rows' own errors; and the RCP mode (fit 7). See docs/fit-phic.md.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "polyshear/fit/models.h"
#include "polyshear/io/tsv.h"

namespace polyshear::fit {

/// One steady run (a row of runs.tsv). Optional quantities are NaN when absent.
struct Run {
  std::size_t group = 0;  ///< index into Dataset::groups
  std::size_t line = 0;   ///< line in the source table
  double mu_p = 0, d_aw = 0, I_GVD = 0, I_ca = 0, I_cw = 0;
  double phi_s = 0, phi_s_err = 0, eta_eff = 0, eta_eff_err = 0, mu_eff = 0, mu_eff_err = 0;
  double I_ca_err = NAN, I_cw_err = NAN;                  ///< when the table has them
  double d_ac = NAN, d_ac_err = NAN, T_g = NAN, T_g_err = NAN, rate = NAN;
  double Z_c = NAN, Z_c2 = NAN, rattler_vol_frac = NAN;  ///< not fitted; passed to points.tsv
};

/// One group: one GSD (dist eta dmin dmax) at one friction mu_p.
struct Group {
  std::string label;            ///< "dist=D3,eta=1,dmin=0.01,dmax=0.1,mu_p=0.3"
  std::string dist, eta, dmin, dmax, mu_p;   ///< key fields as printed (%.10g)
  std::size_t friction = 0;     ///< index into Dataset::frictions
  std::vector<std::size_t> rows;
  bool has_dac = false, has_Tg = false;  ///< the group has the optional columns (all rows)
};

/// The validated input.
struct Dataset {
  std::string source;
  std::vector<Run> runs;
  std::vector<Group> groups;
  std::vector<std::string> frictions;  ///< distinct mu_p values as printed, in first-seen order
  std::size_t n_unsteady = 0;          ///< rows left out because steady = 0
  bool has_Icw_err = false, has_Ica_err = false;  ///< I_cw_err, I_ca_err columns present
  bool has_dac_err = false, has_Tg_err = false;
  std::vector<std::string> notes;      ///< for stderr
};

/// Builds the dataset from runs.tsv. UsageError (exit 2) for a missing column (named), a
/// non-finite or out-of-range value (source:line and column), a non-positive error. With
/// min_group_runs > 0, groups with fewer steady runs are left out (with a note) instead of failing
/// fit 1 later.
Dataset dataset_from_table(const io::Table& t, std::size_t min_group_runs = 0);

/// Options of the analysis.
struct Options {
  double exponent = 1.3;       ///< fit 1 exponent (fixed value, or start when free)
  bool free_exponent = false;
  PhicIgvdOptions igvd;        ///< fit 6 (I_g0 fixed 4.5 by default; beta free)
  std::size_t max_iter = 500;  ///< iteration limit of every nonlinear fit
  bool scale_errors = true;    ///< apply birge_scale to inconsistent fits
  /// Fit 6 with fewer groups than its parameters + 1: false = UsageError (exit 2), true = skip
  /// fit 6 with a note (its constants are then absent; the other fits are unaffected).
  bool skip_igvd_if_too_few = false;
};

/// Everything fitted from one dataset.
struct Analysis {
  std::vector<PhicFit> phic;        ///< fit 1, per group
  std::vector<double> group_IGVD;   ///< mean I_GVD of each group
  LsqResult alpha;                  ///< fit 2 (p = {alpha_phi})
  MuFit mu_cw, mu_ca;               ///< fit 3
  bool have_dac = false;
  LineFit dac;                      ///< fit 4
  double dac_sigma = 0;             ///< d_ac scatter used by the bootstrap when no d_ac_err
  bool have_T = false;
  PowerFit T;                       ///< fit 5
  std::vector<std::size_t> T_rows;  ///< runs used in fit 5
  double T_sigma_log = 0;           ///< ln T_g scatter used by the bootstrap when no T_g_err
  bool have_igvd = false;
  PhicIgvdFit igvd;                 ///< fit 6 (valid when have_igvd)
  std::vector<std::string> notes;
};

/// Runs fits 1..6 (optional fits 4, 5 only where the columns exist). `start`, when given, is
/// a previous analysis of similar data whose results start the nonlinear fits (bootstrap).
Analysis analyze(const Dataset& d, const Options& opt, const Analysis* start = nullptr);

/// One named result before the bootstrap.
struct Constant {
  std::string name, group;
  double value = 0;
  double err_cov = 0;      ///< standard error from the fit covariance (0 for fixed constants)
  std::size_t n = 0;       ///< number of data points of the fit
  bool fixed = false;      ///< an input echoed (e.g. I_g0 when not free)
  bool statistic = false;  ///< a goodness/collapse measure: symmetric interval value +- 1.96 err
  double scale = 1;        ///< error scale factor of the fit (PDG/Birge, see birge_scale)
};

/// Error scale factor of a fit with known errors (PDG / Birge ratio): sqrt(chi2/dof) when the
/// fit is inconsistent with its errors at the 1% level (chi^2 upper-tail probability < 0.01),
/// else 1. Errors and intervals of the fit's constants are multiplied by it, so a model that
/// does not describe the data within the rows' errors gets errors from its actual scatter.
double birge_scale(double chi2, double dof);
/// The constants of an analysis, in output order (docs/fit-phic.md lists the names).
std::vector<Constant> constants(const Dataset& d, const Analysis& a, const Options& opt);

/// A constant with its uncertainty.
struct Summary {
  Constant c;
  double err = 0, ci_low = 0, ci_high = 0;  ///< bootstrap (robust) SD and 95% interval, times c.scale
  double err_unscaled = 0;                  ///< bootstrap (robust) SD before the scale factor
};
/// Result of the bootstrap.
struct BootstrapResult {
  std::vector<Summary> rows;
  std::size_t resamples = 0, failed = 0;
  std::string first_failure;
};

/// Parametric bootstrap: `B` resamples of the dataset, each measured value x replaced by
/// x + sigma_x z (z ~ N(0,1) by Box-Muller from Rng(seed)), sigma_x the row's own error (d_ac, T_g
/// without error columns: the residual scatter of fits 4, 5); the whole pipeline is refitted on
/// each. err = robust SD of the estimates (robust_sd; the plain SD for the goodness/collapse
/// statistics), ci = bias-corrected 2.5/97.5 percentiles. B = 0: covariance errors and
/// value +- 1.96 err. RuntimeFailure when more than 10% of the resamples fail.
BootstrapResult bootstrap(const Dataset& d, const Analysis& base, const Options& opt, std::size_t B,
                          std::uint64_t seed);

/// A perturbed copy of the dataset (one bootstrap resample).
Dataset perturb(const Dataset& d, const Analysis& base, class Gauss& g);

// ------------------------------------------------------------------ RCP mode (fit 7)
/// An RCP table: columns I_GVD phi_rcp [phi_rcp_err].
struct RcpData {
  std::vector<double> I_GVD, phi, err;  ///< err empty when the column is absent
};
/// Reads and validates an RCP table (UsageError naming column / line).
RcpData rcp_from_table(const io::Table& t);
/// Fit 7 (beta and I_g0 fixed from opt) plus bootstrap (with err, or the residual scatter when
/// there is no error column). Rows: phi_c0 (group rcp), rms_rcp, beta (fixed), I_g0 (fixed).
BootstrapResult fit_rcp(const RcpData& r, const PhicIgvdOptions& opt, std::size_t B, std::uint64_t seed,
                        PhicIgvdFit* fit_out = nullptr, bool scale_errors = true);

/// Percentile of a sample (linear interpolation between order statistics), q in [0, 1].
double percentile(std::vector<double> x, double q);
/// Robust standard deviation of a sample: half the distance between its 15.87 % and 84.13 %
/// percentiles (= the SD for a normal sample). The bootstrap's err of a fitted constant: a few
/// resamples where a small group's fit is ill-conditioned (phi_c = -c0/c1 with c1 -> 0) would
/// otherwise dominate the SD while leaving the percentile interval unchanged.
double robust_sd(const std::vector<double>& x);

}  // namespace polyshear::fit

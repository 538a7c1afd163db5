// fit-phic: runs.tsv -> the paper's constants (constants.tsv) with bootstrap uncertainties, and
// the fitted curves for the figures. Thin main: parse, call polyshear::fit, write.
#include <cmath>
#include <iostream>
#include <string>

#include "polyshear/fit/curves.h"
#include "polyshear/fit/pipeline.h"
#include "polyshear/io/atomic_file.h"
#include "polyshear/io/tsv.h"
#include "tool_main.h"

using namespace polyshear;

namespace {

void report_cross_check(const fit::BootstrapResult& b) {
  std::size_t n_off = 0, shown = 0, n_scaled = 0;
  for (const auto& s : b.rows) {
    if (s.c.fixed || s.c.statistic || !(s.c.scale > 1)) continue;
    if (n_scaled++ < 8)
      std::cerr << "fit-phic: note: " << s.c.name << (s.c.group.empty() ? "" : " [" + s.c.group + "]")
                << ": its fit is inconsistent with the rows' errors (chi^2 test p < 0.01); err and interval "
                << "scaled by sqrt(chi^2/dof) = " << io::format_number(s.c.scale) << "\n";
  }
  if (n_scaled > 8) std::cerr << "fit-phic: note: " << n_scaled - 8 << " more constants scaled likewise\n";
  for (const auto& s : b.rows) {
    if (s.c.fixed || s.c.statistic || !(s.c.err_cov > 0)) continue;
    const double r = s.err_unscaled / s.c.err_cov;
    if (r > 0.5 && r < 2.0) continue;
    ++n_off;
    if (shown++ < 5)
      std::cerr << "fit-phic: note: " << s.c.name << (s.c.group.empty() ? "" : " [" + s.c.group + "]")
                << ": bootstrap err " << io::format_number(s.err_unscaled) << " vs covariance err "
                << io::format_number(s.c.err_cov) << " (ratio " << io::format_number(r) << ")\n";
  }
  if (n_off > shown)
    std::cerr << "fit-phic: note: " << n_off - shown << " more constants whose bootstrap and covariance errors "
              << "differ by more than a factor 2 (see covariance_check.tsv with --curves)\n";
  if (b.failed)
    std::cerr << "fit-phic: note: " << b.failed << " of " << b.resamples
              << " bootstrap resamples failed and were left out (first: " << b.first_failure << ")\n";
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{
      "Fit the paper's constants to runs.tsv (one row per steady run, from steady-extract) and write\n"
      "constants.tsv: name value err ci_low ci_high n group. Groups are runs with the same\n"
      "dist eta dmin dmax mu_p. Fits (docs/fit-phic.md):\n"
      "  1 phi_c per group:  eta_eff = A |phi_c - phi_s|^-n  (n = 1.3, or free: n_eta per\n"
      "                      group and their weighted mean n_eta with group empty)\n"
      "  2 alpha_phi:        phi_s/phi_c = 1/(1 + alpha_phi I_cw)\n"
      "  3 mu(I):            mu = mu_1 + (mu_2 - mu_1)/(1 + I_0/I) against I_cw and I_ca\n"
      "                      (mu_1_Icw ... I_0_Ica), collapse_I_cw/_I_ca = reduced chi^2\n"
      "  4 d_ac = dac_intercept + dac_slope d_aw, dac_r2          (needs column d_ac)\n"
      "  5 T_g/(rate d_aw)^2 = C_T |phi_c - phi_s|^-nu_T           (needs T_g, rate)\n"
      "  6 phi_c = 1 - (1 - phi_c0)/[1 + beta ln(1 + I_GVD/I_g0)], phi_c0 per mu_p\n"
      "  7 --rcp TABLE: the same law for phi_rcp (columns I_GVD phi_rcp [phi_rcp_err]),\n"
      "    beta and I_g0 fixed: phi_c0 alone (group rcp)\n"
      "Uncertainties: parametric bootstrap over the rows' own errors (--bootstrap N resamples,\n"
      "--seed); err = SD, ci = bias-corrected 95% percentile interval. Rows with steady = 0\n"
      "are left out.\n"
      "Exit 0 ok, 1 fit did not converge / I/O error, 2 bad input.",
      "fit-phic"};
  app.footer(
      "Examples:\n"
      "  fit-phic runs.tsv -o constants.tsv --curves curves/\n"
      "  fit-phic --rcp rcp_table.tsv -o constants_rcp.tsv\n");
  tools::add_version_flag(app);
  std::string input = "-", out = "-", curves, rcp;
  unsigned long long seed = 1;
  long long nboot = 1000;
  fit::Options opt;
  double beta = 0.087;
  app.add_option("runs", input, "runs.tsv ('-' = stdin, the default)");
  app.add_option("-o,--output", out, "constants table (default '-' = stdout), written atomically");
  app.add_option("--curves", curves, "directory for the fitted curves (TSV for gnuplot; created)");
  app.add_option("--seed", seed, "bootstrap seed (default 1); same seed, same bytes")
      ->capture_default_str()
      ->check(CLI::NonNegativeNumber);
  app.add_option("--bootstrap", nboot, "number of bootstrap resamples, 0 (covariance errors only) or in [10, 1e6]")
      ->capture_default_str();
  app.add_option("--exponent", opt.exponent, "fit 1 exponent n in eta_eff ~ |phi_c - phi_s|^-n, in (0, 10]")
      ->capture_default_str();
  app.add_flag("--free-exponent", opt.free_exponent, "fit the exponent per group too (reported as n_eta)");
  app.add_option("--ig0", opt.igvd.I_g0, "I_g0 of fits 6/7 (fixed value, or start with --free-ig0), > 0")
      ->capture_default_str();
  app.add_flag("--free-ig0", opt.igvd.free_ig0, "fit I_g0 in fit 6");
  bool skip_small = false;
  app.add_flag("--skip-small-groups", skip_small,
               "leave out (with a note) groups with too few steady runs for fit 1, and skip fit 6\n"
               "(with a warning) when too few groups remain for it, instead of exit 2");
  bool no_scale = false;
  app.add_flag("--no-scale-errors", no_scale,
               "keep the rows' errors even for a fit inconsistent with them (default: err and ci of such a\n"
               "fit, chi^2 test p < 0.01, are scaled by sqrt(chi^2/dof))");
  app.add_option("--beta", beta, "beta: fixed value in --rcp mode, start value of fit 6 otherwise")
      ->capture_default_str();
  long long max_iter = 500;
  app.add_option("--max-iter", max_iter, "iteration limit of the nonlinear fits, in [1, 1e6]")->capture_default_str();
  app.add_option("--rcp", rcp, "RCP mode: fit 7 to this table (I_GVD phi_rcp [phi_rcp_err]) instead of runs.tsv");

  return tools::run_tool(app, argc, argv, [&] {
    if (nboot != 0 && (nboot < 10 || nboot > 1000000))
      throw UsageError("--bootstrap = " + std::to_string(nboot) + " is outside the valid range: 0 or [10, 1e6]");
    if (!(opt.exponent > 0 && opt.exponent <= 10))
      throw UsageError("--exponent = " + io::format_number(opt.exponent) + " is outside the valid range (0, 10]");
    if (!(opt.igvd.I_g0 > 0) || !std::isfinite(opt.igvd.I_g0))
      throw UsageError("--ig0 = " + io::format_number(opt.igvd.I_g0) + " must be a finite number > 0");
    if (!std::isfinite(beta) || beta == 0)
      throw UsageError("--beta = " + io::format_number(beta) + " must be finite and non-zero");
    opt.igvd.beta = beta;
    opt.scale_errors = !no_scale;
    opt.skip_igvd_if_too_few = skip_small;
    if (max_iter < 1 || max_iter > 1000000)
      throw UsageError("--max-iter = " + std::to_string(max_iter) + " is outside the valid range [1, 1e6]");
    opt.max_iter = static_cast<std::size_t>(max_iter);
    const auto B = static_cast<std::size_t>(nboot);
    io::Provenance prov{"fit-phic", io::quote_command_line(argc, argv), {}};
    prov.extra = {{"seed", std::to_string(seed)}, {"bootstrap", std::to_string(B)}};

    if (!rcp.empty()) {
      if (app.count("runs") || opt.free_exponent || opt.igvd.free_ig0)
        throw UsageError("--rcp takes no runs.tsv, --free-exponent or --free-ig0 (it fits phi_c0 alone)");
      const auto table = io::read_tsv_file(rcp);
      const auto data = fit::rcp_from_table(table);
      fit::PhicIgvdFit f;
      const auto b = fit::fit_rcp(data, opt.igvd, B, seed, &f, opt.scale_errors);
      prov.extra.emplace_back("input", table.source);
      prov.extra.emplace_back("beta", io::format_number(opt.igvd.beta));
      prov.extra.emplace_back("I_g0", io::format_number(opt.igvd.I_g0));
      report_cross_check(b);
      io::Output output(out);
      fit::write_constants(output.stream(), b, prov);
      if (!curves.empty()) fit::write_rcp_curves(curves, data, f, b, prov);
      output.commit();
      return 0;
    }

    const auto table = io::read_tsv_file(input);
    const auto data = fit::dataset_from_table(table, skip_small ? (opt.free_exponent ? 4 : 3) : 0);
    if (data.n_unsteady)
      std::cerr << "fit-phic: warning: " << data.n_unsteady << " rows with steady = 0 left out\n";
    for (const auto& n : data.notes) std::cerr << "fit-phic: note: " << n << "\n";
    const auto a = fit::analyze(data, opt);
    for (const auto& n : a.notes) std::cerr << "fit-phic: note: " << n << "\n";
    if (!a.have_igvd) std::cerr << "fit-phic: warning: fit 6 (phi_c against I_GVD) skipped: too few groups\n";
    const auto b = fit::bootstrap(data, a, opt, B, seed);
    report_cross_check(b);
    prov.extra.emplace_back("input", table.source);
    prov.extra.emplace_back("exponent", opt.free_exponent ? "free" : io::format_number(opt.exponent));
    prov.extra.emplace_back("I_g0", opt.igvd.free_ig0 ? "free" : io::format_number(opt.igvd.I_g0));
    prov.extra.emplace_back("runs", std::to_string(data.runs.size()));
    prov.extra.emplace_back("groups", std::to_string(data.groups.size()));
    prov.extra.emplace_back("unsteady_left_out", std::to_string(data.n_unsteady));
    io::Output output(out);
    fit::write_constants(output.stream(), b, prov);
    if (!curves.empty()) fit::write_curves(curves, data, a, opt, b, prov);
    output.commit();
    return 0;
  });
}

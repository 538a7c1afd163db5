#include "polyshear/fit/pipeline.h"

#include <gsl/gsl_cdf.h>

#include <algorithm>
#include <cmath>
#include <map>

#include "polyshear/core/errors.h"
#include "polyshear/core/rng.h"
#include "polyshear/fit/gauss.h"

namespace polyshear::fit {

namespace {

double sq(double x) { return x * x; }

const std::vector<std::string> kRequired = {"dist",    "eta",       "dmin",        "dmax",   "mu_p",
                                            "d_aw",    "I_GVD",     "I_ca",        "I_cw",   "phi_s",
                                            "phi_s_err", "eta_eff", "eta_eff_err", "mu_eff", "mu_eff_err"};

std::string where(const io::Table& t, std::size_t row) {
  return t.source + ":" + std::to_string(t.line_of_row[row]);
}

// Key field: numbers printed as %.10g (so 1 and 1.0 are the same group), text kept.
std::string key_field(const std::string& s) {
  double v = 0;
  if (io::parse_double(s, v)) return io::format_number(v);
  return s;
}

enum class Check { Any, Positive, NonNegative, Fraction };

double finite_cell(const io::Table& t, std::size_t row, std::size_t col, Check c) {
  const std::string& name = t.columns[col];
  double v = 0;
  if (!io::parse_double(t.rows[row][col], v))
    throw UsageError(where(t, row) + ": column '" + name + "': '" + t.rows[row][col] + "' is not a number");
  if (!std::isfinite(v))
    throw UsageError(where(t, row) + ": column '" + name + "' is " + io::format_number(v) +
                     "; fit-phic needs finite values");
  const bool ok = c == Check::Any || (c == Check::Positive && v > 0) ||
                  (c == Check::NonNegative && v >= 0) || (c == Check::Fraction && v > 0 && v < 1);
  if (!ok) {
    const char* range = c == Check::Positive ? "> 0" : c == Check::NonNegative ? ">= 0" : "in (0, 1)";
    throw UsageError(where(t, row) + ": column '" + name + "' = " + io::format_number(v) + " must be " + range);
  }
  return v;
}

// Optional column: NaN allowed (absent for this row); anything else must be finite and in range.
double optional_cell(const io::Table& t, std::size_t row, int col, Check c) {
  if (col < 0) return NAN;
  double v = 0;
  if (!io::parse_double(t.rows[row][static_cast<std::size_t>(col)], v))
    throw UsageError(where(t, row) + ": column '" + t.columns[static_cast<std::size_t>(col)] + "': '" +
                     t.rows[row][static_cast<std::size_t>(col)] + "' is not a number");
  if (std::isnan(v)) return NAN;
  return finite_cell(t, row, static_cast<std::size_t>(col), c);
}

}  // namespace

Dataset dataset_from_table(const io::Table& t, std::size_t min_group_runs) {
  Dataset d;
  d.source = t.source;
  std::string missing;
  for (const auto& c : kRequired)
    if (t.find_column(c) < 0) missing += (missing.empty() ? "'" : ", '") + c + "'";
  if (!missing.empty())
    throw UsageError(t.source + ": missing column(s) " + missing + " (fit-phic needs the runs.tsv columns "
                     "dist eta dmin dmax mu_p d_aw I_GVD I_ca I_cw phi_s phi_s_err eta_eff eta_eff_err "
                     "mu_eff mu_eff_err)");
  auto col = [&](const char* n) { return t.require_column(n); };
  const int c_steady = t.find_column("steady");
  const int c_dac = t.find_column("d_ac"), c_dac_err = t.find_column("d_ac_err");
  const int c_T = t.find_column("T_g"), c_T_err = t.find_column("T_g_err"), c_rate = t.find_column("rate");
  const int c_Icw_err = t.find_column("I_cw_err"), c_Ica_err = t.find_column("I_ca_err");
  d.has_dac_err = c_dac_err >= 0;
  d.has_Tg_err = c_T_err >= 0;
  d.has_Icw_err = c_Icw_err >= 0;
  d.has_Ica_err = c_Ica_err >= 0;
  std::map<std::string, std::size_t> group_of;
  for (std::size_t i = 0; i < t.rows.size(); ++i) {
    if (c_steady >= 0) {
      const double s = finite_cell(t, i, static_cast<std::size_t>(c_steady), Check::Any);
      if (s == 0) {
        ++d.n_unsteady;
        continue;
      }
    }
    Run r;
    r.line = t.line_of_row[i];
    r.mu_p = finite_cell(t, i, col("mu_p"), Check::NonNegative);
    r.d_aw = finite_cell(t, i, col("d_aw"), Check::Positive);
    r.I_GVD = finite_cell(t, i, col("I_GVD"), Check::NonNegative);
    r.I_ca = finite_cell(t, i, col("I_ca"), Check::Positive);
    r.I_cw = finite_cell(t, i, col("I_cw"), Check::Positive);
    r.phi_s = finite_cell(t, i, col("phi_s"), Check::Fraction);
    r.phi_s_err = finite_cell(t, i, col("phi_s_err"), Check::Positive);
    r.eta_eff = finite_cell(t, i, col("eta_eff"), Check::Positive);
    r.eta_eff_err = finite_cell(t, i, col("eta_eff_err"), Check::Positive);
    r.mu_eff = finite_cell(t, i, col("mu_eff"), Check::Any);
    r.mu_eff_err = finite_cell(t, i, col("mu_eff_err"), Check::Positive);
    if (d.has_Icw_err) r.I_cw_err = finite_cell(t, i, static_cast<std::size_t>(c_Icw_err), Check::NonNegative);
    if (d.has_Ica_err) r.I_ca_err = finite_cell(t, i, static_cast<std::size_t>(c_Ica_err), Check::NonNegative);
    r.d_ac = optional_cell(t, i, c_dac, Check::Positive);
    if (!std::isnan(r.d_ac)) r.d_ac_err = optional_cell(t, i, c_dac_err, Check::Positive);
    if (d.has_dac_err && !std::isnan(r.d_ac) && std::isnan(r.d_ac_err))
      throw UsageError(where(t, i) + ": column 'd_ac_err' is nan while d_ac is given");
    r.Z_c = optional_cell(t, i, t.find_column("Z_c"), Check::NonNegative);
    r.Z_c2 = optional_cell(t, i, t.find_column("Z_c2"), Check::NonNegative);
    r.rattler_vol_frac = optional_cell(t, i, t.find_column("rattler_vol_frac"), Check::NonNegative);
    r.T_g = optional_cell(t, i, c_T, Check::Positive);
    r.rate = optional_cell(t, i, c_rate, Check::Positive);
    if (!std::isnan(r.T_g)) r.T_g_err = optional_cell(t, i, c_T_err, Check::Positive);
    if (d.has_Tg_err && !std::isnan(r.T_g) && std::isnan(r.T_g_err))
      throw UsageError(where(t, i) + ": column 'T_g_err' is nan while T_g is given");

    Group key;
    key.dist = t.rows[i][col("dist")];
    key.eta = key_field(t.rows[i][col("eta")]);
    key.dmin = key_field(t.rows[i][col("dmin")]);
    key.dmax = key_field(t.rows[i][col("dmax")]);
    key.mu_p = io::format_number(r.mu_p);
    // No blanks in the label: gnuplot (default whitespace separator) and shells keep it whole.
    key.label = "dist=" + key.dist + ",eta=" + key.eta + ",dmin=" + key.dmin + ",dmax=" + key.dmax +
                ",mu_p=" + key.mu_p;
    auto it = group_of.find(key.label);
    if (it == group_of.end()) {
      auto f = std::find(d.frictions.begin(), d.frictions.end(), key.mu_p);
      key.friction = static_cast<std::size_t>(f - d.frictions.begin());
      if (f == d.frictions.end()) d.frictions.push_back(key.mu_p);
      it = group_of.emplace(key.label, d.groups.size()).first;
      d.groups.push_back(key);
    }
    r.group = it->second;
    d.groups[r.group].rows.push_back(d.runs.size());
    d.runs.push_back(r);
  }
  if (min_group_runs > 0) {
    // Leave out groups with too few steady runs (a workflow whose marginal run came out unsteady
    // still gets the other groups' constants), and renumber groups and frictions.
    Dataset kept = d;
    kept.groups.clear();
    kept.runs.clear();
    kept.frictions.clear();
    for (const auto& g : d.groups) {
      if (g.rows.size() < min_group_runs) {
        kept.notes.push_back("group '" + g.label + "' left out: " + std::to_string(g.rows.size()) +
                             " steady run(s), fewer than " + std::to_string(min_group_runs));
        continue;
      }
      Group ng = g;
      ng.rows.clear();
      auto f = std::find(kept.frictions.begin(), kept.frictions.end(), g.mu_p);
      ng.friction = static_cast<std::size_t>(f - kept.frictions.begin());
      if (f == kept.frictions.end()) kept.frictions.push_back(g.mu_p);
      for (std::size_t k : g.rows) {
        Run r = d.runs[k];
        r.group = kept.groups.size();
        ng.rows.push_back(kept.runs.size());
        kept.runs.push_back(r);
      }
      kept.groups.push_back(ng);
    }
    d = std::move(kept);
  }
  if (d.runs.empty())
    throw UsageError(t.source + ": no steady runs to fit (" + std::to_string(d.n_unsteady) +
                     " rows with steady = 0, " + std::to_string(t.rows.size()) + " rows in all)");
  // Optional columns per group: all rows or none.
  for (auto& g : d.groups) {
    std::size_t n_dac = 0, n_T = 0;
    for (std::size_t k : g.rows) {
      n_dac += std::isnan(d.runs[k].d_ac) ? 0 : 1;
      n_T += (std::isnan(d.runs[k].T_g) || std::isnan(d.runs[k].rate)) ? 0 : 1;
    }
    auto partial = [&](std::size_t n, const char* what) {
      for (std::size_t k : g.rows) {
        const Run& r = d.runs[k];
        const bool has = std::string(what) == "d_ac" ? !std::isnan(r.d_ac) : !(std::isnan(r.T_g) || std::isnan(r.rate));
        if (!has)
          throw UsageError(d.source + ":" + std::to_string(r.line) + ": group '" + g.label + "': column '" +
                           what + "' is missing (nan) here but given on " + std::to_string(n) +
                           " other rows of the group; give it on all rows or none");
      }
    };
    if (n_dac > 0 && n_dac < g.rows.size()) partial(n_dac, "d_ac");
    if (n_T > 0 && n_T < g.rows.size()) partial(n_T, "T_g");
    g.has_dac = n_dac == g.rows.size();
    g.has_Tg = n_T == g.rows.size();
    if (!g.has_dac && c_dac >= 0) d.notes.push_back("group '" + g.label + "' has no d_ac: left out of the d_ac fit");
    if (!g.has_Tg && c_T >= 0) d.notes.push_back("group '" + g.label + "' has no T_g/rate: left out of the T_g fit");
  }
  if (c_dac < 0) d.notes.push_back("no d_ac column: the d_ac-d_aw fit (4) is skipped");
  if (c_T < 0 || c_rate < 0) d.notes.push_back("no T_g or rate column: the granular-temperature fit (5) is skipped");
  return d;
}

Analysis analyze(const Dataset& d, const Options& opt, const Analysis* start) {
  Analysis a;
  const std::size_t G = d.groups.size();
  a.phic.resize(G);
  a.group_IGVD.resize(G);
  // (1) phi_c per group
  for (std::size_t g = 0; g < G; ++g) {
    const auto& rows = d.groups[g].rows;
    std::vector<double> phi, phie, eta, etae;
    double sI = 0;
    for (std::size_t k : rows) {
      const Run& r = d.runs[k];
      phi.push_back(r.phi_s);
      phie.push_back(r.phi_s_err);
      eta.push_back(r.eta_eff);
      etae.push_back(r.eta_eff_err);
      sI += r.I_GVD;
    }
    a.phic[g] = fit_phic(phi, phie, eta, etae, opt.exponent, opt.free_exponent, d.groups[g].label,
                         opt.max_iter);
    a.group_IGVD[g] = sI / static_cast<double>(rows.size());
  }
  // (2) alpha_phi and (3) mu(I)
  {
    const std::size_t N = d.runs.size();
    std::vector<double> Icw(N), Ica(N), Icwe, Icae, phi(N), phie(N), pc(N), mu(N), mue(N);
    for (std::size_t i = 0; i < N; ++i) {
      const Run& r = d.runs[i];
      Icw[i] = r.I_cw;
      Ica[i] = r.I_ca;
      if (d.has_Icw_err) Icwe.push_back(r.I_cw_err);
      if (d.has_Ica_err) Icae.push_back(r.I_ca_err);
      phi[i] = r.phi_s;
      phie[i] = r.phi_s_err;
      pc[i] = a.phic[r.group].phi_c;
      mu[i] = r.mu_eff;
      mue[i] = r.mu_eff_err;
    }
    a.alpha = fit_alpha(Icw, Icwe, phi, phie, pc);
    a.mu_cw = fit_mu(Icw, Icwe, mu, mue, "mu(I_cw) fit", start ? &start->mu_cw.lsq.p : nullptr, opt.max_iter);
    a.mu_ca = fit_mu(Ica, Icae, mu, mue, "mu(I_ca) fit", start ? &start->mu_ca.lsq.p : nullptr, opt.max_iter);
  }
  // (4) d_ac against d_aw
  {
    std::vector<double> x, y, s;
    for (const auto& g : d.groups)
      if (g.has_dac)
        for (std::size_t k : g.rows) {
          x.push_back(d.runs[k].d_aw);
          y.push_back(d.runs[k].d_ac);
          if (d.has_dac_err) s.push_back(d.runs[k].d_ac_err);
        }
    // (a line needs two distinct d_aw, i.e. two GSDs, and a residual: three runs)
    const bool spread = !x.empty() && *std::max_element(x.begin(), x.end()) > *std::min_element(x.begin(), x.end());
    if (!x.empty() && (!spread || x.size() < 3))
      a.notes.push_back("the d_ac-d_aw fit (4) is skipped: it needs runs of at least two d_aw (GSDs) and three "
                        "runs, got " + std::to_string(x.size()) + (spread ? " runs" : " runs of one d_aw"));
    else if (!x.empty()) {
      a.have_dac = true;
      a.dac = fit_line(x, y, s, "d_ac-d_aw fit");
      const double n = static_cast<double>(x.size());
      a.dac_sigma = a.dac.rms * std::sqrt(n / (n - 2));
    }
  }
  // (5) granular temperature
  {
    std::vector<double> dphi, dphie, theta, slog;
    std::size_t dropped = 0;
    for (std::size_t g = 0; g < G; ++g) {
      if (!d.groups[g].has_Tg) continue;
      for (std::size_t k : d.groups[g].rows) {
        const Run& r = d.runs[k];
        const double x = a.phic[g].phi_c - r.phi_s;
        if (!(x > 0)) {
          ++dropped;
          continue;
        }
        a.T_rows.push_back(k);
        dphi.push_back(x);
        dphie.push_back(std::sqrt(sq(r.phi_s_err) + sq(a.phic[g].phi_c_err)));
        theta.push_back(r.T_g / sq(r.rate * r.d_aw));
        if (d.has_Tg_err) slog.push_back(r.T_g_err / r.T_g);
      }
    }
    if (dropped) a.notes.push_back(std::to_string(dropped) + " runs with phi_s >= phi_c left out of the T_g fit");
    if (!dphi.empty()) {
      a.have_T = true;
      a.T = fit_power(dphi, dphie, theta, slog, "T_g fit");
      const double n = static_cast<double>(dphi.size());
      a.T_sigma_log = a.T.rms_log * std::sqrt(n / (n - 2));
    }
  }
  // (6) phi_c(I_GVD)
  {
    std::vector<double> I, phi, s;
    std::vector<std::size_t> cls;
    for (std::size_t g = 0; g < G; ++g) {
      I.push_back(a.group_IGVD[g]);
      phi.push_back(a.phic[g].phi_c);
      s.push_back(a.phic[g].phi_c_err);
      cls.push_back(d.groups[g].friction);
    }
    PhicIgvdOptions o = opt.igvd;
    const std::size_t k = d.frictions.size() + (o.free_beta ? 1 : 0) + (o.free_ig0 ? 1 : 0);
    const std::string why = "the phi_c(I_GVD) fit (6) needs at least " + std::to_string(k + 1) +
                            " groups (one phi_c each) for its " + std::to_string(k) + " parameters (beta" +
                            (o.free_ig0 ? ", I_g0" : "") + ", one phi_c0 for each of the " +
                            std::to_string(d.frictions.size()) + " mu_p values); the table has " +
                            std::to_string(G) + " groups";
    if (G < k + 1 && !opt.skip_igvd_if_too_few) throw UsageError(why);
    if (G < k + 1) {
      a.notes.push_back(why + ": fit 6 skipped (no beta, phi_c0, I_g0, rms_phic_IGVD)");
    } else {
      if (start) {
      o.beta = start->igvd.beta;
      if (o.free_ig0) o.I_g0 = start->igvd.I_g0;
    }
      a.igvd = fit_phic_igvd(I, phi, s, cls, d.frictions.size(), o, "phi_c(I_GVD) fit over the groups",
                             opt.max_iter);
      a.have_igvd = true;
    }
  }
  return a;
}

double birge_scale(double chi2, double dof) {
  if (!(dof > 0) || !(chi2 > dof)) return 1.0;
  return gsl_cdf_chisq_Q(chi2, dof) < 0.01 ? std::sqrt(chi2 / dof) : 1.0;
}

std::vector<Constant> constants(const Dataset& d, const Analysis& a, const Options& opt) {
  std::vector<Constant> c;
  const std::size_t N = d.runs.size(), G = d.groups.size();
  auto scale = [&](double chi2, double dof) { return opt.scale_errors ? birge_scale(chi2, dof) : 1.0; };
  // Give the constants pushed since index `from` the scale factor of their fit.
  auto scaled = [&](std::size_t from, double f) {
    for (std::size_t i = from; i < c.size(); ++i) c[i].scale = f;
  };
  for (std::size_t g = 0; g < G; ++g) {
    const auto& f = a.phic[g];
    const std::size_t from = c.size();
    c.push_back({"phi_c", d.groups[g].label, f.phi_c, f.phi_c_err, f.n_points});
    if (opt.free_exponent) c.push_back({"n_eta", d.groups[g].label, f.n, f.n_err, f.n_points});
    scaled(from, scale(f.chi2, double(f.n_points) - double(f.n_params)));
  }
  if (opt.free_exponent) {
    // One exponent for the whole table: inverse-variance weighted mean of the groups' n_eta.
    double sw = 0, swn = 0;
    for (const auto& f : a.phic) {
      const double w = 1.0 / (f.n_err * f.n_err);
      sw += w;
      swn += w * f.n;
    }
    const double mean = swn / sw;
    double chi2 = 0;
    for (const auto& f : a.phic) chi2 += (f.n - mean) * (f.n - mean) / (f.n_err * f.n_err);
    c.push_back({"n_eta", "", mean, 1.0 / std::sqrt(sw), N});
    scaled(c.size() - 1, scale(chi2, double(G) - 1));  // the groups' exponents disagree
  } else {
    // The exponent held fixed is an input, echoed (as I_g0 is) so that the checks can say so.
    Constant n_eta{"n_eta", "", opt.exponent, 0, N};
    n_eta.fixed = true;
    c.push_back(n_eta);
  }
  c.push_back({"alpha_phi", "", a.alpha.p[0], a.alpha.err(0), N});
  scaled(c.size() - 1, scale(a.alpha.chi2, a.alpha.dof()));
  for (int which = 0; which < 2; ++which) {
    const MuFit& m = which == 0 ? a.mu_cw : a.mu_ca;
    const std::string sfx = which == 0 ? "_Icw" : "_Ica";
    const std::size_t from = c.size();
    c.push_back({"mu_1" + sfx, "", m.lsq.p[0], m.lsq.err(0), N});
    c.push_back({"mu_2" + sfx, "", m.lsq.p[1], m.lsq.err(1), N});
    c.push_back({"I_0" + sfx, "", m.lsq.p[2], m.lsq.err(2), N});
    scaled(from, scale(m.lsq.chi2, m.lsq.dof()));
  }
  const double df = a.mu_cw.lsq.dof();
  auto stat = [&](const std::string& name, double v, double e, std::size_t n) {
    Constant k{name, "", v, e, n};
    k.statistic = true;
    c.push_back(k);
  };
  // Under the model, chi^2/dof has SD sqrt(2/dof): the covariance-side error of the collapse measure.
  stat("collapse_I_cw", a.mu_cw.red_chi2, std::sqrt(2.0 / df), N);
  stat("collapse_I_ca", a.mu_ca.red_chi2, std::sqrt(2.0 / df), N);
  stat("collapse_ratio", a.mu_ca.red_chi2 / a.mu_cw.red_chi2, NAN, N);
  stat("collapse_rms_I_cw", a.mu_cw.rms, NAN, N);
  stat("collapse_rms_I_ca", a.mu_ca.rms, NAN, N);
  if (a.have_dac) {
    const std::size_t n = a.dac.lsq.n;
    c.push_back({"dac_slope", "", a.dac.lsq.p[1], a.dac.lsq.err(1), n});
    c.push_back({"dac_intercept", "", a.dac.lsq.p[0], a.dac.lsq.err(0), n});
    // Unweighted (no d_ac_err): the bootstrap already uses the residual scatter.
    if (d.has_dac_err) scaled(c.size() - 2, scale(a.dac.lsq.chi2, a.dac.lsq.dof()));
    stat("dac_r2", a.dac.r2, NAN, n);
  }
  if (a.have_T) {
    const std::size_t n = a.T.lsq.n;
    c.push_back({"nu_T", "", a.T.nu, a.T.nu_err, n});
    c.push_back({"C_T", "", a.T.C, a.T.C * a.T.lsq.err(0), n});
    if (d.has_Tg_err) scaled(c.size() - 2, scale(a.T.lsq.chi2, a.T.lsq.dof()));
  }
  if (!a.have_igvd) return c;
  const auto& f = a.igvd;
  const std::size_t from6 = c.size();
  Constant beta{"beta", "", f.beta, f.beta_err, G};
  beta.fixed = !opt.igvd.free_beta;
  c.push_back(beta);
  for (std::size_t k = 0; k < d.frictions.size(); ++k) {
    std::size_t n = 0;
    for (const auto& g : d.groups) n += g.friction == k ? 1 : 0;
    c.push_back({"phi_c0", d.frictions[k], f.phi_c0[k], f.phi_c0_err[k], n});
  }
  Constant ig0{"I_g0", "", f.I_g0, f.I_g0_err, G};
  ig0.fixed = !opt.igvd.free_ig0;
  c.push_back(ig0);
  scaled(from6, scale(f.chi2, double(f.n_points) - double(f.n_params)));
  stat("rms_phic_IGVD", f.rms, NAN, G);
  return c;
}

double percentile(std::vector<double> x, double q) {
  if (x.empty()) return NAN;
  std::sort(x.begin(), x.end());
  const double h = q * static_cast<double>(x.size() - 1);
  const std::size_t lo = static_cast<std::size_t>(std::floor(h));
  const std::size_t hi = std::min(lo + 1, x.size() - 1);
  return x[lo] + (h - static_cast<double>(lo)) * (x[hi] - x[lo]);
}

double robust_sd(const std::vector<double>& x) {
  if (x.size() < 2) return NAN;
  return 0.5 * (percentile(x, 0.8413447461) - percentile(x, 0.1586552539));
}

namespace {
// Factor exp(s z) of a lognormal deviate whose relative SD is `rel`: s^2 = ln(1 + rel^2).
double lognormal(double rel, double z) { return std::exp(std::sqrt(std::log1p(rel * rel)) * z); }
}  // namespace

Dataset perturb(const Dataset& d, const Analysis& base, Gauss& z) {
  Dataset p = d;
  for (auto& r : p.runs) {
    // A fixed number of deviates per row, so resample b uses the same stream whatever happens.
    const double z1 = z(), z2 = z(), z3 = z(), z4 = z(), z5 = z(), z6 = z(), z7 = z();
    r.phi_s += r.phi_s_err * z1;
    // eta_eff and T_g are positive: lognormal deviates with the row's relative SD, so a row with
    // a large error cannot turn negative (identical to x + sigma z to first order).
    r.eta_eff *= lognormal(r.eta_eff_err / r.eta_eff, z2);
    r.mu_eff += r.mu_eff_err * z3;
    if (d.has_Icw_err) r.I_cw += r.I_cw_err * z4;
    if (d.has_Ica_err) r.I_ca += r.I_ca_err * z5;
    if (!std::isnan(r.d_ac)) r.d_ac += (d.has_dac_err ? r.d_ac_err : base.dac_sigma) * z6;
    if (!std::isnan(r.T_g)) r.T_g *= lognormal(d.has_Tg_err ? r.T_g_err / r.T_g : base.T_sigma_log, z7);
  }
  return p;
}

namespace {

std::vector<Summary> summarize(const std::vector<Constant>& base, const std::vector<std::vector<double>>& samples,
                               std::size_t B) {
  std::vector<Summary> out;
  for (std::size_t j = 0; j < base.size(); ++j) {
    Summary s;
    s.c = base[j];
    const double v = s.c.value;
    if (s.c.fixed) {
      s.err = 0;
      s.ci_low = s.ci_high = v;
    } else if (B == 0 || samples[j].size() < 2) {
      s.err = s.c.err_cov;
      s.ci_low = v - 1.959963985 * s.err;
      s.ci_high = v + 1.959963985 * s.err;
    } else {
      const auto& x = samples[j];
      if (s.c.statistic) {  // value +- 1.96 SD: the plain SD of the resamples
        double m = 0;
        for (double e : x) m += e;
        m /= static_cast<double>(x.size());
        double ss = 0;
        for (double e : x) ss += sq(e - m);
        s.err = std::sqrt(ss / static_cast<double>(x.size() - 1));
        s.ci_low = v - 1.959963985 * s.err;
        s.ci_high = v + 1.959963985 * s.err;
      } else {
        s.err = robust_sd(x);
        // Bias-corrected percentile interval (Efron 1981): z0 = Phi^-1(fraction of resamples
        // below the estimate) measures the median bias of the resamples, which the percentile
        // interval would otherwise double; the interval is the Phi(2 z0 -+ 1.96) percentiles.
        double below = 0;
        for (double e : x) below += e < v ? 1.0 : e == v ? 0.5 : 0.0;
        const double nx = static_cast<double>(x.size());
        const double p0 = std::clamp(below / nx, 0.5 / nx, 1.0 - 0.5 / nx);
        const double z0 = gsl_cdf_ugaussian_Pinv(p0);
        s.ci_low = percentile(x, gsl_cdf_ugaussian_P(2 * z0 - 1.959963985));
        s.ci_high = percentile(x, gsl_cdf_ugaussian_P(2 * z0 + 1.959963985));
      }
    }
    s.err_unscaled = s.err;
    if (s.c.scale > 1 && !s.c.fixed && !s.c.statistic) {
      s.err *= s.c.scale;
      s.ci_low = v - s.c.scale * (v - s.ci_low);
      s.ci_high = v + s.c.scale * (s.ci_high - v);
    }
    out.push_back(s);
  }
  return out;
}

}  // namespace

BootstrapResult bootstrap(const Dataset& d, const Analysis& base, const Options& opt, std::size_t B,
                          std::uint64_t seed) {
  const std::vector<Constant> c0 = constants(d, base, opt);
  std::vector<std::vector<double>> samples(c0.size());
  BootstrapResult res;
  res.resamples = B;
  Rng rng(seed);
  Gauss z(rng);
  for (std::size_t b = 0; b < B; ++b) {
    const Dataset p = perturb(d, base, z);
    try {
      const Analysis a = analyze(p, opt, &base);
      const std::vector<Constant> c = constants(p, a, opt);
      if (c.size() != c0.size()) throw RuntimeFailure("bootstrap resample gave a different set of constants");
      for (std::size_t j = 0; j < c.size(); ++j)
        if (std::isfinite(c[j].value)) samples[j].push_back(c[j].value);
    } catch (const std::exception& e) {
      if (res.failed++ == 0) res.first_failure = e.what();
    }
  }
  if (B > 0 && res.failed * 10 > B)
    throw RuntimeFailure("bootstrap: " + std::to_string(res.failed) + " of " + std::to_string(B) +
                         " resamples failed (first: " + res.first_failure + ")");
  res.rows = summarize(c0, samples, B);
  return res;
}

RcpData rcp_from_table(const io::Table& t) {
  RcpData r;
  for (const char* c : {"I_GVD", "phi_rcp"})
    if (t.find_column(c) < 0)
      throw UsageError(t.source + ": missing column '" + std::string(c) +
                       "' (the RCP table needs columns I_GVD phi_rcp [phi_rcp_err])");
  const std::size_t ci = t.require_column("I_GVD"), cp = t.require_column("phi_rcp");
  const int ce = t.find_column("phi_rcp_err");
  for (std::size_t i = 0; i < t.rows.size(); ++i) {
    r.I_GVD.push_back(finite_cell(t, i, ci, Check::NonNegative));
    r.phi.push_back(finite_cell(t, i, cp, Check::Fraction));
    if (ce >= 0) r.err.push_back(finite_cell(t, i, static_cast<std::size_t>(ce), Check::Positive));
  }
  return r;
}

BootstrapResult fit_rcp(const RcpData& r, const PhicIgvdOptions& opt_in, std::size_t B, std::uint64_t seed,
                        PhicIgvdFit* fit_out, bool scale_errors) {
  PhicIgvdOptions opt = opt_in;
  opt.free_beta = false;
  opt.free_ig0 = false;
  const std::size_t m = r.phi.size();
  const std::vector<std::size_t> cls(m, 0);
  const std::string what = "phi_RCP(I_GVD) fit";
  const PhicIgvdFit f = fit_phic_igvd(r.I_GVD, r.phi, r.err, cls, 1, opt, what);
  if (fit_out) *fit_out = f;
  std::vector<Constant> c0;
  c0.push_back({"phi_c0", "rcp", f.phi_c0[0], f.phi_c0_err[0], m});
  // Weighted by phi_rcp_err: an empirical law that misses the points by more than their errors
  // gets its errors from the actual scatter. (Unweighted: the resamples use the scatter already.)
  if (scale_errors && !r.err.empty()) c0.back().scale = birge_scale(f.chi2, double(m) - 1);
  Constant rms{"rms_rcp", "rcp", f.rms, NAN, m};
  rms.statistic = true;
  c0.push_back(rms);
  Constant beta{"beta", "rcp", opt.beta, 0, m};
  beta.fixed = true;
  c0.push_back(beta);
  Constant ig0{"I_g0", "rcp", opt.I_g0, 0, m};
  ig0.fixed = true;
  c0.push_back(ig0);
  const double s_res = f.rms * std::sqrt(static_cast<double>(m) / static_cast<double>(m - 1));
  std::vector<std::vector<double>> samples(c0.size());
  BootstrapResult res;
  res.resamples = B;
  Rng rng(seed);
  Gauss z(rng);
  for (std::size_t b = 0; b < B; ++b) {
    std::vector<double> phi = r.phi;
    for (std::size_t i = 0; i < m; ++i) phi[i] += (r.err.empty() ? s_res : r.err[i]) * z();
    try {
      const PhicIgvdFit fb = fit_phic_igvd(r.I_GVD, phi, r.err, cls, 1, opt, what);
      samples[0].push_back(fb.phi_c0[0]);
      samples[1].push_back(fb.rms);
    } catch (const std::exception& e) {
      if (res.failed++ == 0) res.first_failure = e.what();
    }
  }
  if (B > 0 && res.failed * 10 > B)
    throw RuntimeFailure("bootstrap: " + std::to_string(res.failed) + " of " + std::to_string(B) +
                         " resamples failed (first: " + res.first_failure + ")");
  res.rows = summarize(c0, samples, B);
  return res;
}

}  // namespace polyshear::fit

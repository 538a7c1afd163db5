#include "polyshear/series/steady_row.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "polyshear/core/errors.h"
#include "polyshear/io/tsv.h"

namespace polyshear::series {

namespace {

bool contains(const std::vector<std::string>& v, const std::string& s) {
  return std::find(v.begin(), v.end(), s) != v.end();
}

std::string clean(std::string s) {
  for (char& c : s)
    if (c == '\t' || c == '\n' || c == '\r') c = ' ';
  return s.empty() ? "unknown" : s;
}

std::string exact_integer_or_number(double x) {
  if (std::isfinite(x) && x == std::floor(x) && std::fabs(x) < 9007199254740992.0) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.0f", x);
    return buf;
  }
  return io::format_number(x);
}

}  // namespace

io::RunSeries cut_to_strain(io::RunSeries run, double to_strain) {
  const auto* strain = run.find("strain");
  if (!strain) throw UsageError(run.source + ": no 'strain' series");
  // Output rows sit on steps, not on exact strains: a run stopped at T ends at a row within a step
  // of T, and a longer run has its rows up to half an output interval away from T. So a sample
  // belongs to the cut when it lies below T + half the mean sample spacing.
  const std::size_t m = strain->size();
  const double spacing = m > 1 ? ((*strain)[m - 1] - (*strain)[0]) / static_cast<double>(m - 1) : 0.0;
  const double cut = to_strain + 0.5 * std::max(spacing, 0.0);
  std::size_t n = 0;
  while (n < strain->size() && (*strain)[n] <= cut) ++n;
  for (auto& v : run.values) v.resize(std::min(n, v.size()));
  if (run.line_of_sample.size() > n) run.line_of_sample.resize(n);
  return run;
}

SteadyRow extract_steady(io::RunSeries run, const PlateauOptions& opt) {
  if (!run.string("stopped").empty() && !opt.allow_stopped)
    throw UsageError(run.source + ": the run was stopped before its end (" + run.string("stopped") +
                     "): resume it (shear-sim --resume CHECKPOINT) and extract the finished run, or give "
                     "--allow-stopped to analyse the part that was run");
  // The samples in time order: every statistic below (the plateau, the block means, the cut at
  // --to-strain) assumes it, and a series out of order is not a run's output.
  for (const char* axis : {"time", "strain"})
    if (const auto* x = run.find(axis))
      for (std::size_t k = 1; k < x->size(); ++k)
        if (!((*x)[k] > (*x)[k - 1]))
          throw UsageError(run.source +
                           (k < run.line_of_sample.size() ? ":" + std::to_string(run.line_of_sample[k]) : std::string()) +
                           ": " + axis + " = " + io::format_number((*x)[k]) + " does not increase (the sample before: " +
                           io::format_number((*x)[k - 1]) + "); the samples must be in time order");
  SteadyRow row;
  row.run = run.string("run_id").empty() ? run.source : run.string("run_id");
  if (!std::isnan(opt.to_strain)) {
    run = cut_to_strain(std::move(run), opt.to_strain);
    const std::size_t kept = run.find("strain")->size();
    if (kept < opt.min_samples)
      throw UsageError(run.source + ": --to-strain " + io::format_number(opt.to_strain) + " leaves " +
                       std::to_string(kept) + " samples, at least " + std::to_string(opt.min_samples) +
                       " are needed");
  }
  const auto* strain = run.find("strain");
  if (!strain) throw UsageError(run.source + ": no 'strain' series");

  std::vector<std::string> names;
  std::vector<std::vector<double>> values;
  for (std::size_t k = 0; k < run.names.size(); ++k) {
    if (run.names[k] == "time" || run.names[k] == "strain") continue;
    names.push_back(run.names[k]);
    values.push_back(run.values[k]);
  }
  const auto* tau = run.find("tau");
  const auto* sn = run.find("sigma_n");
  const double rate = run.number("rate");
  if (tau && sn && !run.find("mu_eff")) {
    std::vector<double> mu(tau->size());
    bool ok = true;
    for (std::size_t i = 0; i < mu.size(); ++i) {
      ok = ok && (*sn)[i] != 0;
      mu[i] = ok ? (*tau)[i] / (*sn)[i] : 0;
    }
    if (ok) {
      names.push_back("mu_eff");
      values.push_back(std::move(mu));
    }
  }
  if (!run.find("eta_eff")) {
    if (tau && std::isfinite(rate) && rate != 0) {
      std::vector<double> eta(tau->size());
      for (std::size_t i = 0; i < eta.size(); ++i) eta[i] = (*tau)[i] / rate;
      names.push_back("eta_eff");
      values.push_back(std::move(eta));
    } else if (tau) {
      row.warnings.push_back("no finite non-zero 'rate' attribute: eta_eff, I_ca and I_cw are nan");
    }
  }

  try {
    row.analysis = analyse_plateau(*strain, names, values, opt);
  } catch (const UsageError& e) {
    throw UsageError(run.source + ": " + e.what());
  }
  for (std::size_t k = 0; k < names.size(); ++k) row.quantities.emplace_back(names[k], row.analysis.quantities[k].estimate);
  for (const auto& w : row.analysis.warnings) row.warnings.push_back(w);

  const double nan = std::nan("");
  row.I_ca = row.I_ca_err = row.I_cw = row.I_cw_err = nan;
  for (const auto& [name, est] : row.quantities) {
    if (name != "sigma_n") continue;
    const double density = run.number("density");
    const double root = std::sqrt(density / std::fabs(est.mean));  // sigma_n > 0 is compressive
    row.I_ca = rate * run.number("d_mean") * root;
    row.I_cw = rate * run.number("d_aw") * root;
    row.I_ca_err = std::fabs(row.I_ca) * est.err / (2 * std::fabs(est.mean));
    row.I_cw_err = std::fabs(row.I_cw) * est.err / (2 * std::fabs(est.mean));
  }
  run.names.clear();
  run.values.clear();
  run.line_of_sample.clear();
  row.input = std::move(run);
  return row;
}

std::vector<std::string> quantity_order(const std::vector<SteadyRow>& rows) {
  std::vector<std::string> canon;
  for (const auto& s : io::run_series_names()) {
    if (s == "time" || s == "strain") continue;
    canon.push_back(s);
    if (s == "mu_eff") canon.push_back("eta_eff");
  }
  std::vector<std::string> present;
  for (const auto& r : rows)
    for (const auto& q : r.quantities)
      if (!contains(present, q.first)) present.push_back(q.first);
  std::vector<std::string> out;
  for (const auto& c : canon)
    if (contains(present, c)) out.push_back(c);
  for (const auto& p : present)
    if (!contains(out, p)) out.push_back(p);
  return out;
}

std::vector<std::string> steady_columns(const std::vector<std::string>& quantities) {
  std::vector<std::string> c{"run", "dist"};
  for (const auto& a : io::run_number_attributes()) c.push_back(a);
  for (const char* s : {"I_ca", "I_ca_err", "I_cw", "I_cw_err"}) c.emplace_back(s);
  for (const auto& q : quantities) {
    c.push_back(q);
    c.push_back(q + "_err");
  }
  for (const char* s : {"plateau_start", "n_eff", "steady", "version", "command"}) c.emplace_back(s);
  return c;
}

std::vector<std::string> steady_cells(const SteadyRow& row, const std::vector<std::string>& quantities) {
  auto f = io::format_number;
  std::vector<std::string> c{clean(row.run), clean(row.input.string("dist"))};
  for (const auto& a : io::run_number_attributes()) {
    const double x = row.input.number(a);
    c.push_back(a == "seed" || a == "n_particles" ? exact_integer_or_number(x) : f(x));
  }
  for (double x : {row.I_ca, row.I_ca_err, row.I_cw, row.I_cw_err}) c.push_back(f(x));
  for (const auto& q : quantities) {
    const auto it = std::find_if(row.quantities.begin(), row.quantities.end(),
                                 [&](const auto& p) { return p.first == q; });
    if (it == row.quantities.end()) {
      c.push_back("nan");
      c.push_back("nan");
    } else {
      c.push_back(f(it->second.mean));
      c.push_back(f(it->second.err));
    }
  }
  c.push_back(f(row.analysis.plateau_start));
  c.push_back(f(row.analysis.n_eff));
  c.push_back(row.analysis.steady ? "1" : "0");
  c.push_back(clean(row.input.string("version")));
  c.push_back(clean(row.input.string("command")));
  return c;
}

}  // namespace polyshear::series

// gsd-gen: sample particle diameters from a grain size distribution and report the grain-volume
// statistics of the paper (d_aw, S_v, delta_v, I_GVD). Thin main: parse, call the library, write.
#include <cmath>
#include <vector>

#include "polyshear/gsd/distribution.h"
#include "polyshear/gsd/stats.h"
#include "polyshear/io/atomic_file.h"
#include "polyshear/io/tsv.h"
#include "gsd_flags.h"
#include "tool_main.h"

using namespace polyshear;

namespace {

std::vector<std::string> stats_row(const gsd::Distribution& dist, const gsd::GsdStats& s) {
  const auto& sp = dist.spec();
  auto f = io::format_number;
  return {gsd::family_name(sp.family), f(sp.eta), f(dist.lower()), f(dist.upper()), f(s.n),
          f(s.d_mean), f(s.d_aw), f(s.S_v), f(s.delta_v), f(s.I_GVD), f(s.delta_d), f(s.S_d),
          f(s.d_min), f(s.d_max)};
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{
      "Sample particle diameters (m) from a grain size distribution, or report its grain-volume\n"
      "statistics (d_aw, S_v, delta_v, I_GVD as in the paper). CDFs are number-based.\n"
      "  D1|fuller  C = ((d-dmin)/(dmax-dmin))^eta           --eta --dmin --dmax\n"
      "  D2         C = (d/dmax)^eta, rejected below dmin     --eta --dmin --dmax\n"
      "  D3         C = 1-(d/dmin)^-eta, rejected above dmax  --eta --dmin --dmax\n"
      "  mono       one size                                  --diameter\n"
      "  bidisperse two sizes       --d-small --d-large and --number-frac-large or --volume-frac-large\n"
      "  lognormal, gamma           --mean --cv (number mean and relative sd of d), optional\n"
      "                             truncation --dmin --dmax\n"
      "Output: a TSV with provenance lines, then a column 'd' (default), one statistics row\n"
      "(--stats), or the curve 'd pdf cdf' of the law (--curve N).",
      "gsd-gen"};
  app.footer(
      "Examples:\n"
      "  gsd-gen --dist D3 --eta 2 --dmin 0.01 --dmax 0.1 -n 5000 --seed 7 > diameters.tsv\n"
      "  gsd-gen --dist D3 --eta 2 --dmin 0.01 --dmax 0.1 --stats --exact\n"
      "  gsd-gen --dist lognormal --mean 0.02 --cv 0.3 --stats -n 1e5\n");
  tools::add_version_flag(app);
  gsd::GsdSpec spec;
  std::string dist_name;
  double n = 0;  // (a double so that -n 1e5 is accepted; a whole number is required)
  double solid_volume = gsd::kUnset;
  unsigned long long seed = 1;
  bool stats = false, exact = false;
  int curve = 0;
  std::string out = "-";
  app.add_option("--dist", dist_name, "distribution: D1 (fuller), D2, D3, mono, bidisperse, lognormal, gamma")
      ->required();
  tools::add_gsd_parameter_flags(app, spec);
  auto* opt_n = app.add_option("-n", n, "number of grains to sample, in [1, 1e9]");
  auto* opt_v = app.add_option("--solid-volume", solid_volume,
                               "sample until the spheres' volume reaches V (m^3)");
  opt_n->excludes(opt_v);
  app.add_option("--seed", seed, "random seed (default 1); same seed, same bytes")
      ->capture_default_str()
      ->check(CLI::NonNegativeNumber);
  app.add_flag("--stats", stats, "write one statistics row instead of the diameters");
  app.add_flag("--exact", exact, "with --stats: statistics of the law itself, by quadrature");
  app.add_option("--curve", curve, "write the law's pdf (1/m) and cdf at N diameters, N in [2, 1e6]");
  app.add_option("-o,--output", out, "output file (default '-' = stdout), written atomically");

  return tools::run_tool(app, argc, argv, [&] {
    spec.family = gsd::parse_family(dist_name);
    const auto dist = gsd::Distribution::make(spec);
    const bool sized = opt_n->count() > 0 || opt_v->count() > 0;
    if (exact && !stats) throw UsageError("--exact goes with --stats");
    if (curve != 0 && (stats || sized))
      throw UsageError("--curve writes the law itself: it takes no --stats, -n or --solid-volume");
    if (exact && sized) throw UsageError("--stats --exact describes the law: it takes no -n or --solid-volume");
    if (!exact && curve == 0 && !sized)
      throw UsageError("give -n N or --solid-volume V to sample (or --stats --exact, or --curve N)");
    if (opt_n->count() && (!(n >= 1 && n <= 1e9) || n != std::floor(n)))
      throw UsageError("-n = " + io::format_number(n) + " is not a whole number in the valid range [1, 1e9]");

    io::Provenance prov{"gsd-gen", io::quote_command_line(argc, argv), {}};
    io::Output output(out);
    std::ostream& os = output.stream();

    if (curve != 0) {
      if (curve < 2 || curve > 1000000)
        throw UsageError("--curve = " + std::to_string(curve) + " is outside the valid range [2, 1e6]");
      if (dist.discrete()) throw UsageError("--curve needs a continuous law, not --dist " + dist_name);
      double lo = dist.lower(), hi = dist.upper();
      if (!std::isfinite(hi)) {  // plot up to the 99.99% quantile
        double b = spec.mean;
        while (dist.cdf(b) < 0.9999) b *= 1.5;
        hi = b;
      }
      io::write_provenance(os, prov);
      io::write_row(os, {"d", "pdf", "cdf"});
      for (int i = 0; i < curve; ++i) {
        const double d = lo + (hi - lo) * i / (curve - 1);
        io::write_number_row(os, {d, dist.pdf(d), dist.cdf(d)});
      }
      output.commit();
      return 0;
    }

    if (exact) {
      io::write_provenance(os, prov);
      io::write_row(os, gsd::stats_columns());
      io::write_row(os, stats_row(dist, gsd::exact_stats(dist)));
      output.commit();
      return 0;
    }

    if (opt_v->count()) {
      if (!(solid_volume > 0) || !std::isfinite(solid_volume))
        throw UsageError("--solid-volume must be a positive volume (m^3)");
      const double mean_v = M_PI / 6 * dist.expect([](double d) { return d * d * d; });
      if (solid_volume / mean_v > 1e9)
        throw UsageError("--solid-volume = " + io::format_number(solid_volume) + " m^3 needs about " +
                         io::format_number(solid_volume / mean_v) + " grains (at most 1e9)");
    }
    Rng rng(seed);
    std::vector<double> d;
    if (opt_n->count()) {
      d.resize(static_cast<std::size_t>(n));
      for (auto& x : d) x = dist.sample(rng);
    } else {
      double v = 0;
      while (v < solid_volume) {
        d.push_back(dist.sample(rng));
        v += M_PI / 6 * d.back() * d.back() * d.back();
      }
    }
    prov.extra.emplace_back("seed", std::to_string(seed));
    io::write_provenance(os, prov);
    if (stats) {
      io::write_row(os, gsd::stats_columns());
      io::write_row(os, stats_row(dist, gsd::sample_stats(d)));
    } else {
      io::write_row(os, {"d"});
      for (double x : d) os << io::format_number(x) << '\n';
    }
    output.commit();
    return 0;
  });
}

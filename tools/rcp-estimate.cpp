// rcp-estimate: random close packing fraction of a sample of sphere diameters by the 1D method of
// Farr & Groot (2009), with its sampling error, the sample's I_GVD, and the Desmond & Weeks (2014)
// fit for comparison. Thin main: parse, read, call the library, write one row.
#include <cmath>
#include <string>
#include <vector>

#include "polyshear/gsd/stats.h"
#include "polyshear/io/atomic_file.h"
#include "polyshear/io/tsv.h"
#include "polyshear/rcp/desmond_weeks.h"
#include "polyshear/rcp/farr_groot.h"
#include "polyshear/rcp/law_stats.h"
#include "gsd_flags.h"
#include "tool_main.h"

using namespace polyshear;

namespace {

std::vector<double> read_diameters(const std::string& path) {
  const io::Table t = io::read_tsv_file(path);
  const std::size_t col = t.require_column("d");
  if (t.rows.empty()) throw UsageError(t.source + ": no diameters (column 'd' has no rows)");
  std::vector<double> d(t.rows.size());
  for (std::size_t r = 0; r < t.rows.size(); ++r) {
    d[r] = t.number(r, col);
    if (!(d[r] > 0) || !std::isfinite(d[r]))
      throw UsageError(t.source + ":" + std::to_string(t.line_of_row[r]) + ": column 'd': " +
                       t.rows[r][col] + " is not a positive finite diameter (m)");
  }
  return d;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{
      "Random close packing fraction phi_rcp of spheres with the diameters of a table (column 'd',\n"
      "in m, e.g. from gsd-gen; '-' = stdin), by the one-dimensional method of Farr & Groot,\n"
      "J. Chem. Phys. 131, 244104 (2009): chords of spheres drawn with weight d^2 are packed on a\n"
      "line, longest first, each into the largest gap with a free length f times the shorter rod;\n"
      "f is calibrated so that equal spheres give phi = 0.6435 (docs/rcp.md).\n"
      "phi_rcp_err is the standard error over --repeats independent rod samples.\n"
      "Also: I_GVD of the sample (paper, Vmin/Vmax of the sample), and phi_dw, the EMPIRICAL FIT of\n"
      "Desmond & Weeks, PRE 90, 022204 (2014), 0.634 + 0.0658 delta_d + 0.0857 S_d delta_d^2\n"
      "(delta_d, S_d: polydispersity and skewness of the number distribution of diameters), a fit\n"
      "to their 3D packings, not a model; fitted for delta_d <= 0.4 (dw_in_range = 1 there). Its\n"
      "constants and range are as quoted second-hand, not checked against the paper (docs/rcp.md).\n"
      "Instead of a table, --dist lognormal|gamma|mono|bidisperse with gsd-gen's parameters draws\n"
      "the rods from the law itself (exact, also for broad laws whose volume lies in a tail a finite\n"
      "sample misses); the statistics are then those of the law (n = inf, Vmin/Vmax of the support).\n"
      "Output: provenance lines, then the header and one row:\n"
      "  n n_rods repeats free_length phi_rcp phi_rcp_err I_GVD delta_v S_v d_mean d_aw delta_d S_d\n"
      "  phi_dw dw_in_range",
      "rcp-estimate"};
  app.footer(
      "Examples:\n"
      "  gsd-gen --dist D3 --eta 1 --dmin 0.01 --dmax 0.1 -n 1e5 | rcp-estimate -\n"
      "  rcp-estimate --dist gamma --mean 1e-3 --cv 0.5\n");
  tools::add_version_flag(app);
  std::string input;
  double n_rods = 200000;  // a double so that 1e6 is accepted
  int repeats = 10;
  unsigned long long seed = 1;
  double free_length = rcp::kFreeLength;
  std::string out = "-";
  auto* opt_in = app.add_option("input", input, "diameters table with a column 'd' (m); '-' = stdin");
  gsd::GsdSpec spec;
  std::string dist_name;
  auto* opt_dist = app.add_option("--dist", dist_name,
                                  "estimate for a law instead: lognormal, gamma, mono, bidisperse");
  opt_in->excludes(opt_dist);
  const std::vector<CLI::Option*> law_options = tools::add_gsd_parameter_flags(app, spec, /*sampled_only=*/true);
  app.add_option("--rods", n_rods, "rods per repeat, in [100, 1e8]")->capture_default_str();
  app.add_option("--repeats", repeats, "independent rod samples, in [2, 1000]")->capture_default_str();
  app.add_option("--seed", seed, "random seed of the first repeat (repeat k uses seed + k)")
      ->capture_default_str()
      ->check(CLI::NonNegativeNumber);
  app.add_option("--free-length", free_length,
                 "free-length ratio f, in (0, 10]; default: calibrated to phi = 0.6435 for equal "
                 "spheres")
      ->capture_default_str();
  app.add_option("-o,--output", out, "output file (default '-' = stdout), written atomically");

  return tools::run_tool(app, argc, argv, [&] {
    if (!(n_rods >= 100 && n_rods <= 1e8) || n_rods != std::floor(n_rods))
      throw UsageError("--rods = " + io::format_number(n_rods) +
                       " is not a whole number in the valid range [100, 1e8]");
    if (repeats < 2 || repeats > 1000)
      throw UsageError("--repeats = " + std::to_string(repeats) +
                       " is outside the valid range [2, 1000]");
    if (!(free_length > 0 && free_length <= 10))
      throw UsageError("--free-length = " + io::format_number(free_length) +
                       " is outside the valid range (0, 10]");
    rcp::Options opt;
    opt.n_rods = static_cast<std::size_t>(n_rods);
    opt.repeats = repeats;
    opt.seed = seed;
    opt.free_length = free_length;
    gsd::GsdStats s;
    rcp::Estimate e;
    if (opt_dist->count()) {
      spec.family = gsd::parse_family(dist_name);
      const auto dist = gsd::Distribution::make(spec);
      s = rcp::has_closed_form_stats(dist) ? rcp::closed_form_stats(dist) : gsd::exact_stats(dist);
      e = rcp::estimate_law(dist, opt);
      input = "law --dist " + gsd::family_name(spec.family);
    } else {
      if (opt_in->count() == 0)
        throw UsageError("give a diameters table (or '-' for stdin), or --dist with its parameters");
      // (a table's diameters are used as they are: a law's parameter would be silently ignored)
      std::string law_flags;
      for (const CLI::Option* o : law_options)
        if (o->count() > 0) law_flags += (law_flags.empty() ? "" : ", ") + o->get_name();
      if (!law_flags.empty())
        throw UsageError(law_flags + ": parameters of a law, only with --dist (the table " + input +
                         " gives the diameters)");
      const std::vector<double> d = read_diameters(input);
      s = gsd::sample_stats(d);
      e = rcp::estimate(d, opt);
    }
    const double phi_dw = rcp::desmond_weeks(s.delta_d, s.S_d);

    io::Provenance prov{"rcp-estimate", io::quote_command_line(argc, argv), {}};
    prov.extra.emplace_back("input", input);
    prov.extra.emplace_back("seed", std::to_string(seed));
    prov.extra.emplace_back("method", "Farr & Groot 2009 1D rods; phi_mono calibration 0.6435");
    prov.extra.emplace_back("phi_dw", rcp::kDwLabel);
    io::Output output(out);
    std::ostream& os = output.stream();
    io::write_provenance(os, prov);
    io::write_row(os, {"n", "n_rods", "repeats", "free_length", "phi_rcp", "phi_rcp_err", "I_GVD",
                       "delta_v", "S_v", "d_mean", "d_aw", "delta_d", "S_d", "phi_dw",
                       "dw_in_range"});
    io::write_number_row(os, {s.n, n_rods, static_cast<double>(repeats),
                              free_length, e.phi, e.phi_err, s.I_GVD, s.delta_v, s.S_v, s.d_mean,
                              s.d_aw, s.delta_d, s.S_d, phi_dw,
                              rcp::desmond_weeks_in_range(s.delta_d) ? 1.0 : 0.0});
    output.commit();
    return 0;
  });
}

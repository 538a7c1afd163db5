// steady-extract: find the steady plateau of sheared runs and write one runs.tsv row per run with
// plateau means and autocorrelation-corrected errors. Thin main: parse, read, analyse, write.
#include <cmath>
#include <iostream>
#include <sstream>
#include <string>
#include <vector>

#include "polyshear/io/atomic_file.h"
#include "polyshear/io/run_reader.h"
#include "polyshear/io/tsv.h"
#include "polyshear/series/steady_row.h"
#include "tool_main.h"

using namespace polyshear;

int main(int argc, char** argv) {
  CLI::App app{
      "Find the steady plateau of sheared runs and write one runs.tsv row per run.\n"
      "Inputs: run.h5 files (from shear-sim) or series TSV (shear-sim --tsv; '-' = stdin): 'time' and\n"
      "'strain' are required, every other series is a quantity. The plateau start is common to all\n"
      "quantities: the latest of the Chodera (2016) starts (maximum of N_eff = (N - t0)/g) of the\n"
      "primary quantities, or --from-strain S; --to-strain T uses the run up to strain T only, as\n"
      "if it had stopped there (what a shorter run gives). For every quantity: plateau mean and\n"
      "its standard error corrected for autocorrelation (statistical inefficiency, cross-checked\n"
      "by block averaging), as 'name name_err'; also I_ca, I_cw (imposed rate, plateau sigma_n),\n"
      "eta_eff = tau/rate, plateau_start (strain), n_eff, steady. A plateau that drifts\n"
      "(|slope| > --drift-z standard errors), starts after half the run, or has fewer than\n"
      "--min-n-eff effective samples gets steady = 0 and a warning on stderr. Method and columns:\n"
      "docs/steady-extract.md.\n"
      "Exit status: 0 ok, 1 runtime failure, 2 bad usage or bad input (missing column, non-numeric\n"
      "cell, NaN in time, strain or a primary quantity, too few samples, an HDF5 file that is\n"
      "not a run). NaN in another quantity (undefined at that output, e.g. Z_c2 with no grain of\n"
      "two contacts) is passed on: the quantity is nan when its plateau holds one.",
      "steady-extract"};
  app.footer(
      "Examples:\n"
      "  steady-extract run.h5 [more.h5 ...] > runs.tsv\n"
      "  shear-sim ... --tsv | steady-extract -\n"
      "  steady-extract --to-strain 4 run.h5     (as if the run had stopped at strain 4)\n");
  tools::add_version_flag(app);
  std::vector<std::string> inputs;
  double from_strain = std::nan("");
  double to_strain = std::nan("");
  std::string primary = "phi_s,tau,sigma_n";
  series::PlateauOptions opt;
  bool no_header = false;
  std::string out = "-";
  app.add_option("inputs", inputs, "run.h5 or series TSV files; '-' reads a series TSV from stdin")
      ->required();
  auto* fs = app.add_option("--from-strain", from_strain,
                            "start the plateau at the first sample with strain >= S (default: automatic)");
  auto* ts = app.add_option("--to-strain", to_strain,
                            "use only the samples with strain <= T, as if the run had stopped at T "
                            "(default: the whole run)");
  app.add_option("--primary", primary,
                 "comma-separated quantities that decide the automatic start and steadiness "
                 "(default phi_s,tau,sigma_n; those absent are ignored, none present = all)")
      ->capture_default_str();
  app.add_option("--drift-z", opt.drift_z,
                 "drift threshold: |slope / slope_err| over the plateau, in (0, 1e3]")
      ->capture_default_str();
  app.add_option("--min-n-eff", opt.min_n_eff, "minimum effective samples of a steady plateau, in [1, 1e9]")
      ->capture_default_str();
  app.add_flag("--no-header", no_header, "omit the header row (to append rows to an existing runs.tsv)");
  app.add_flag("--allow-stopped", opt.allow_stopped,
               "analyse a series that shear-sim marked as stopped by a signal ('# stopped:' after its rows);\n"
               "without it such a series is refused (exit 2): it is cut short");
  app.add_option("-o,--output", out, "output file (default '-' = stdout), written atomically");

  return tools::run_tool(app, argc, argv, [&] {
    if (fs->count()) {
      if (!std::isfinite(from_strain))
        throw UsageError("--from-strain must be a finite strain, got " + io::format_number(from_strain));
      opt.from_strain = from_strain;
    }
    if (ts->count()) {
      if (!(std::isfinite(to_strain) && to_strain > 0))
        throw UsageError("--to-strain must be a finite strain > 0, got " + io::format_number(to_strain));
      if (fs->count() && !(to_strain > from_strain))
        throw UsageError("--to-strain " + io::format_number(to_strain) + " must be larger than --from-strain " +
                         io::format_number(from_strain));
      opt.to_strain = to_strain;
    }
    if (!(opt.drift_z > 0 && opt.drift_z <= 1e3))
      throw UsageError("--drift-z = " + io::format_number(opt.drift_z) + " is outside (0, 1e3]");
    if (!(opt.min_n_eff >= 1 && opt.min_n_eff <= 1e9))
      throw UsageError("--min-n-eff = " + io::format_number(opt.min_n_eff) + " is outside [1, 1e9]");
    opt.primary.clear();
    {
      std::stringstream ss(primary);
      std::string item;
      while (std::getline(ss, item, ','))
        if (!item.empty()) opt.primary.push_back(item);
      if (opt.primary.empty()) throw UsageError("--primary needs at least one quantity name");
    }
    int stdin_count = 0;
    for (const auto& in : inputs) stdin_count += in == "-";
    if (stdin_count > 1) throw UsageError("'-' (stdin) may be given only once");

    std::vector<series::SteadyRow> rows;
    for (const auto& in : inputs) {
      rows.push_back(series::extract_steady(io::read_run(in, opt.primary), opt));
      for (const auto& w : rows.back().warnings)
        std::cerr << "steady-extract: warning: " << rows.back().run << ": " << w << "\n";
    }
    const auto quantities = series::quantity_order(rows);

    io::Provenance prov{"steady-extract", io::quote_command_line(argc, argv), {}};
    prov.extra.emplace_back("plateau", fs->count() ? "from strain " + io::format_number(from_strain)
                                                    : "automatic (Chodera 2016), primary " + primary);
    if (ts->count()) prov.extra.emplace_back("to_strain", io::format_number(to_strain));
    prov.extra.emplace_back("drift_z", io::format_number(opt.drift_z));
    prov.extra.emplace_back("min_n_eff", io::format_number(opt.min_n_eff));
    io::Output output(out);
    std::ostream& os = output.stream();
    io::write_provenance(os, prov);
    if (!no_header) io::write_row(os, series::steady_columns(quantities));
    for (const auto& r : rows) io::write_row(os, series::steady_cells(r, quantities));
    output.commit();
    return 0;
  });
}

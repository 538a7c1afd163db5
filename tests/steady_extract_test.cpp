// steady-extract end to end: synthetic runs (series TSV as shear-sim --tsv prints it, and run.h5
// written with the HDF5 C API) through the tool, checking every runs.tsv column against the values
// the synthetic process implies; bad input exits 2 with a message naming the problem.
#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "polyshear/io/tsv.h"
#include "steady_h5.h"
#include "steady_synth.h"
#include "support.h"

using namespace polyshear;
using namespace polyshear::test;

namespace {

constexpr double kRate = 10, kDensity = 2500, kDmean = 1e-3, kDaw = 1.2e-3, kDstrain = 0.01;
constexpr double kPhi = 0.6, kPhiSd = 0.005, kTau = 40, kSn = 100, kRho = 0.8;
constexpr std::size_t kTransientTau = 30;

struct Synth {
  std::size_t n = 1500;
  std::uint64_t seed = 1;
  double drift = 0;         // total linear drift of phi_s over the run, in units of its sd
  bool constant_phi = false;
  std::string run_id = "synth";
};

// Scalar series of a synthetic run: AR(1) fluctuations, an exponential start-up transient in
// phi_s, tau and sigma_n, mu_eff = tau / sigma_n.
std::vector<std::pair<std::string, std::vector<double>>> synth_series(const Synth& s) {
  Normal z(s.seed);
  const std::size_t n = s.n;
  Ar1 p;
  p.rho = kRho;
  p.transient_tau = kTransientTau;
  p.mu = kPhi, p.sigma = kPhiSd, p.transient = -10 * kPhiSd;
  auto phi = ar1(p, n, z);
  p.mu = kTau, p.sigma = 2, p.transient = 20;
  auto tau = ar1(p, n, z);
  p.mu = kSn, p.sigma = 3, p.transient = 15;
  auto sn = ar1(p, n, z);
  p.mu = 4.5, p.sigma = 0.05, p.transient = 0;
  auto zc = ar1(p, n, z);
  std::vector<double> t(n), strain(n), mu(n), h(n, 0.02);
  for (std::size_t i = 0; i < n; ++i) {
    strain[i] = kDstrain * static_cast<double>(i);
    t[i] = strain[i] / kRate;
    if (s.constant_phi) phi[i] = kPhi;
    phi[i] += s.drift * kPhiSd * static_cast<double>(i) / static_cast<double>(n);
    mu[i] = tau[i] / sn[i];
  }
  return {{"time", t}, {"strain", strain}, {"height", h}, {"phi_s", phi}, {"tau", tau},
          {"sigma_n", sn}, {"mu_eff", mu}, {"Z_c", zc}};
}

void attributes(H5Run& r, const std::string& run_id) {
  r.strings = {{"dist", "D2"}, {"run_id", run_id}, {"version", "0.1.0 (test)"}, {"command", "shear-sim --synthetic"}};
  r.numbers = {{"eta", 3},          {"dmin", 5e-4},   {"dmax", 2e-3},    {"mu_p", 0.3},    {"en", 0.5},
               {"kt_ratio", 2.0 / 7}, {"density", kDensity}, {"pressure", 100}, {"rate", kRate},
               {"kn", std::nan("")}, {"kappa", 1e4}, {"dt", 1e-6},   {"n_particles", 800},
               {"seed", 12345678901.0}, {"d_mean", kDmean}, {"d_aw", kDaw}, {"S_v", 1.2},
               {"delta_v", 0.5}, {"I_GVD", 0.8}, {"lx", 0.02}, {"ly", 0.01}};
}

// The series TSV exactly as COMMON.md specifies it: provenance for every root attribute, header, rows.
std::string synth_tsv(const Synth& s) {
  H5Run a;
  attributes(a, s.run_id);
  std::ostringstream os;
  os << "# tool: shear-sim\n";
  for (const auto& [k, v] : a.strings) os << "# " << k << ": " << v << "\n";
  for (const auto& [k, v] : a.numbers)  // integers (seed!) exactly, other numbers as %.10g
    os << "# " << k << ": " << (k == "seed" || k == "n_particles" ? std::to_string(static_cast<long long>(v)) : io::format_number(v)) << "\n";
  const auto series = synth_series(s);
  for (std::size_t k = 0; k < series.size(); ++k) os << (k ? "\t" : "") << series[k].first;
  os << "\n";
  for (std::size_t i = 0; i < s.n; ++i) {
    for (std::size_t k = 0; k < series.size(); ++k) os << (k ? "\t" : "") << io::format_number(series[k].second[i]);
    os << "\n";
  }
  return os.str();
}

void write_file(const std::string& path, const std::string& text) { std::ofstream(path) << text; }

void write_synth_h5(const std::string& path, const Synth& s, bool fixed_strings = false) {
  H5Run r;
  attributes(r, s.run_id);
  r.fixed_length_strings = fixed_strings;
  r.series = synth_series(s);
  write_h5_run(path, r);
}

io::Table parse(const std::string& out) {
  std::istringstream in(out);
  return io::read_tsv(in, "steady-extract output");
}

double cell(const io::Table& t, std::size_t row, const std::string& col) { return t.number(row, t.require_column(col)); }

std::string q(const std::string& s) { return "'" + s + "'"; }

// Columns the runs.tsv contract (COMMON.md) requires of every row.
const std::vector<std::string> kContract = {
    "run",   "dist",    "eta",     "dmin",     "dmax",    "mu_p",     "en",       "kt_ratio",   "density",
    "pressure", "rate", "kn",      "kappa",    "dt",      "n_particles", "seed",  "d_mean",     "d_aw",
    "S_v",   "delta_v", "I_GVD",   "lx",       "ly",      "I_ca",     "I_cw",     "eta_eff",    "eta_eff_err",
    "phi_s", "phi_s_err", "mu_eff", "mu_eff_err", "tau",  "tau_err",  "sigma_n",  "sigma_n_err", "Z_c",
    "Z_c_err", "height", "height_err", "plateau_start", "n_eff", "steady"};

void check_row(const io::Table& t, std::size_t r, std::size_t n) {
  for (const auto& c : kContract) {
    CAPTURE(c);
    CHECK(t.find_column(c) >= 0);
  }
  CHECK(t.rows[r][t.require_column("dist")] == "D2");
  CHECK(t.rows[r][t.require_column("seed")] == "12345678901");
  CHECK(cell(t, r, "eta") == 3.0);
  CHECK(std::isnan(cell(t, r, "kn")));
  CHECK(cell(t, r, "steady") == 1.0);
  // The start is past one decay time of the transient, and leaves a plateau of >= half the run.
  const double start = cell(t, r, "plateau_start");
  CHECK(start >= kDstrain * kTransientTau);
  CHECK(start <= 0.5 * kDstrain * static_cast<double>(n));
  const auto n_plateau = static_cast<std::size_t>(std::llround(n - start / kDstrain));
  const double truth = std::sqrt(ar1_var_mean(kPhiSd, kRho, n_plateau));
  // One seed: the mean within 4 true SEM (a 6e-5 false-failure chance) and its error within the
  // spread of a g estimate from ~100 effective samples (+-40%).
  CHECK(std::fabs(cell(t, r, "phi_s") - kPhi) < 4 * truth);
  CHECK(cell(t, r, "phi_s_err") == doctest::Approx(truth).epsilon(0.4));
  CHECK(cell(t, r, "n_eff") >= 20);
  CHECK(cell(t, r, "n_eff") <= static_cast<double>(n_plateau));
  // Derived quantities follow their definitions (to the %.10g of the table).
  CHECK(cell(t, r, "eta_eff") == doctest::Approx(cell(t, r, "tau") / kRate).epsilon(1e-8));
  CHECK(cell(t, r, "eta_eff_err") == doctest::Approx(cell(t, r, "tau_err") / kRate).epsilon(1e-8));
  const double sn = cell(t, r, "sigma_n");
  CHECK(cell(t, r, "I_ca") == doctest::Approx(kRate * kDmean * std::sqrt(kDensity / sn)).epsilon(1e-8));
  CHECK(cell(t, r, "I_cw") == doctest::Approx(kRate * kDaw * std::sqrt(kDensity / sn)).epsilon(1e-8));
  CHECK(cell(t, r, "I_cw") / cell(t, r, "I_ca") == doctest::Approx(kDaw / kDmean).epsilon(1e-8));
  CHECK(cell(t, r, "height_err") == 0.0);  // a constant series: zero error, no NaN
  CHECK(std::fabs(cell(t, r, "tau") - kTau) < 1.0);
  CHECK(std::fabs(cell(t, r, "sigma_n") - kSn) < 1.5);
}

}  // namespace

TEST_SUITE("cli/steady-extract") {
  TEST_CASE("--help documents the method, the inputs and the exit codes") {
    const auto r = run(tool("steady-extract") + " --help");
    CHECK(r.status == 0);
    for (const char* s : {"--from-strain", "--to-strain", "--no-header", "-o", "Chodera", "steady", "Exit status", "stdin"}) {
      CAPTURE(s);
      CHECK(r.out.find(s) != std::string::npos);
    }
  }

  TEST_CASE("series TSV on stdin: one row with every contract column") {
    TempDir d;
    Synth s;
    write_file(d.file("s.tsv"), synth_tsv(s));
    const auto r = run("cat " + q(d.file("s.tsv")) + " | " + tool("steady-extract") + " -");
    REQUIRE(r.status == 0);
    CHECK(r.err.empty());
    CHECK(r.out.rfind("# tool: steady-extract\n", 0) == 0);
    const auto t = parse(r.out);
    REQUIRE(t.rows.size() == 1);
    CHECK(t.rows[0][0] == "synth");
    check_row(t, 0, s.n);
    CHECK(t.rows[0][t.require_column("command")] == "shear-sim --synthetic");
  }

  TEST_CASE("run.h5 files and TSV together: one row each, -o, --no-header, --from-strain") {
    TempDir d;
    Synth a, b, c;
    a.run_id = "h5var", a.seed = 2;
    b.run_id = "h5fixed", b.seed = 3;
    c.run_id = "tsv", c.seed = 4;
    write_synth_h5(d.file("a.h5"), a);
    write_synth_h5(d.file("b.h5"), b, true);
    write_file(d.file("c.tsv"), synth_tsv(c));
    const std::string files = q(d.file("a.h5")) + " " + q(d.file("b.h5")) + " " + q(d.file("c.tsv"));
    const auto r = run(tool("steady-extract") + " " + files + " -o " + q(d.file("runs.tsv")));
    REQUIRE(r.status == 0);
    CHECK(r.out.empty());
    const auto t = parse(slurp(d.file("runs.tsv")));
    REQUIRE(t.rows.size() == 3);
    CHECK(t.rows[0][0] == "h5var");
    CHECK(t.rows[1][0] == "h5fixed");
    CHECK(t.rows[2][0] == "tsv");
    for (std::size_t i = 0; i < 3; ++i) {
      CAPTURE(i);
      check_row(t, i, a.n);
    }

    const auto nh = run(tool("steady-extract") + " --no-header " + q(d.file("a.h5")));
    REQUIRE(nh.status == 0);
    std::istringstream lines(nh.out);
    std::string line;
    std::vector<std::string> data;
    while (std::getline(lines, line))
      if (!line.empty() && line[0] != '#') data.push_back(line);
    REQUIRE(data.size() == 1);
    CHECK(data[0].rfind("h5var\tD2\t", 0) == 0);
    const std::string all = slurp(d.file("runs.tsv"));
    const auto at = all.find("\nh5var\t");
    REQUIRE(at != std::string::npos);
    CHECK(all.substr(at + 1, all.find('\n', at + 1) - at - 1) == data[0]);  // the same row as before

    const auto fs = run(tool("steady-extract") + " --from-strain 7.5 " + q(d.file("a.h5")));
    REQUIRE(fs.status == 0);
    const auto tf = parse(fs.out);
    CHECK(cell(tf, 0, "plateau_start") == doctest::Approx(7.5));
  }

  TEST_CASE("--to-strain: the row of the run cut at T, as if it had stopped there") {
    TempDir d;
    Synth s;  // strain 0, 0.01, ..., 14.99
    // The run, and the same run written only up to strain 6 (601 samples): what a run stopped at
    // 6 would give.
    const std::string full = synth_tsv(s);
    write_file(d.file("a.tsv"), full);
    std::string cut;
    {
      std::istringstream in(full);
      std::string line;
      std::size_t data = 0;
      while (std::getline(in, line)) {
        const bool header_or_prov = line.empty() || line[0] == '#' || line.rfind("time\t", 0) == 0;
        if (!header_or_prov && data++ > 600) continue;
        cut += line + "\n";
      }
    }
    write_file(d.file("cut.tsv"), cut);
    const auto a = run(tool("steady-extract") + " --to-strain 6 " + q(d.file("a.tsv")));
    const auto b = run(tool("steady-extract") + " " + q(d.file("cut.tsv")));
    const auto whole = run(tool("steady-extract") + " " + q(d.file("a.tsv")));
    REQUIRE(a.status == 0);
    REQUIRE(b.status == 0);
    REQUIRE(whole.status == 0);
    CHECK(a.out.find("# to_strain: 6\n") != std::string::npos);
    const auto ta = parse(a.out), tb = parse(b.out), tw = parse(whole.out);
    // Every analysed number equals the stopped run's (the cut is exact), and differs from the
    // whole run's (a cut that did nothing would pass the first check).
    for (const char* c : {"phi_s", "phi_s_err", "tau", "mu_eff", "mu_eff_err", "plateau_start", "n_eff", "steady"}) {
      CAPTURE(c);
      CHECK(cell(ta, 0, c) == cell(tb, 0, c));
    }
    CHECK(cell(ta, 0, "n_eff") < cell(tw, 0, "n_eff"));
    // Within half a sample spacing (0.005) of a row, the row is in: 5.997 cuts as 6 does (rows
    // sit on steps, a fraction of a step off the nominal strain); 5.994 leaves the strain-6 row out.
    const auto near = parse(run(tool("steady-extract") + " --to-strain 5.997 " + q(d.file("a.tsv"))).out);
    const auto below = parse(run(tool("steady-extract") + " --to-strain 5.994 " + q(d.file("a.tsv"))).out);
    CHECK(cell(near, 0, "phi_s") == cell(ta, 0, "phi_s"));
    CHECK(cell(below, 0, "phi_s") != cell(ta, 0, "phi_s"));
    CHECK(cell(ta, 0, "phi_s_err") != cell(tw, 0, "phi_s_err"));
    // A cut with too few samples, a non-positive strain, a cut before the plateau start: exit 2.
    for (const std::string bad : {"--to-strain 0.1", "--to-strain 0", "--to-strain nan", "--from-strain 5 --to-strain 4"}) {
      CAPTURE(bad);
      const auto r = run(tool("steady-extract") + " " + bad + " " + q(d.file("a.tsv")));
      CHECK(r.status == 2);
      CHECK(r.err.find("--to-strain") != std::string::npos);
    }
  }

  TEST_CASE("a drifting run is kept but marked steady = 0 with a warning") {
    TempDir d;
    Synth s;
    s.drift = 8;  // 8 sd of phi_s over the run
    write_file(d.file("drift.tsv"), synth_tsv(s));
    for (const std::string extra : {"", " --from-strain 0"}) {
      const auto r = run(tool("steady-extract") + extra + " " + q(d.file("drift.tsv")));
      CAPTURE(extra);
      REQUIRE(r.status == 0);
      CHECK(cell(parse(r.out), 0, "steady") == 0.0);
      CHECK(r.err.find("warning") != std::string::npos);
      CHECK(r.err.find("not steady") != std::string::npos);
    }
  }

  TEST_CASE("a constant quantity gets zero error") {
    TempDir d;
    Synth s;
    s.constant_phi = true;
    write_file(d.file("c.tsv"), synth_tsv(s));
    const auto r = run(tool("steady-extract") + " " + q(d.file("c.tsv")));
    REQUIRE(r.status == 0);
    const auto t = parse(r.out);
    CHECK(cell(t, 0, "phi_s") == kPhi);
    CHECK(cell(t, 0, "phi_s_err") == 0.0);
  }

  TEST_CASE("bad input exits 2 with a message naming the problem") {
    TempDir d;
    const std::string se = tool("steady-extract");
    auto fails = [&](const std::string& args, const std::string& needle) {
      const auto r = run(se + " " + args);
      CAPTURE(args);
      CAPTURE(r.err);
      CHECK(r.status == 2);
      CHECK(r.err.find("steady-extract: error:") != std::string::npos);
      CHECK(r.err.find(needle) != std::string::npos);
      CHECK(r.out.empty());
    };
    const std::string good = synth_tsv(Synth{});
    // synth_tsv has 26 provenance lines (tool, 4 strings, 21 numbers): the header is line 27 and
    // data row k (0-based) is line 28 + k.
    std::string head = good.substr(0, good.find("time\t"));
    CHECK(std::count(head.begin(), head.end(), '\n') == 26);

    write_file(d.file("nostrain.tsv"), head + "time\tphi_s\n0\t1\n1\t2\n");
    fails(q(d.file("nostrain.tsv")), "strain");

    std::string bad = good;
    const auto p = bad.find('\n', bad.find("time\t"));  // end of the header line
    const auto p2 = bad.find('\n', p + 1);              // end of data row 0 (file line 28)
    bad.insert(p2, "x");                                // its last cell becomes "4.5...x"
    write_file(d.file("text.tsv"), bad);
    fails(q(d.file("text.tsv")), "text.tsv:28");

    std::string withnan = head + "time\tstrain\tphi_s\n";
    for (int i = 0; i < 30; ++i) withnan += std::to_string(i) + "\t" + std::to_string(0.1 * i) + (i == 7 ? "\tnan\n" : "\t0.6\n");
    write_file(d.file("nan.tsv"), withnan);
    fails(q(d.file("nan.tsv")), "nan.tsv:35");

    write_file(d.file("short.tsv"), head + "time\tstrain\tphi_s\n0\t0\t1\n1\t1\t2\n2\t2\t3\n");
    fails(q(d.file("short.tsv")), "samples");

    // Samples out of time order (strain back at row 9, file line 37; a repeated time at row 12).
    std::string back = head + "time\tstrain\tphi_s\n";
    for (int i = 0; i < 30; ++i) back += std::to_string(i) + "\t" + std::to_string(i == 9 ? -5.0 : 0.1 * i) + "\t0.6\n";
    write_file(d.file("back.tsv"), back);
    fails(q(d.file("back.tsv")), "back.tsv:37: strain");
    std::string again = head + "time\tstrain\tphi_s\n";
    for (int i = 0; i < 30; ++i) again += std::to_string(i == 12 ? 11 : i) + "\t" + std::to_string(0.1 * i) + "\t0.6\n";
    write_file(d.file("again.tsv"), again);
    fails(q(d.file("again.tsv")), "again.tsv:40: time");

    // A series that shear-sim marked as stopped by a signal: refused, unless --allow-stopped.
    write_file(d.file("stopped.tsv"), good + "# stopped: signal 15 at step 9000, strain 9; the series is cut short\n");
    fails(q(d.file("stopped.tsv")), "stopped before its end (signal 15 at step 9000");
    CHECK(run(se + " --allow-stopped " + q(d.file("stopped.tsv"))).status == 0);

    H5Run notrun;
    notrun.no_series = true;
    write_h5_run(d.file("notrun.h5"), notrun);
    fails(q(d.file("notrun.h5")), "not a run");

    H5Run nan_h5;
    attributes(nan_h5, "x");
    nan_h5.series = synth_series(Synth{});
    nan_h5.series[3].second[11] = std::nan("");
    write_h5_run(d.file("nan.h5"), nan_h5);
    fails(q(d.file("nan.h5")), "phi_s[11]");

    fails(q(d.file("absent.tsv")), "cannot open");
    fails(q(d.path), "directory");
    write_file(d.file("binary.dat"), std::string("\x7f" "ELF\0\0\x01 junk", 12));
    fails(q(d.file("binary.dat")), "binary");
    write_file(d.file("ok.tsv"), good);
    fails("--from-strain 100 " + q(d.file("ok.tsv")), "--from-strain");
    fails("--drift-z -1 " + q(d.file("ok.tsv")), "--drift-z");
    fails("--bogus " + q(d.file("ok.tsv")), "bogus");
    fails("", "inputs");
    fails("- -", "stdin");
  }

  TEST_CASE("end to end: shear-sim --tsv | steady-extract - (needs build/bin/shear-sim)") {
    const std::string sim = tool("shear-sim");
    if (!std::ifstream(sim)) {
      MESSAGE("SKIPPED: " << sim << " is absent on this branch; enable after merging shear-sim");
      return;
    }
    // A tiny run; adjust the flags to shear-sim's final interface when integrating.
    const std::string cmd = tool("gsd-gen") + " --dist mono --diameter 1e-3 -n 200 | " + sim +
                            " --diameters - --pressure 1000 --rate 10 --strain 1 --output-every 0.02"
                            " --quiet --tsv | " + tool("steady-extract") + " -";
    const auto r = run(cmd);
    CAPTURE(r.err);
    REQUIRE(r.status == 0);
    const auto t = parse(r.out);
    REQUIRE(t.rows.size() == 1);
    for (const auto& c : kContract) {
      CAPTURE(c);
      CHECK(t.find_column(c) >= 0);
    }
    CHECK(cell(t, 0, "phi_s") > 0);
    CHECK(cell(t, 0, "phi_s") < 0.75);
  }
}

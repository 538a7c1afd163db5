// fit-phic command line: outputs and contracts on synthetic tables, and every bad-input case of
// issue 6 (exit 2 naming the group or column; exit 1 with the solver's reason).
#include <doctest/doctest.h>

#include <cmath>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "fit_synth.h"
#include "polyshear/io/tsv.h"
#include "support.h"

using namespace polyshear;

namespace {

struct Tsv {
  std::vector<std::string> head;   // comment lines
  std::vector<std::string> cols;
  std::vector<std::vector<std::string>> rows;
};

Tsv parse(const std::string& text) {
  std::istringstream in(text);
  io::Table t = io::read_tsv(in, "t");
  Tsv r;
  r.cols = t.columns;
  r.rows = t.rows;
  return r;
}

std::string render(const Tsv& t) {
  std::ostringstream os;
  io::write_row(os, t.cols);
  for (const auto& r : t.rows) io::write_row(os, r);
  return os.str();
}

std::size_t col(const Tsv& t, const std::string& name) {
  for (std::size_t i = 0; i < t.cols.size(); ++i)
    if (t.cols[i] == name) return i;
  FAIL("no column " << name);
  return 0;
}

void drop_column(Tsv& t, const std::string& name) {
  const std::size_t c = col(t, name);
  t.cols.erase(t.cols.begin() + static_cast<long>(c));
  for (auto& r : t.rows) r.erase(r.begin() + static_cast<long>(c));
}

Tsv synth(std::uint64_t seed = 3) {
  test::SynthTruth tr;
  test::SynthNoise n;
  return parse(test::synth_table(tr, n, seed));
}

std::string write(const test::TempDir& d, const std::string& name, const std::string& text) {
  const std::string p = d.file(name);
  std::ofstream(p) << text;
  return p;
}

// constants.tsv text -> map "name|group" -> row fields
std::map<std::string, std::vector<std::string>> constants_of(const std::string& text) {
  std::istringstream in(text);
  io::Table t = io::read_tsv(in, "constants");
  REQUIRE(t.columns == std::vector<std::string>{"name", "value", "err", "ci_low", "ci_high", "n", "group", "fixed"});
  std::map<std::string, std::vector<std::string>> m;
  for (const auto& r : t.rows) m[r[0] + "|" + r[6]] = r;
  return m;
}

double num(const std::vector<std::string>& row, std::size_t i) { return std::stod(row[i]); }

// The text without its "# command:" line (which differs between invocations).
std::string without_command(const std::string& text) {
  std::istringstream in(text);
  std::string line, out;
  while (std::getline(in, line))
    if (line.rfind("# command:", 0) != 0) out += line + "\n";
  return out;
}

const std::string kFit = test::tool("fit-phic");

}  // namespace

TEST_SUITE("cli/fit-phic") {
  TEST_CASE("constants.tsv: every required name, I_cw collapses better than I_ca, same seed same bytes") {
    test::TempDir d;
    const std::string in = write(d, "runs.tsv", render(synth()));
    const auto r = test::run(kFit + " " + in + " --bootstrap 200 --seed 5 -o " + d.file("c.tsv") +
                             " --curves " + d.file("curves"));
    REQUIRE(r.status == 0);
    const std::string text = test::slurp(d.file("c.tsv"));
    CHECK(text.rfind("# tool: fit-phic\n", 0) == 0);
    const auto c = constants_of(text);
    for (const char* name : {"alpha_phi", "mu_1_Icw", "mu_2_Icw", "I_0_Icw", "mu_1_Ica", "mu_2_Ica", "I_0_Ica",
                             "collapse_I_cw", "collapse_I_ca", "dac_slope", "dac_intercept", "dac_r2", "nu_T",
                             "beta", "I_g0"}) {
      CAPTURE(name);
      CHECK(c.count(std::string(name) + "|") == 1);
    }
    CHECK(c.count("phi_c0|0.1") == 1);
    CHECK(c.count("phi_c0|0.3") == 1);
    CHECK(c.count("phi_c|dist=D3,eta=1,dmin=0.01,dmax=0.1,mu_p=0.3") == 1);
    // Every interval brackets its value and n counts the rows of the fit.
    for (const auto& [k, row] : c) {
      CAPTURE(k);
      CHECK(num(row, 3) <= num(row, 1));
      CHECK(num(row, 1) <= num(row, 4));
      CHECK(num(row, 2) >= 0);
    }
    CHECK(num(c.at("alpha_phi|"), 5) == 64);
    CHECK(num(c.at("phi_c|dist=D3,eta=1,dmin=0.01,dmax=0.1,mu_p=0.3"), 5) == 8);
    // The synthetic mu(I) is exact in I_cw: its reduced chi^2 is ~1, I_ca's far above.
    CHECK(num(c.at("collapse_I_cw|"), 1) < 2.0);
    CHECK(num(c.at("collapse_I_ca|"), 1) > 5.0);
    CHECK(num(c.at("I_g0|"), 2) == 0);  // fixed by default
    // Curves.
    for (const char* f : {"groups.tsv", "points.tsv", "eta_phi.tsv", "phi_ratio.tsv", "mu_I.tsv", "dac_daw.tsv",
                          "T_g.tsv", "phic_IGVD.tsv", "covariance_check.tsv"}) {
      CAPTURE(f);
      std::ifstream s(d.file("curves/") + f);
      CHECK(s.good());
    }
    std::istringstream g(test::slurp(d.file("curves/groups.tsv")));
    CHECK(io::read_tsv(g, "groups").rows.size() == 8);
    // Reproducible: the same seed gives the same bytes, another seed other bootstrap errors.
    const auto r2 = test::run(kFit + " " + in + " --bootstrap 200 --seed 5");
    REQUIRE(r2.status == 0);
    CHECK(without_command(r2.out) == without_command(text));
    const auto r3 = test::run(kFit + " - --bootstrap 200 --seed 6 < " + in);
    REQUIRE(r3.status == 0);
    const auto c3 = constants_of(r3.out);
    CHECK(num(c3.at("alpha_phi|"), 1) == num(c.at("alpha_phi|"), 1));
    CHECK(num(c3.at("alpha_phi|"), 2) != num(c.at("alpha_phi|"), 2));
  }

  TEST_CASE("free exponent and free I_g0 are reported with uncertainties") {
    test::TempDir d;
    const std::string in = write(d, "runs.tsv", render(synth()));
    const auto r = test::run(kFit + " " + in + " --bootstrap 100 --free-exponent --free-ig0");
    REQUIRE(r.status == 0);
    const auto c = constants_of(r.out);
    const auto& n = c.at("n_eta|dist=D3,eta=1,dmin=0.01,dmax=0.1,mu_p=0.3");
    CHECK(num(n, 2) > 0);
    CHECK(std::fabs(num(n, 1) - 1.3) < 5 * num(n, 2));
    CHECK(num(c.at("I_g0|"), 2) > 0);
    const auto& g = c.at("n_eta|");  // the table's one exponent (weighted mean of the groups')
    CHECK(std::fabs(num(g, 1) - 1.3) < 5 * num(g, 2));
    CHECK(num(g, 2) < num(n, 2));
  }

  TEST_CASE("steady = 0 rows are left out and counted") {
    test::TempDir d;
    Tsv t = synth();
    const std::size_t s = col(t, "steady");
    t.rows[0][s] = "0";
    t.rows[9][s] = "0";
    const auto r = test::run(kFit + " " + write(d, "runs.tsv", render(t)) + " --bootstrap 0");
    REQUIRE(r.status == 0);
    CHECK(r.err.find("warning: 2 rows with steady = 0 left out") != std::string::npos);
    CHECK(num(constants_of(r.out).at("alpha_phi|"), 5) == 62);
    // No steady run at all: nothing to fit.
    for (auto& row : t.rows) row[s] = "0";
    const auto none = test::run(kFit + " " + write(d, "none.tsv", render(t)) + " --bootstrap 0");
    CHECK(none.status == 2);
    CHECK(none.err.find("no steady runs to fit (64 rows with steady = 0, 64 rows in all)") != std::string::npos);
  }

  TEST_CASE("optional columns absent: fits 4 and 5 are skipped with a note") {
    test::TempDir d;
    Tsv t = synth();
    for (const char* c : {"d_ac", "d_ac_err", "T_g", "T_g_err"}) drop_column(t, c);
    const auto r = test::run(kFit + " " + write(d, "runs.tsv", render(t)) + " --bootstrap 0");
    REQUIRE(r.status == 0);
    CHECK(r.err.find("no d_ac column") != std::string::npos);
    CHECK(r.err.find("no T_g or rate column") != std::string::npos);
    const auto c = constants_of(r.out);
    CHECK(c.count("dac_slope|") == 0);
    CHECK(c.count("nu_T|") == 0);
    CHECK(c.count("beta|") == 1);
    // One group without d_ac (all nan): that group is left out of fit 4 only.
    Tsv u = synth();
    const std::size_t dac = col(u, "d_ac");
    for (std::size_t i = 0; i < 8; ++i) u.rows[i][dac] = "nan";
    const auto r2 = test::run(kFit + " " + write(d, "runs2.tsv", render(u)) + " --bootstrap 0");
    REQUIRE(r2.status == 0);
    CHECK(r2.err.find("has no d_ac: left out of the d_ac fit") != std::string::npos);
    CHECK(num(constants_of(r2.out).at("dac_slope|"), 5) == 56);
  }

  TEST_CASE("bad input: missing column -> exit 2 naming it") {
    test::TempDir d;
    Tsv t = synth();
    drop_column(t, "mu_eff_err");
    const auto r = test::run(kFit + " " + write(d, "runs.tsv", render(t)));
    CHECK(r.status == 2);
    CHECK(r.err.find("fit-phic: error:") != std::string::npos);
    CHECK(r.err.find("missing column(s) 'mu_eff_err'") != std::string::npos);
  }

  TEST_CASE("bad input: too few runs in a group -> exit 2 naming the group") {
    test::TempDir d;
    Tsv t = synth();
    // Keep only 2 runs of the first group.
    t.rows.erase(t.rows.begin() + 2, t.rows.begin() + 8);
    const auto r = test::run(kFit + " " + write(d, "runs.tsv", render(t)));
    CHECK(r.status == 2);
    CHECK(r.err.find("group 'dist=D3,eta=0.5,dmin=0.01,dmax=0.1,mu_p=0.1'") != std::string::npos);
    CHECK(r.err.find("too few runs (2; at least 3 needed)") != std::string::npos);
    // --skip-small-groups leaves that group out (with a note) and fits the others.
    const auto s = test::run(kFit + " --bootstrap 20 --skip-small-groups " + d.file("runs.tsv"));
    CHECK(s.status == 0);
    CHECK(s.err.find("note: group 'dist=D3,eta=0.5,dmin=0.01,dmax=0.1,mu_p=0.1' left out: 2 steady run(s)") !=
          std::string::npos);
    CHECK(s.out.find("dist=D3,eta=0.5,dmin=0.01,dmax=0.1,mu_p=0.1") == std::string::npos);
    CHECK(s.out.find("alpha_phi\t") != std::string::npos);
  }

  TEST_CASE("bad input: too few groups for the phi_c(I_GVD) fit -> exit 2 saying so") {
    test::TempDir d;
    Tsv t = synth();
    t.rows.resize(24);  // 3 groups, all mu_p = 0.1: beta + phi_c0 + I_g0 free = 3 parameters
    auto r = test::run(kFit + " " + write(d, "runs.tsv", render(t)) + " --bootstrap 0 --free-ig0");
    CHECK(r.status == 2);
    CHECK(r.err.find("the phi_c(I_GVD) fit (6) needs at least 4 groups") != std::string::npos);
    CHECK(r.err.find("the table has 3 groups") != std::string::npos);
    r = test::run(kFit + " " + write(d, "runs.tsv", render(t)) + " --bootstrap 0");
    CHECK(r.status == 0);  // I_g0 fixed: 2 parameters, 3 groups suffice
  }

  TEST_CASE("one GSD: the d_ac-d_aw line (4) is skipped with a note, not a degenerate fit") {
    test::TempDir d;
    Tsv t = synth();
    t.rows.resize(8);  // one group: every run has the same d_aw
    const auto r = test::run(kFit + " " + write(d, "runs.tsv", render(t)) + " --bootstrap 0 --skip-small-groups");
    CAPTURE(r.err);
    REQUIRE(r.status == 0);
    CHECK(r.err.find("the d_ac-d_aw fit (4) is skipped") != std::string::npos);
    CHECK(r.err.find("runs of one d_aw") != std::string::npos);
    CHECK(r.out.find("\nphi_c\t") != std::string::npos);
    CHECK(r.out.find("\ndac_intercept\t") == std::string::npos);
    // two groups fit it again
    Tsv t2 = synth();
    t2.rows.resize(16);
    const auto r2 = test::run(kFit + " " + write(d, "runs2.tsv", render(t2)) + " --bootstrap 0 --skip-small-groups");
    REQUIRE(r2.status == 0);
    CHECK(r2.out.find("\ndac_intercept\t") != std::string::npos);
  }

  TEST_CASE("--skip-small-groups: too few groups for fit 6 skip it with a warning, the rest is written") {
    test::TempDir d;
    Tsv t = synth();
    t.rows.resize(24);  // 3 groups, one mu_p: 3 free parameters with --free-ig0 need 4 groups
    const auto in = write(d, "runs.tsv", render(t));
    const auto r = test::run(kFit + " " + in + " --bootstrap 20 --free-ig0 --skip-small-groups --curves " +
                             d.file("curves"));
    REQUIRE(r.status == 0);
    CHECK(r.err.find("warning: fit 6 (phi_c against I_GVD) skipped") != std::string::npos);
    CHECK(r.err.find("needs at least 4 groups") != std::string::npos);
    for (const char* name : {"\nalpha_phi\t", "\nmu_1_Icw\t", "\ncollapse_I_cw\t", "\nphi_c\t"})
      CHECK_MESSAGE(r.out.find(name) != std::string::npos, name);
    for (const char* name : {"\nbeta\t", "\nphi_c0\t", "\nI_g0\t", "\nrms_phic_IGVD\t"})
      CHECK_MESSAGE(r.out.find(name) == std::string::npos, name);
    CHECK(std::ifstream(d.file("curves/mu_I.tsv")).good());
    CHECK_FALSE(std::ifstream(d.file("curves/phic_IGVD.tsv")).good());
    // The same table with 4 groups fits fit 6 again (the skip is only for too few groups).
    Tsv t4 = synth();
    t4.rows.resize(32);
    const auto r4 = test::run(kFit + " " + write(d, "runs4.tsv", render(t4)) +
                              " --bootstrap 20 --free-ig0 --skip-small-groups");
    CHECK(r4.status == 0);
    CHECK(r4.out.find("\nbeta\t") != std::string::npos);
    CHECK(r4.err.find("skipped") == std::string::npos);
  }

  TEST_CASE("bad input: eta_eff not increasing with phi_s -> exit 2 naming the group") {
    test::TempDir d;
    Tsv t = synth();
    const std::size_t e = col(t, "eta_eff");
    // Second group: eta_eff in reverse order.
    for (std::size_t i = 0; i < 4; ++i) std::swap(t.rows[8 + i][e], t.rows[15 - i][e]);
    const auto r = test::run(kFit + " " + write(d, "runs.tsv", render(t)));
    CHECK(r.status == 2);
    CHECK(r.err.find("group 'dist=D3,eta=1,dmin=0.01,dmax=0.1,mu_p=0.1': eta_eff does not increase with phi_s") !=
          std::string::npos);
  }

  TEST_CASE("bad input: non-finite or out-of-range values -> exit 2 naming line and column") {
    test::TempDir d;
    struct Case {
      const char* column;
      const char* value;
      const char* message;
    };
    for (const Case& k : {Case{"phi_s", "nan", "column 'phi_s' is nan"}, Case{"eta_eff", "inf", "column 'eta_eff' is inf"},
                          Case{"mu_eff", "abc", "column 'mu_eff': 'abc' is not a number"},
                          Case{"phi_s_err", "0", "column 'phi_s_err' = 0 must be > 0"},
                          Case{"phi_s", "1.2", "column 'phi_s' = 1.2 must be in (0, 1)"}}) {
      CAPTURE(k.column);
      CAPTURE(k.value);
      Tsv t = synth();
      t.rows[4][col(t, k.column)] = k.value;
      const auto r = test::run(kFit + " " + write(d, "runs.tsv", render(t)));
      CHECK(r.status == 2);
      CHECK(r.err.find("runs.tsv:6:") != std::string::npos);  // header is line 1
      CHECK(r.err.find(k.message) != std::string::npos);
    }
    // d_ac given on some rows of a group only.
    Tsv t = synth();
    t.rows[3][col(t, "d_ac")] = "nan";
    const auto r = test::run(kFit + " " + write(d, "runs.tsv", render(t)));
    CHECK(r.status == 2);
    CHECK(r.err.find("column 'd_ac' is missing (nan) here but given on 7 other rows") != std::string::npos);
  }

  TEST_CASE("a fit that does not converge -> exit 1 with the solver's reason") {
    test::TempDir d;
    const auto r = test::run(kFit + " " + write(d, "runs.tsv", render(synth())) + " --max-iter 1");
    CHECK(r.status == 1);
    CHECK(r.err.find("did not converge") != std::string::npos);
    CHECK(r.err.find("exceeded max number of iterations") != std::string::npos);
  }

  TEST_CASE("bad flags -> exit 2 naming the flag and range") {
    test::TempDir d;
    const std::string in = write(d, "runs.tsv", render(synth()));
    auto r = test::run(kFit + " " + in + " --bootstrap 5");
    CHECK(r.status == 2);
    CHECK(r.err.find("--bootstrap = 5 is outside the valid range: 0 or [10, 1e6]") != std::string::npos);
    r = test::run(kFit + " " + in + " --exponent -1");
    CHECK(r.status == 2);
    CHECK(r.err.find("--exponent") != std::string::npos);
    r = test::run(kFit + " " + in + " --ig0 0");
    CHECK(r.status == 2);
    CHECK(r.err.find("--ig0") != std::string::npos);
    r = test::run(kFit + " " + d.file("absent.tsv"));
    CHECK(r.status == 2);
    CHECK(r.err.find("cannot open") != std::string::npos);
  }

  TEST_CASE("RCP mode: phi_c0 alone from I_GVD phi_rcp") {
    test::TempDir d;
    std::ostringstream os;
    os << "I_GVD\tphi_rcp\n";
    for (double I : {0.05, 0.1, 0.2, 0.4, 0.8, 1.6, 3.2, 6.4})
      os << io::format_number(I) << '\t' << io::format_number(fit::phic_model(0.645, 0.087, 4.5, I)) << '\n';
    const std::string in = write(d, "rcp.tsv", os.str());
    const auto r = test::run(kFit + " --rcp " + in + " --bootstrap 100 --curves " + d.file("c"));
    REQUIRE(r.status == 0);
    const auto c = constants_of(r.out);
    CHECK(num(c.at("phi_c0|rcp"), 1) == doctest::Approx(0.645).epsilon(1e-6));
    CHECK(num(c.at("beta|rcp"), 1) == doctest::Approx(0.087));
    std::ifstream f(d.file("c/rcp_IGVD.tsv"));
    CHECK(f.good());
    const auto bad = test::run(kFit + " --rcp " + write(d, "bad.tsv", "I_GVD\tphi\n1\t0.6\n"));
    CHECK(bad.status == 2);
    CHECK(bad.err.find("missing column 'phi_rcp'") != std::string::npos);
    const auto both = test::run(kFit + " --rcp " + in + " " + in);
    CHECK(both.status == 2);
  }

  TEST_CASE("a fit inconsistent with the rows' errors: scaled by default, kept with --no-scale-errors") {
    test::TempDir d;
    std::ostringstream os;
    os << "I_GVD\tphi_rcp\tphi_rcp_err\n";
    for (double I : {0.05, 0.1, 0.2, 0.4, 0.8, 1.6, 3.2, 6.4})  // beta 0.2, fitted with 0.087
      os << io::format_number(I) << '\t' << io::format_number(fit::phic_model(0.645, 0.2, 4.5, I)) << "\t1e-5\n";
    const std::string in = write(d, "rcp.tsv", os.str());
    const auto r = test::run(kFit + " --rcp " + in + " --bootstrap 100");
    REQUIRE(r.status == 0);
    CHECK(r.err.find("phi_c0 [rcp]: its fit is inconsistent with the rows' errors") != std::string::npos);
    const auto k = test::run(kFit + " --rcp " + in + " --bootstrap 100 --no-scale-errors");
    REQUIRE(k.status == 0);
    CHECK(k.err.find("inconsistent") == std::string::npos);
    CHECK(num(constants_of(r.out).at("phi_c0|rcp"), 2) > 10 * num(constants_of(k.out).at("phi_c0|rcp"), 2));
  }
}

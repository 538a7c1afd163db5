// paper-check: verdicts against the paper and regression against a stored reference.
#include <doctest/doctest.h>

#include <sstream>

#include "polyshear/checks/paper_check.h"
#include "polyshear/core/errors.h"
#include "support.h"

using namespace polyshear;

namespace {
io::Table table(const std::string& text) {
  std::istringstream in(text);
  return io::read_tsv(in, "test");
}
const char* kConstants =
    "name\tvalue\terr\tci_low\tci_high\tn\tgroup\n"
    "alpha_phi\t0.30\t0.01\t0.28\t0.32\t40\t\n"     // paper 0.32 on the edge of the CI: agrees
    "beta\t0.120\t0.010\t0.100\t0.140\t12\t\n"      // paper 0.087: 3.3 sigma away
    "collapse_I_cw\t0.02\t0.005\t0.01\t0.03\t40\t\n"
    "collapse_I_ca\t0.08\t0.01\t0.06\t0.10\t40\t\n"
    "dac_r2\t0.97\t0.01\t0.95\t0.99\t9\t\n"
    "I_g0\t4.5\t0\t4.5\t4.5\t12\t\n";  // held fixed in the fit
const char* kExpected =
    "name\tgroup\tpaper\tkind\tsource\n"
    "alpha_phi\t\t0.32\tvalue\tl92\n"
    "beta\t\t0.087\tvalue\tl135\n"
    "nu_T\t\t0.6\tvalue\tl120\n"
    "dac_r2\t\t0.95\tat_least\tl101\n"
    "collapse_I_cw\t\tcollapse_I_ca\tless_than\tl92\n"
    "I_g0\t\t4.5\tvalue\tl135\n";
}  // namespace

TEST_SUITE("unit/paper-check") {
  TEST_CASE("constants that are not results are refused: non-finite, err < 0, an empty interval, twice") {
    const std::string head = "name\tvalue\terr\tci_low\tci_high\tn\tgroup\n";
    const std::pair<const char*, const char*> bad[] = {
        {"alpha_phi\tnan\t0.01\t0.28\t0.32\t40\t\n", "'value' = nan"},  // would "agree": 0.32 in [0.28, 0.32]
        {"alpha_phi\t0.30\tinf\t0.28\t0.32\t40\t\n", "'err'"},
        {"alpha_phi\t0.30\t-1\t0.28\t0.32\t40\t\n", "negative"},
        {"alpha_phi\t0.30\t0.01\t0.32\t0.28\t40\t\n", "ci_low"},
        {"alpha_phi\t0.30\t0.01\t-nan\t0.32\t40\t\n", "'ci_low'"},
        {"alpha_phi\t0.30\t0.01\t0.28\t0.32\t-2\t\n", "'n'"},
        {"alpha_phi\t0.30\t0.01\t0.28\t0.32\t40\t\nalpha_phi\t0.31\t0.01\t0.29\t0.33\t40\t\n", "twice"},
    };
    for (const auto& [rows, what] : bad) {
      CAPTURE(rows);
      bool threw = false;
      try {
        checks::read_constants(table(head + rows));
      } catch (const UsageError& e) {
        threw = true;
        const std::string m = e.what();
        CHECK(m.find("test:") == 0);  // source:line first
        CHECK(m.find(what) != std::string::npos);
      }
      CHECK(threw);
    }
    // the same name in two groups is two constants
    CHECK(checks::read_constants(table(head + "phi_c\t0.6\t0.01\t0.58\t0.62\t4\tD1\n"
                                               "phi_c\t0.62\t0.01\t0.6\t0.64\t4\tD2\n")).size() == 2);
  }

  TEST_CASE("verdicts: inside the CI agrees, outside reports sigma, missing is said") {
    const auto c = checks::read_constants(table(kConstants));
    const auto v = checks::compare_with_paper(table(kExpected), c);
    REQUIRE(v.size() == 6);
    CHECK(v[0].ok);
    CHECK(v[0].verdict == "agrees (within 95% CI)");
    CHECK_FALSE(v[1].ok);
    CHECK(v[1].verdict == "differs by 3.3 sigma");
    CHECK(v[2].missing);
    CHECK_FALSE(v[2].ok);
    CHECK(v[3].ok);
    CHECK(v[4].ok);
    CHECK(v[4].verdict.find("5.4 sigma") != std::string::npos);  // (0.08-0.02)/hypot(0.005,0.01)
    CHECK_FALSE(v[5].ok);  // equal to the paper, but fixed: not a test
    CHECK(v[5].verdict == "fixed in the fit (an input, not tested)");
  }

  TEST_CASE("verdicts: the fixed column says which constants were held fixed, whatever their error") {
    // A computed constant can have err = 0 and an empty interval (e.g. every bootstrap sample
    // gave the same value); with the column it is tested as any other, and only fixed = 1 is an
    // input. Without the column (files written before it), err = 0 with an empty interval is.
    const std::string head = "name\tvalue\terr\tci_low\tci_high\tn\tgroup\tfixed\n";
    const auto c = checks::read_constants(table(head + "I_g0\t4.5\t0\t4.5\t4.5\t12\t\t1\n"
                                                       "beta\t0.087\t0\t0.087\t0.087\t12\t\t0\n"));
    REQUIRE(c.size() == 2);
    CHECK(c[0].held_fixed());
    CHECK_FALSE(c[1].held_fixed());
    const auto v = checks::compare_with_paper(table(kExpected), c);
    REQUIRE(v.size() == 6);
    CHECK(v[1].name == "beta");
    CHECK(v[1].ok);
    CHECK(v[1].verdict == "agrees (within 95% CI)");
    CHECK(v[5].verdict == "fixed in the fit (an input, not tested)");
    const auto old = checks::read_constants(table(kConstants));
    CHECK(old[5].fixed == -1);
    CHECK(old[5].held_fixed());
    CHECK_FALSE(old[0].held_fixed());
    CHECK_THROWS_WITH_AS(checks::read_constants(table(head + "beta\t0.1\t0.01\t0.08\t0.12\t12\t\tyes\n")),
                         doctest::Contains("column 'fixed' = yes is not 0 or 1"), UsageError);
  }

  TEST_CASE("regression: a constant moved beyond n sigma fails, noise within passes") {
    const auto ref = checks::read_constants(table(kConstants));
    auto now = ref;
    now[0].value += 2.0 * 0.01;  // 2 of err but sqrt(2) err combined: 1.4 sigma
    auto r = checks::compare_with_reference(ref, now, 3.0);
    for (const auto& v : r) CHECK(v.ok);
    now[1].value += 0.05;  // 0.05 / (0.01 sqrt 2) = 3.5 sigma
    now.pop_back();        // I_g0 missing
    r = checks::compare_with_reference(ref, now, 3.0);
    CHECK_FALSE(r[1].ok);
    CHECK(r[1].verdict.rfind("MOVED", 0) == 0);
    CHECK_FALSE(r[5].ok);
    CHECK(r[5].missing);
  }
}

TEST_SUITE("cli/paper-check") {
  TEST_CASE("the tool prints the table and exits 1 only when a constant moved") {
    test::TempDir t;
    const auto c = t.file("c.tsv"), e = t.file("e.tsv"), ref = t.file("ref.tsv");
    {
      std::ofstream(c) << kConstants;
      std::ofstream(e) << kExpected;
      std::string moved = kConstants;
      moved.replace(moved.find("0.120"), 5, "0.200");
      std::ofstream(ref) << moved;
    }
    auto r = test::run(test::tool("paper-check") + " --expected " + e + " " + c + " --markdown");
    CHECK(r.status == 0);
    CHECK(r.out.find("| beta |  | 0.087 | 0.12 ± 0.01 | differs by 3.3 sigma |") != std::string::npos);
    r = test::run(test::tool("paper-check") + " --expected " + e + " " + c + " --reference " + ref);
    CHECK(r.status == 1);
    CHECK(r.err.find("1 constant(s) moved") != std::string::npos);
    r = test::run(test::tool("paper-check") + " --expected " + e + " " + t.file("none.tsv"));
    CHECK(r.status == 2);
    CHECK(r.err.find("cannot open") != std::string::npos);
    r = test::run(test::tool("paper-check") + " --expected " + e + " " + c + " --nsigma 0");
    CHECK(r.status == 2);
    // The default --expected from a directory without paper_checks/: the source tree's copy.
    {
      std::ofstream(t.file("real.tsv")) << "name\tvalue\terr\tci_low\tci_high\tn\tgroup\nalpha_phi\t0.32\t0.01\t0.30\t0.34\t40\t\n";
    }
    r = test::run("cd " + t.path + " && " + test::tool("paper-check") + " real.tsv");
    CHECK(r.status == 0);
    CHECK(r.out.find("alpha_phi") != std::string::npos);
    CHECK(r.out.find("agrees") != std::string::npos);
    // and a NaN constant: exit 2 naming the file and line
    {
      std::ofstream(t.file("nan.tsv")) << "name\tvalue\terr\tci_low\tci_high\tn\tgroup\nalpha_phi\tnan\t0.004\t0.30\t0.34\t40\t\n";
    }
    r = test::run(test::tool("paper-check") + " --expected " + e + " " + t.file("nan.tsv"));
    CHECK(r.status == 2);
    CHECK(r.err.find("nan.tsv:2: column 'value'") != std::string::npos);
  }
}

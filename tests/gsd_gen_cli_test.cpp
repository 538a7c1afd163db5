// gsd-gen from the command line: byte-identical output for a seed, bad input -> exit 2 with a
// message naming the flag, and the committed GSD table matching the generator.
#include <doctest/doctest.h>

#include <algorithm>

#include <cmath>
#include <sstream>

#include "polyshear/io/tsv.h"
#include "support.h"

using polyshear::test::run;
using polyshear::test::tool;

namespace {
const std::string kD3 = " --dist D3 --eta 2 --dmin 0.01 --dmax 0.1";

polyshear::io::Table parse(const std::string& text) {
  std::istringstream in(text);
  return polyshear::io::read_tsv(in, "gsd-gen output");
}
}  // namespace

TEST_SUITE("cli/gsd-gen") {
  TEST_CASE("the same seed gives byte-identical output, different seeds differ") {
    const auto a = run(tool("gsd-gen") + kD3 + " -n 2000 --seed 5");
    const auto b = run(tool("gsd-gen") + kD3 + " -n 2000 --seed 5");
    const auto c = run(tool("gsd-gen") + kD3 + " -n 2000 --seed 6");
    REQUIRE(a.status == 0);
    CHECK(a.out == b.out);
    CHECK(a.out != c.out);
    const auto t = parse(a.out);
    CHECK(t.columns == std::vector<std::string>{"d"});
    CHECK(t.rows.size() == 2000);
    CHECK(t.meta_value("seed") == "5");
    CHECK(t.meta_value("tool") == "gsd-gen");
    for (double d : t.numeric_column("d")) {
      CHECK(d >= 0.01);
      CHECK(d <= 0.1);
    }
  }

  TEST_CASE("-o writes the file atomically and --solid-volume fills the volume") {
    polyshear::test::TempDir tmp;
    const std::string f = tmp.file("d.tsv");
    const double V = 0.05;
    const auto r = run(tool("gsd-gen") + kD3 + " --solid-volume 0.05 --seed 2 -o " + f);
    REQUIRE(r.status == 0);
    CHECK(r.out.empty());
    CHECK(polyshear::test::slurp(f + ".tmp").empty());
    const auto t = parse(polyshear::test::slurp(f));
    double v = 0, last = 0;
    for (double d : t.numeric_column("d")) v += last = M_PI / 6 * d * d * d;
    CHECK(v >= V);
    CHECK(v - last < V);
  }

  TEST_CASE("--stats of a large sample is close to --stats --exact") {
    const auto s = parse(run(tool("gsd-gen") + kD3 + " -n 200000 --stats").out);
    const auto e = parse(run(tool("gsd-gen") + kD3 + " --stats --exact").out);
    REQUIRE(s.rows.size() == 1);
    REQUIRE(e.rows.size() == 1);
    CHECK(s.columns == e.columns);
    // d_aw of D3(eta=2): the relative sampling error at N = 2e5 is about 1e-3 (1/sqrt(N) times
    // the relative spread of d weighted by volume); 1% is a safe bound.
    const auto col = e.require_column("d_aw");
    CHECK(s.number(0, col) == doctest::Approx(e.number(0, col)).epsilon(0.01));
    CHECK(e.rows[0][e.require_column("n")] == "inf");
  }

  TEST_CASE("--curve writes a normalised pdf and the cdf") {
    const auto t = parse(run(tool("gsd-gen") + " --dist D2 --eta 1.5 --dmin 0.01 --dmax 0.1 --curve 2001").out);
    const auto d = t.numeric_column("d"), p = t.numeric_column("pdf"), c = t.numeric_column("cdf");
    double integral = 0;  // trapezoid rule; smooth pdf, error ~ 1e-7
    for (std::size_t i = 1; i < d.size(); ++i) integral += 0.5 * (p[i] + p[i - 1]) * (d[i] - d[i - 1]);
    CHECK(integral == doctest::Approx(1.0).epsilon(1e-5));
    CHECK(c.front() == 0.0);
    CHECK(c.back() == 1.0);
  }

  TEST_CASE("bad input exits 2 with a message naming the flag and the valid range") {
    struct Case {
      std::string args, needle;
    };
    const Case cases[] = {
        {"--dist D1 --eta 1 --dmin 0.1 --dmax 0.05 -n 10", "--dmax"},
        {"--dist D1 --eta 1 --dmin 0.1 --dmax 0.1 -n 10", "must exceed --dmin"},
        {"--dist D2 --eta 0 --dmin 0.01 --dmax 0.1 -n 10", "--eta = 0 is outside the valid range (0, 100]"},
        {"--dist D3 --eta -1 --dmin 0.01 --dmax 0.1 -n 10", "--eta"},
        {"--dist D1 --eta 1 --dmin 0.01 --dmax 0.1 -n 0", "-n = 0 is not a whole number in the valid range [1, 1e9]"},
        {"--dist D1 --eta 1 --dmin 0.01 --dmax 0.1 -n 2.5", "-n = 2.5 is not a whole number"},
        {"--dist D1 --eta 1 --dmin 0.01 --dmax 0.1 -n 2e9", "in the valid range [1, 1e9]"},
        {"--dist D7 -n 10", "not a known distribution"},
        {"--dist D1 --eta 1 --dmin 0.01 --dmax 0.1 --mean 0.02 -n 10", "--mean does not belong to --dist D1"},
        {"--dist mono --diameter 0.05 --eta 2 -n 10", "--eta does not belong to --dist mono"},
        {"--dist lognormal --mean 0.001 --cv 0.05 --dmin 0.01 --dmax 0.02 -n 10", "probability mass"},
        {"--dist gamma --mean 0.02 --cv 5 -n 10", "--cv"},
        {"--dist bidisperse --d-small 0.01 --d-large 0.02 -n 10", "exactly one of"},
        {"--dist D1 --eta 1 --dmin 0.01 --dmax 0.1", "give -n N"},
        {"--dist D1 --eta 1 --dmin 0.01 --dmax 0.1 --exact", "--exact goes with --stats"},
        {"--dist mono --diameter 0.05 --curve 10", "continuous"},
        {"--dist D1 --eta 1 --dmin 0.01 --dmax 0.1 -n 10 --no-such-flag", "no-such-flag"},
        {"--dist D1 --eta abc --dmin 0.01 --dmax 0.1 -n 10", "--eta"},
        {"--dist D1 --eta nan --dmin 0.01 --dmax 0.1 -n 10", "--eta: got 'nan', not a number"},
        {"--dist D3 --eta 1 --dmin 1e-300 --dmax 1e300 --stats --exact", "size ratio dmax/dmin"},
        {"--dist D3 --eta 1 --dmin 0.01 --dmax 0.1 -n 10 --seed -1", "--seed"},
    };
    for (const auto& c : cases) {
      const auto r = run(tool("gsd-gen") + " " + c.args);
      INFO("gsd-gen ", c.args, "\nstderr: ", r.err);
      CHECK(r.status == 2);
      CHECK(r.err.find("gsd-gen: error:") != std::string::npos);
      CHECK(r.err.find(c.needle) != std::string::npos);
      CHECK(r.out.empty());
    }
    // -n in exponent notation is a whole number too: 1e3 grains
    const auto r = run(tool("gsd-gen") + " --dist D1 --eta 1 --dmin 0.01 --dmax 0.1 -n 1e3");
    REQUIRE(r.status == 0);
    std::istringstream in(r.out);
    std::size_t rows = 0;
    for (std::string line; std::getline(in, line);) rows += !line.empty() && line[0] != '#' ? 1 : 0;
    CHECK(rows == 1000 + 1);  // the header 'd' and 1000 diameters
  }

  TEST_CASE("--help and --version exit 0") {
    const auto h = run(tool("gsd-gen") + " --help");
    CHECK(h.status == 0);
    for (const char* w : {"D1", "fuller", "D2", "D3", "mono", "bidisperse", "lognormal", "gamma", "--stats", "--exact", "--seed"})
      CHECK(h.out.find(w) != std::string::npos);
    const auto v = run(tool("gsd-gen") + " --version");
    CHECK(v.status == 0);
    CHECK(v.out.find("gsd-gen 0.") == 0);
  }

  TEST_CASE("data/gsd_table.tsv is what gsd-gen --stats --exact gives for data/gsd_set.tsv") {
    const auto set = polyshear::io::read_tsv_file(polyshear::test::source_path("data/gsd_set.tsv"));
    const auto table = polyshear::io::read_tsv_file(polyshear::test::source_path("data/gsd_table.tsv"));
    REQUIRE(table.rows.size() == set.rows.size());
    double lo = 1e300, hi = 0;
    for (std::size_t r = 0; r < set.rows.size(); ++r) {
      const auto& row = set.rows[r];
      CHECK(table.rows[r][0] == row[0]);
      const auto out = parse(run(tool("gsd-gen") + " --dist " + row[1] + " --eta " + row[2] +
                                 " --dmin " + row[3] + " --dmax " + row[4] + " --stats --exact").out);
      REQUIRE(out.rows.size() == 1);
      for (const char* name : {"d_mean", "d_aw", "S_v", "delta_v", "I_GVD"}) {
        INFO(row[0], " ", name);
        CHECK(table.number(r, table.require_column(name)) ==
              doctest::Approx(out.number(0, out.require_column(name))).epsilon(1e-9));
      }
      const double igvd = table.number(r, table.require_column("I_GVD"));
      lo = std::min(lo, igvd);
      hi = std::max(hi, igvd);
    }
    // The simulated set must span I_GVD from at least 0.5 to 100 (issue 2).
    CHECK(lo <= 0.5);
    CHECK(hi >= 100);
  }
}

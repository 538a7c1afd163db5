// shear-sim --resume with a change (docs/shear-sim.md, "Checkpoints, resume and extension"):
// --strain extends a run, also a finished one (its final checkpoint), to the series of a longer
// run; --dt-frac changes the time step only at the start of the shear (a --save-compacted
// checkpoint), so that time-step twins shear the same compacted packing (issue 9).
#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <sstream>
#include <string>
#include <vector>

#include "support.h"

using namespace polyshear;

namespace {

std::vector<std::string> data_rows(const std::string &text) {
  std::vector<std::string> rows;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);)
    if (!line.empty() && line[0] != '#')
      rows.push_back(line);
  return rows;
}

/// Column `name` of the TSV text (header = first data row).
std::vector<double> column(const std::string &text, const std::string &name) {
  const auto rows = data_rows(text);
  REQUIRE(!rows.empty());
  std::vector<std::string> head;
  {
    std::istringstream h(rows[0]);
    for (std::string f; std::getline(h, f, '\t');)
      head.push_back(f);
  }
  std::size_t k = 0;
  while (k < head.size() && head[k] != name)
    ++k;
  REQUIRE(k < head.size());
  std::vector<double> v;
  for (std::size_t r = 1; r < rows.size(); ++r) {
    std::istringstream l(rows[r]);
    std::string f;
    for (std::size_t c = 0; c <= k; ++c)
      std::getline(l, f, '\t');
    v.push_back(std::stod(f));
  }
  return v;
}

long long shear_steps(const std::string &err) {
  const auto k = err.find("; shear: ");
  if (k == std::string::npos)
    return -1;
  return std::stoll(err.substr(k + 9));
}

long long total_steps_of(const std::string &err) {
  const auto k = err.find(": done: ");
  REQUIRE(k != std::string::npos);
  return std::stoll(err.substr(k + 8));
}

struct Cell {
  test::TempDir dir;
  std::string base;
  Cell() {
    const std::string diam = dir.file("d.tsv");
    REQUIRE(test::run(test::tool("gsd-gen") +
                      " --dist D1 --eta 1 --dmin 0.008 --dmax 0.012 -n 120 --seed 4 -o " + diam)
                .status == 0);
    base = test::tool("shear-sim") + " --diameters " + diam +
           " --pressure 1000 --rate 3.16 --kappa 1000 --output-every 0.02 --seed 2 --quiet --tsv";
  }
};

} // namespace

TEST_SUITE("cli/shear-sim") {
  TEST_CASE("--resume --strain: a finished run extended gives the rows of the longer run") {
    Cell s;
    const auto ref = test::run(s.base + " --strain 0.2");
    REQUIRE(ref.status == 0);
    const std::string ck = s.dir.file("short.ckpt");
    const auto shrt = test::run(s.base + " --strain 0.1 --checkpoint " + ck);
    REQUIRE(shrt.status == 0);
    REQUIRE(std::filesystem::exists(ck)); // the final checkpoint of a finished run
    const std::string resume = test::tool("shear-sim") + " --resume " + ck + " --quiet --tsv";

    // The same --strain (a script repeating its flags) changes nothing: the finished run again.
    const auto same = test::run(resume + " --strain 0.1");
    REQUIRE(same.status == 0);
    CHECK(data_rows(same.out) == data_rows(shrt.out));
    CHECK(same.out.find("resume_changes") == std::string::npos);
    // The whole original command line repeated (as scripts/run-step.sh does): no warning. A model
    // flag with another value is ignored, with a warning naming it; the rows stay the run's.
    CHECK(same.err.find("ignored with --resume") == std::string::npos);
    const auto repeated = test::run(s.base + " --strain 0.1 --resume " + ck);
    REQUIRE(repeated.status == 0);
    CHECK(repeated.err.find("ignored with --resume") == std::string::npos);
    CHECK(data_rows(repeated.out) == data_rows(shrt.out));
    const auto other = test::run(resume + " --strain 0.1 --mu 0.5 --kappa 1000 --seed 3");
    REQUIRE(other.status == 0);
    CHECK(other.err.find("warning: --mu, --seed: ignored with --resume") != std::string::npos);
    CHECK(data_rows(other.out) == data_rows(shrt.out));

    const auto ext = test::run(resume + " --strain 0.2");
    REQUIRE(ext.status == 0);
    CHECK(ext.out.find("# resume_changes: --strain 0.2") != std::string::npos);
    // Every row of the uninterrupted run, in order and bit for bit; at most one extra row (the
    // old end, when strain 0.1 was not an output step).
    const auto a = data_rows(ref.out), b = data_rows(ext.out);
    REQUIRE(a.size() > 10);
    std::size_t k = 0, extra = 0;
    for (const auto &row : b) {
      if (k < a.size() && row == a[k])
        ++k;
      else
        ++extra;
    }
    CHECK(k == a.size());
    CHECK(extra <= 1);
    // Shorter than what was run, or a benchmark run counted in --steps: refused.
    const auto back = test::run(resume + " --strain 0.05");
    CHECK(back.status == 2);
    CHECK(back.err.find("--strain with --resume: must exceed the strain already run") !=
          std::string::npos);
    const std::string ck2 = s.dir.file("steps.ckpt");
    REQUIRE(test::run(s.base + " --steps 50 --checkpoint " + ck2).status == 0);
    const auto st = test::run(test::tool("shear-sim") + " --resume " + ck2 + " --quiet --strain 1");
    CHECK(st.status == 2);
    CHECK(st.err.find("counts --steps") != std::string::npos);
  }

  TEST_CASE("--resume --dt-frac: time-step twins from one compacted packing, refused mid-run") {
    Cell s;
    const std::string ck = s.dir.file("compacted.ckpt");
    const auto a = test::run(s.base + " --strain 0.1 --save-compacted " + ck);
    REQUIRE(a.status == 0);
    const std::string resume = test::tool("shear-sim") + " --resume " + ck + " --quiet --tsv";
    // The run's own step: the same rows as the run that wrote the checkpoint.
    const auto same = test::run(resume + " --dt-frac 0.02");
    REQUIRE(same.status == 0);
    CHECK(data_rows(same.out) == data_rows(a.out));
    // Half the step: the same packing at strain 0 (the compaction row is the same bytes), twice
    // the shear steps, rows at the same strains, dt halved in the attributes.
    const auto h = test::run(resume + " --dt-frac 0.01");
    REQUIRE(h.status == 0);
    CHECK(h.out.find("# resume_changes: --dt-frac 0.01") != std::string::npos);
    CHECK(data_rows(h.out).at(1) == data_rows(a.out).at(1));
    const long long n1 = shear_steps(a.err), n2 = shear_steps(h.err);
    CAPTURE(n1);
    CAPTURE(n2);
    CHECK(std::abs(n2 - 2 * n1) <= 1);
    // Rows at the same strains: the output interval is a whole number of steps in each run, so
    // the r-th row of each lies within r/2 steps of r --output-every (the larger step: r steps
    // apart at most); the end may add one row after the last regular one.
    const auto g1 = column(a.out, "strain"), g2 = column(h.out, "strain");
    CHECK(g2.size() >= g1.size());
    CHECK(g2.size() <= g1.size() + 1);
    const double dgamma = 0.1 / double(n1);
    for (std::size_t r = 0; r + 1 < g1.size(); ++r) {
      CAPTURE(r);
      CHECK(std::abs(g1[r] - g2[r]) <= double(r) * dgamma + 1e-12);
    }
    CHECK(g2.back() == doctest::Approx(g1.back()).epsilon(1e-9));
    const auto dt_of = [](const std::string &out) {
      const auto k = out.find("# dt: ");
      REQUIRE(k != std::string::npos);
      return std::stod(out.substr(k + 6));
    };
    CHECK(dt_of(h.out) == doctest::Approx(0.5 * dt_of(a.out)).epsilon(1e-12));
    // Beyond the stability bound: refused, naming the bound.
    const auto big = test::run(resume + " --dt-frac 0.5");
    CHECK(big.status == 2);
    CHECK(big.err.find("--dt-frac") != std::string::npos);
    // Mid-run (a checkpoint in the shear) and during the compaction: refused.
    const std::string mid = s.dir.file("mid.ckpt");
    const auto m = test::run(s.base + " --strain 0.1 --checkpoint " + mid + " --stop-after-steps " +
                             std::to_string(total_steps_of(a.err) - 100));
    REQUIRE(m.status == 143);
    const auto r =
        test::run(test::tool("shear-sim") + " --resume " + mid + " --quiet --dt-frac 0.01");
    CHECK(r.status == 2);
    CHECK(r.err.find("only for a checkpoint of the start of the shear") != std::string::npos);
    CHECK(r.err.find("at strain 0.0") != std::string::npos);
  }
}

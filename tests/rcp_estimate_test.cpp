// rcp-estimate as a user runs it: gsd-gen | rcp-estimate -, a file, a law; provenance, the
// columns of the row, reproducibility by seed, and exit 2 with a message on bad input.
#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "polyshear/rcp/farr_groot.h"
#include "support.h"

using namespace polyshear;

namespace {

std::vector<std::string> split_tabs(const std::string& line) {
  std::vector<std::string> f;
  std::stringstream ss(line);
  std::string x;
  while (std::getline(ss, x, '\t')) f.push_back(x);
  return f;
}

// The single data row of a table, keyed by column name; `meta` gets the provenance keys.
std::map<std::string, double> row_of(const std::string& out, std::vector<std::string>* meta = nullptr) {
  std::stringstream ss(out);
  std::string line;
  std::vector<std::string> header, values;
  while (std::getline(ss, line)) {
    if (line.rfind("# ", 0) == 0) {
      if (meta) meta->push_back(line.substr(2, line.find(':') - 2));
      continue;
    }
    if (header.empty()) header = split_tabs(line);
    else if (values.empty()) values = split_tabs(line);
  }
  std::map<std::string, double> m;
  REQUIRE(header.size() == values.size());
  for (std::size_t i = 0; i < header.size(); ++i) {  // text cells (e.g. dist) become NaN
    char* end = nullptr;
    const double v = std::strtod(values[i].c_str(), &end);
    m[header[i]] = (end && *end == '\0' && !values[i].empty()) ? v : std::nan("");
  }
  return m;
}

void write(const std::string& path, const std::string& text) {
  std::ofstream f(path);
  f << text;
}

const std::string kRcp = test::tool("rcp-estimate");
const std::string kGen = test::tool("gsd-gen");

}  // namespace

TEST_SUITE("cli/rcp-estimate") {
  TEST_CASE("gsd-gen | rcp-estimate - gives the calibration for equal spheres") {
    const auto r = test::run(kGen + " --dist mono --diameter 0.01 -n 50 | " + kRcp + " - --rods 100000");
    REQUIRE(r.status == 0);
    std::vector<std::string> meta;
    const auto row = row_of(r.out, &meta);
    for (const char* k : {"tool", "version", "command", "seed", "phi_dw"})
      CHECK(std::find(meta.begin(), meta.end(), k) != meta.end());
    // phi_dw is labelled in the table itself as a fit, with its range (issue 8).
    CHECK(r.out.find("# phi_dw: EMPIRICAL FIT") != std::string::npos);
    CHECK(r.out.find("delta_d <= 0.4") != std::string::npos);
    for (const char* c : {"n", "n_rods", "repeats", "free_length", "phi_rcp", "phi_rcp_err", "I_GVD",
                          "delta_d", "S_d", "phi_dw", "dw_in_range"})
      CHECK(row.count(c) == 1);
    CHECK(row.at("n") == 50);
    CHECK(row.at("n_rods") == 100000);
    CHECK(row.at("repeats") == 10);
    CHECK(row.at("I_GVD") == 0);
    CHECK(row.at("phi_dw") == doctest::Approx(0.634));
    // 1e5 rods x 10 repeats: SE about 8e-5; 5 SE plus the calibration's 4e-5.
    CHECK(std::fabs(row.at("phi_rcp") - rcp::kPhiMono) < 5 * row.at("phi_rcp_err") + 4e-5);
  }

  TEST_CASE("a lognormal sample from a file: phi near Farr's fit, I_GVD of the sample; same seed, same bytes") {
    test::TempDir t;
    const std::string f = t.file("d.tsv");
    REQUIRE(test::run(kGen + " --dist lognormal --mean 1e-3 --cv 0.3 -n 100000 --seed 4 -o " + f).status == 0);
    const auto a = test::run(kRcp + " " + f + " --rods 50000 --repeats 4 --seed 9");
    const auto b = test::run(kRcp + " " + f + " --rods 50000 --repeats 4 --seed 9");
    const auto c = test::run(kRcp + " " + f + " --rods 50000 --repeats 4 --seed 10");
    REQUIRE(a.status == 0);
    CHECK(a.out == b.out);
    const auto ra = row_of(a.out), rc = row_of(c.out);
    CHECK(ra.at("phi_rcp") != rc.at("phi_rcp"));
    const double sigma = std::sqrt(std::log(1 + 0.3 * 0.3));
    CHECK(std::fabs(ra.at("phi_rcp") - rcp::farr_lognormal_fit(sigma)) < 3e-3);
    const auto s = test::run(kGen + " --dist lognormal --mean 1e-3 --cv 0.3 -n 100000 --seed 4 --stats");
    REQUIRE(s.status == 0);
    CHECK(ra.at("I_GVD") == doctest::Approx(row_of(s.out).at("I_GVD")).epsilon(1e-9));
    CHECK(ra.at("dw_in_range") == 1);
  }

  TEST_CASE("--dist estimates from the law and reports the law's statistics") {
    const auto r = test::run(kRcp + " --dist gamma --mean 1e-3 --cv 0.5 --rods 5e4 --repeats 4");
    REQUIRE(r.status == 0);
    const auto row = row_of(r.out);
    CHECK(std::isinf(row.at("n")));
    CHECK(row.at("n_rods") == 50000);
    const auto s = test::run(kGen + " --dist gamma --mean 1e-3 --cv 0.5 --stats --exact");
    CHECK(row.at("I_GVD") == doctest::Approx(row_of(s.out).at("I_GVD")).epsilon(1e-9));
    CHECK(row.at("phi_rcp") > rcp::kPhiMono + 0.02);  // a cv of 0.5 packs clearly denser
  }

  TEST_CASE("bad input: exit 2 with a message naming the problem") {
    test::TempDir t;
    write(t.file("empty.tsv"), "");
    write(t.file("header.tsv"), "# tool: x\nd\n");
    write(t.file("nocol.tsv"), "x\n1\n");
    write(t.file("neg.tsv"), "d\n0.001\n-0.002\n");
    write(t.file("zero.tsv"), "d\n0\n");
    write(t.file("text.tsv"), "# c\nd\n0.001\n0.002\nabc\n");
    write(t.file("ok.tsv"), "d\n0.001\n0.002\n");
    struct Case {
      std::string args, needle;
    };
    const std::vector<Case> cases{
        {t.file("empty.tsv"), "empty"},
        {t.file("header.tsv"), "no diameters"},
        {t.file("nocol.tsv"), "missing column 'd'"},
        {t.file("neg.tsv"), ":3: column 'd'"},
        {t.file("zero.tsv"), "positive"},
        {t.file("text.tsv"), ":5: column 'd'"},
        {t.file("missing.tsv"), "cannot open"},
        {t.file("ok.tsv") + " --rods 10", "--rods"},
        {t.file("ok.tsv") + " --rods abc", "--rods"},
        {t.file("ok.tsv") + " --rods 1000.5", "whole number"},
        {t.file("ok.tsv") + " --rods 2e8", "--rods"},
        {t.file("ok.tsv") + " --repeats 1", "--repeats"},
        {t.file("ok.tsv") + " --free-length 0", "--free-length"},
        {t.file("ok.tsv") + " --free-length 11", "--free-length"},
        {t.file("ok.tsv") + " --dist mono --diameter 1", "excludes"},
        {t.file("ok.tsv") + " --eta 2", "--eta: parameters of a law, only with --dist"},
        {t.file("ok.tsv") + " --dmin 0.05 --dmax 0.06", "--dmin, --dmax: parameters of a law"},
        {t.file("ok.tsv") + " --rods nan", "--rods: got 'nan', not a number"},
        {t.file("ok.tsv") + " --seed -1", "--seed"},
        {"", "give a diameters table"},
        {"--dist D1 --dmin 1 --dmax 2", "eta"},
        {"--dist D1 --eta 1 --dmin 0.01 --dmax 0.1", "sample of diameters"},
        {"--dist lognormal --mean 1", "cv"},
    };
    for (const auto& c : cases) {
      const auto r = test::run(kRcp + " " + c.args);
      INFO("args: " << c.args << "\nstderr: " << r.err);
      CHECK(r.status == 2);
      CHECK(r.err.find("rcp-estimate: error:") != std::string::npos);
      CHECK(r.err.find(c.needle) != std::string::npos);
      CHECK(r.out.empty());
    }
  }
}

// fit-phic library: least squares against closed forms, exact recovery of every model constant
// from noise-free synthetic tables, and the statistical recovery (coverage of the bootstrap 95%
// intervals, bootstrap errors against the spread of the estimates) over 100 seeded noisy tables.
#include <doctest/doctest.h>

#include <cstdlib>
#include <cmath>
#include <iostream>
#include <map>
#include <sstream>

#include "fit_synth.h"
#include "polyshear/core/errors.h"
#include "polyshear/fit/lsq.h"
#include "polyshear/fit/models.h"
#include "polyshear/fit/pipeline.h"

using namespace polyshear;
using namespace polyshear::fit;

namespace {

Dataset dataset_of(const std::string& tsv) {
  std::istringstream in(tsv);
  return dataset_from_table(io::read_tsv(in, "synthetic"));
}

}  // namespace

TEST_SUITE("unit/fit") {
  TEST_CASE("weighted line: closed-form estimates and covariance") {
    // y = 1 + 2x exactly at x = 0..4 with sigma = 0.5: the fit is exact; the covariance is the
    // textbook (X^T W X)^-1 with W = 4.
    std::vector<double> x = {0, 1, 2, 3, 4}, y, s(5, 0.5);
    for (double v : x) y.push_back(1 + 2 * v);
    const LsqResult r = line_wls(x, y, s, "test");
    CHECK(r.p[0] == doctest::Approx(1).epsilon(1e-12));
    CHECK(r.p[1] == doctest::Approx(2).epsilon(1e-12));
    // sum w = 20, sum w x = 40, sum w x^2 = 120, det = 20*120 - 40^2 = 800
    CHECK(r.c(0, 0) == doctest::Approx(120.0 / 800).epsilon(1e-10));
    CHECK(r.c(1, 1) == doctest::Approx(20.0 / 800).epsilon(1e-10));
    CHECK(r.c(0, 1) == doctest::Approx(-40.0 / 800).epsilon(1e-10));
  }

  TEST_CASE("least squares refuses too few points and degenerate designs") {
    CHECK_THROWS_AS(line_wls({1, 2}, {1, 2}, {}, "two points"), UsageError);
    CHECK_THROWS_AS(line_wls({1, 1, 1}, {1, 2, 3}, {}, "same x"), UsageError);
  }

  TEST_CASE("nonlinear least squares: exponential decay recovered; iteration limit reported") {
    std::vector<double> t, y;
    for (int i = 0; i < 20; ++i) {
      t.push_back(0.25 * i);
      y.push_back(3.0 * std::exp(-0.7 * t.back()) + 0.1);
    }
    Residuals r = [&](const double* p, double* out) {
      for (std::size_t i = 0; i < t.size(); ++i) out[i] = p[0] * std::exp(-p[1] * t[i]) + p[2] - y[i];
    };
    const LsqResult f = nonlinear_wls(t.size(), {1.0, 0.1, 0.0}, r, "decay");
    CHECK(f.p[0] == doctest::Approx(3.0).epsilon(1e-8));
    CHECK(f.p[1] == doctest::Approx(0.7).epsilon(1e-8));
    CHECK(f.p[2] == doctest::Approx(0.1).epsilon(1e-8));
    try {
      (void)nonlinear_wls(t.size(), {1.0, 0.1, 0.0}, r, "decay", 1);
      FAIL("expected RuntimeFailure");
    } catch (const RuntimeFailure& e) {
      CHECK(std::string(e.what()).find("did not converge") != std::string::npos);
    }
  }

  TEST_CASE("Box-Muller deviates have mean 0 and variance 1") {
    Rng rng(7);
    Gauss z(rng);
    const int n = 200000;
    double s = 0, s2 = 0;
    for (int i = 0; i < n; ++i) {
      const double v = z();
      s += v;
      s2 += v * v;
    }
    const double m = s / n, var = s2 / n - m * m;
    CHECK(std::fabs(m) < 5 / std::sqrt(double(n)));               // 5 sigma
    CHECK(std::fabs(var - 1) < 5 * std::sqrt(2.0 / n));           // 5 sigma
  }

  TEST_CASE("robust SD: the SD of a normal sample, unmoved by a few wild resamples") {
    Rng rng(11);
    Gauss z(rng);
    const int n = 200000;
    std::vector<double> x(n);
    for (double& v : x) v = 3.0 + 0.5 * z();
    // Asymptotic SD of half the 15.87-84.13 % percentile distance of N(0, s^2): s sqrt(0.925/n).
    const double se = 0.5 * std::sqrt(0.925 / n);
    CHECK(std::fabs(robust_sd(x) - 0.5) < 5 * se);
    // 1 % of the resamples far out (an ill-conditioned fit): the plain SD grows 100-fold, the
    // robust SD by the shift of the percentiles, about 1 % of a normal quantile.
    for (int i = 0; i < n / 100; ++i) x[static_cast<std::size_t>(i) * 100] = 3.0 + 1e4;
    double m = 0, ss = 0;
    for (double v : x) m += v;
    m /= n;
    for (double v : x) ss += (v - m) * (v - m);
    CHECK(std::sqrt(ss / (n - 1)) > 100 * 0.5);
    CHECK(std::fabs(robust_sd(x) / 0.5 - 1) < 0.05);
    CHECK(std::isnan(robust_sd({1.0})));
  }

  TEST_CASE("exact data: every model constant recovered to 1e-6 relative") {
    for (bool free : {false, true}) {
      CAPTURE(free);
      test::SynthTruth t;
      test::SynthNoise n;
      n.exact = true;
      std::map<std::string, double> pc;
      const Dataset d = dataset_of(test::synth_table(t, n, 1, &pc));
      Options opt;
      opt.free_exponent = free;
      opt.igvd.free_ig0 = free;
      if (free) {
        opt.exponent = 1.1;   // start away from the truth
        opt.igvd.I_g0 = 2.0;
      }
      const Analysis a = analyze(d, opt);
      std::size_t checked = 0;
      for (const auto& c : constants(d, a, opt)) {
        const double truth = test::synth_true(t, pc, c.name, c.group);
        if (std::isnan(truth)) continue;
        CAPTURE(c.name);
        CAPTURE(c.group);
        CHECK(c.value == doctest::Approx(truth).epsilon(1e-6));
        ++checked;
      }
      CHECK(checked == 20 + (free ? 9u : 1u));  // 8 phi_c, 12 globals, the global n_eta (+ 8 per group when free)
      // I_cw collapses mu(I) exactly; I_ca does not.
      CHECK(a.mu_cw.rms < 1e-9);
      CHECK(a.mu_ca.rms > 1e-3);
    }
  }
}

namespace {

// Coverage study: `tables` noisy synthetic tables (seeds 1000..), each fitted and bootstrapped
// with `B` resamples. For every model constant: the fraction of tables whose 95% interval holds
// the true value, and the ratio mean(reported err) / SD(estimates over the tables).
struct CoverageRow {
  std::string name, group;
  int covered = 0, total = 0;
  double sum_err = 0, sum = 0, sum2 = 0, truth = 0;
};

std::vector<CoverageRow> coverage_study(const Options& opt, int tables, std::size_t B,
                                        const test::SynthNoise& n = test::SynthNoise{}) {
  if (const char* e = std::getenv("FIT_COVERAGE_B")) B = std::strtoul(e, nullptr, 10);
  test::SynthTruth t;
  std::vector<CoverageRow> rows;
  for (int k = 0; k < tables; ++k) {
    std::map<std::string, double> pc;
    const Dataset d = dataset_of(test::synth_table(t, n, 1000 + static_cast<std::uint64_t>(k), &pc));
    const Analysis a = analyze(d, opt);
    const BootstrapResult b = bootstrap(d, a, opt, B, 77 + static_cast<std::uint64_t>(k));
    std::size_t j = 0;
    for (const auto& s : b.rows) {
      const double truth = test::synth_true(t, pc, s.c.name, s.c.group);
      if (std::isnan(truth) || s.c.fixed) continue;
      if (rows.size() <= j) rows.push_back({s.c.name, s.c.group});
      CoverageRow& r = rows[j++];
      r.total++;
      r.truth = truth;
      r.covered += (s.ci_low <= truth && truth <= s.ci_high) ? 1 : 0;
      r.sum_err += s.err;
      r.sum += s.c.value;
      r.sum2 += s.c.value * s.c.value;
    }
  }
  return rows;
}

// Issue 6's criterion: every constant inside its 95% interval in >= 90% of the tables, and
// mean err within 30% of the SD of the estimates. With only 100 tables the coverage of each of
// ~20 constants has a binomial SD of 2.2%, and a perfect 95% interval falls below 90% with
// probability 1.2-3% per constant (20-40% for some constant of a study): the criterion would be
// a coin flip on the random stream. So the studies use 300 tables (SD 1.3%; a 94.5% interval
// falls below 90% with probability < 0.1% per constant), which tests the same criterion more
// strictly; plus the pooled coverage of all constants >= 0.93.
void check_coverage(const std::vector<CoverageRow>& rows, double min_cover = 0.90) {
  double pooled = 0;
  for (const auto& r : rows) pooled += double(r.covered) / r.total;
  pooled /= static_cast<double>(rows.size());
  MESSAGE("pooled coverage " << pooled);
  CHECK(pooled >= 0.93);
  for (const auto& r : rows) {
    const double m = r.sum / r.total;
    const double sd = std::sqrt(std::max(0.0, (r.sum2 - r.total * m * m) / (r.total - 1)));
    const double ratio = (r.sum_err / r.total) / sd;
    const double cover = double(r.covered) / r.total;
    CAPTURE(r.name);
    CAPTURE(r.group);
    CAPTURE(cover);
    CAPTURE(ratio);
    MESSAGE(r.name << " [" << r.group << "]: coverage " << cover << ", mean err / SD of estimates " << ratio
                   << ", bias / SD " << (m - r.truth) / sd);
    CHECK(cover >= min_cover);
    CHECK(ratio > 0.7);
    CHECK(ratio < 1.3);
  }
}

}  // namespace

TEST_SUITE("slow/fit") {
  TEST_CASE("recovery from 300 noisy tables: exponent 1.3 and I_g0 fixed") {
    check_coverage(coverage_study(Options{}, 300, 200));
  }
  TEST_CASE("recovery from 300 noisy tables: exponent and I_g0 free") {
    Options opt;
    opt.free_exponent = true;
    opt.igvd.free_ig0 = true;
    check_coverage(coverage_study(opt, 300, 200));
  }
  TEST_CASE("recovery from 300 noisy tables: inertial numbers with 1% errors, no T_g_err column") {
    test::SynthNoise n;
    n.I_rel = 0.01;
    n.with_T_err = false;
    check_coverage(coverage_study(Options{}, 300, 200, n));
  }
}

namespace {

RcpData synth_rcp(std::uint64_t seed, double sigma, bool with_err, bool exact = false) {
  Rng rng(seed);
  Gauss z(rng);
  RcpData r;
  for (int i = 0; i < 12; ++i) {
    const double I = 0.05 * std::pow(120.0, i / 11.0);  // 0.05 .. 6
    r.I_GVD.push_back(I);
    r.phi.push_back(phic_model(0.645, 0.087, 4.5, I) + (exact ? 0.0 : sigma * z()));
    if (with_err) r.err.push_back(sigma);
  }
  return r;
}

}  // namespace

TEST_SUITE("unit/fit") {
  TEST_CASE("RCP fit (7): exact data gives phi_c0 = 0.645 to 1e-6") {
    for (bool with_err : {true, false}) {
      const BootstrapResult b = fit_rcp(synth_rcp(1, 0.002, with_err, true), PhicIgvdOptions{}, 0, 1);
      CHECK(b.rows[0].c.name == "phi_c0");
      CHECK(b.rows[0].c.group == "rcp");
      CHECK(b.rows[0].c.value == doctest::Approx(0.645).epsilon(1e-6));
    }
  }
}

TEST_SUITE("slow/fit") {
  TEST_CASE("RCP fit (7): coverage over 100 noisy tables, with and without an error column") {
    for (bool with_err : {true, false}) {
      CAPTURE(with_err);
      int covered = 0;
      double sum = 0, sum2 = 0, sum_err = 0;
      const int T = 100;
      for (int k = 0; k < T; ++k) {
        const BootstrapResult b = fit_rcp(synth_rcp(500 + k, 0.002, with_err), PhicIgvdOptions{}, 300, 9 + k);
        const Summary& s = b.rows[0];
        covered += (s.ci_low <= 0.645 && 0.645 <= s.ci_high) ? 1 : 0;
        sum += s.c.value;
        sum2 += s.c.value * s.c.value;
        sum_err += s.err;
      }
      const double m = sum / T, sd = std::sqrt((sum2 - T * m * m) / (T - 1));
      const double cover = double(covered) / T, ratio = sum_err / T / sd;
      MESSAGE("phi_c0 [rcp] (error column " << with_err << "): coverage " << cover << ", mean err / SD " << ratio);
      CHECK(cover >= 0.90);
      CHECK(ratio > 0.7);
      CHECK(ratio < 1.3);
    }
  }
}

TEST_SUITE("unit/fit") {
  TEST_CASE("error scale factor: 1 for a consistent fit, sqrt(chi2/dof) for an inconsistent one") {
    CHECK(birge_scale(20, 20) == 1.0);
    CHECK(birge_scale(25, 20) == 1.0);  // p = 0.20: consistent
    CHECK(birge_scale(80, 20) == doctest::Approx(2.0));
    CHECK(birge_scale(5, 0) == 1.0);
  }

  TEST_CASE("RCP fit of a law that misses its points: errors follow the scatter, not the rows' errors") {
    // Points from beta = 0.2 with errors 1e-5, fitted with beta = 0.087: the weighted fit is
    // inconsistent; its scaled error should agree with the unweighted fit's (which uses the
    // residual scatter) within a factor 2, and be far above the unscaled one.
    RcpData r;
    for (int i = 0; i < 12; ++i) {
      const double I = 0.05 * std::pow(120.0, i / 11.0);
      r.I_GVD.push_back(I);
      r.phi.push_back(phic_model(0.645, 0.2, 4.5, I));
      r.err.push_back(1e-5);
    }
    const BootstrapResult scaled = fit_rcp(r, PhicIgvdOptions{}, 200, 3);
    const BootstrapResult raw = fit_rcp(r, PhicIgvdOptions{}, 200, 3, nullptr, false);
    RcpData u = r;
    u.err.clear();
    const BootstrapResult unweighted = fit_rcp(u, PhicIgvdOptions{}, 200, 3);
    CHECK(scaled.rows[0].c.scale > 10);
    CHECK(raw.rows[0].c.scale == 1.0);
    CHECK(scaled.rows[0].err > 10 * raw.rows[0].err);
    CHECK(scaled.rows[0].err / unweighted.rows[0].err > 0.5);
    CHECK(scaled.rows[0].err / unweighted.rows[0].err < 2.0);
    CHECK(scaled.rows[0].ci_high - scaled.rows[0].ci_low > 10 * (raw.rows[0].ci_high - raw.rows[0].ci_low));
  }
}

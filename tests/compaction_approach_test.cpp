// The compaction's approach speed (scene::compaction_approach_speed, docs/shear-sim.md
// "Compaction"): sqrt(P/rho) unless the collision overlap estimate of the approach, grains meeting
// at 4 sqrt(P/rho), exceeds kMaxApproachOverlapEstimate; then lowered to meet it exactly.
#include <doctest/doctest.h>

#include <cmath>
#include <numbers>
#include <vector>

#include "polyshear/core/rng.h"
#include "polyshear/scene/shear_cell.h"

using namespace polyshear;
using namespace polyshear::scene;

namespace {

// The estimate of the approach at plate speed u, computed here from its definition:
// E = (v/2) sqrt(m_max/k_n)/d_min with v = 4u, m_max = rho pi d_max^3/6, k_n = kappa P d_aw.
double approach_estimate(const ShearCellConfig& c, double u) {
  double dmin = 1e9, dmax = 0, s3 = 0, s4 = 0;
  for (double d : c.diameters) dmin = std::min(dmin, d), dmax = std::max(dmax, d), s3 += d * d * d, s4 += d * d * d * d;
  const double kn = c.kappa * c.pressure * s4 / s3;
  const double m_max = c.density * std::numbers::pi / 6 * dmax * dmax * dmax;
  return 0.5 * 4 * u * std::sqrt(m_max / kn) / dmin;
}

ShearCellConfig d3_mix(double kappa) {  // D3, eta = 2 on [1, 10] cm (inverse CDF), both ends present
  ShearCellConfig c;
  Rng rng(5);
  const double dmin = 0.01, dmax = 0.1, cmax = 1 - std::pow(dmin / dmax, 2.0);
  for (int k = 0; k < 3000; ++k) c.diameters.push_back(dmin * std::pow(1 - cmax * rng.uniform(), -0.5));
  c.diameters.push_back(dmin), c.diameters.push_back(dmax);
  c.pressure = 1000, c.rate = 0.01, c.kappa = kappa;
  return c;
}

}  // namespace

TEST_SUITE("unit/scene") {
  TEST_CASE("compaction approach speed: sqrt(P/rho) for equal grains, capped for a soft 10:1 mix") {
    ShearCellConfig mono;
    mono.diameters.assign(50, 0.02);
    mono.pressure = 1000, mono.rate = 1, mono.kappa = 1000;
    const double u = std::sqrt(mono.pressure / mono.density);
    REQUIRE(approach_estimate(mono, u) < kMaxApproachOverlapEstimate);  // 0.046
    CHECK(compaction_approach_speed(mono) == u);

    // The 10:1 mix at kappa 1e3: the uncapped approach would overlap by ~0.5 d_min.
    const ShearCellConfig soft = d3_mix(1e3);
    REQUIRE(approach_estimate(soft, u) > 2 * kMaxApproachOverlapEstimate);
    const double us = compaction_approach_speed(soft);
    CHECK(us < u);
    CHECK(approach_estimate(soft, us) == doctest::Approx(kMaxApproachOverlapEstimate).epsilon(1e-9));
    // E ~ u / sqrt(kappa): ten times stiffer grains allow sqrt(10) times the speed (still capped).
    const ShearCellConfig stiff = d3_mix(1e4);
    REQUIRE(approach_estimate(stiff, u) > kMaxApproachOverlapEstimate);
    CHECK(compaction_approach_speed(stiff) / us == doctest::Approx(std::sqrt(10.0)).epsilon(1e-9));
    // --kn instead of --kappa: the same stiffness gives the same speed.
    ShearCellConfig kn = soft;
    double s3 = 0, s4 = 0;
    for (double d : kn.diameters) s3 += d * d * d, s4 += d * d * d * d;
    kn.kn = 1e3 * kn.pressure * s4 / s3, kn.kappa = kUnset;
    CHECK(compaction_approach_speed(kn) == doctest::Approx(us).epsilon(1e-12));
  }
}

// The bounds that need the imposed pressure (issue 9, docs/extremes.md bounds 5 and 6): the
// kinetic-theory bound I_max(e_eff) on steady shear, the static overlap estimate, and their
// refusals and warnings in both scenes.
#include <doctest/doctest.h>

#include <cmath>
#include <numbers>
#include <string>

#include "polyshear/core/errors.h"
#include "polyshear/scene/kinetic_bound.h"
#include "polyshear/scene/le_box.h"
#include "polyshear/scene/shear_cell.h"

using namespace polyshear;
using namespace polyshear::scene;

TEST_SUITE("unit/kinetic-bound") {
  TEST_CASE("I(phi): the dilute limit of Lun et al., a single maximum, and I_max falling with e") {
    // Dilute limit (g0 -> 1): f1 = phi, f2 = 5 sqrt(pi)/(96 eta'(2 - eta')), f5 = 12 (1 - e^2) phi^2/sqrt(pi),
    // so I^2 = 1152/(5 pi) (1 - e^2) eta'(2 - eta') phi. The O(phi) corrections are a few 1e-4 at phi = 1e-4.
    for (double e : {0.1, 0.5, 0.9, 0.99}) {
      const double et = 0.5 * (1 + e), phi = 1e-4;
      const double dilute = std::sqrt(1152 / (5 * std::numbers::pi) * (1 - e * e) * et * (2 - et) * phi);
      CHECK(kinetic_inertial_number(phi, e) == doctest::Approx(dilute).epsilon(2e-3));
    }
    double prev = HUGE_VAL;
    for (double e : {0.0, 0.1, 0.5, 0.9, 0.99}) {
      double at = 0;
      const double imax = kinetic_max_inertial_number(e, &at);
      // A maximum inside (0, 0.64): the scan on both sides stays below it; it vanishes in the dilute
      // limit and falls to a third of the maximum or less at phi = 0.64.
      CHECK(at > 0.1);
      CHECK(at < 0.3);
      for (double phi = 0.005; phi < 0.64; phi += 0.005) CHECK(kinetic_inertial_number(phi, e) <= imax * (1 + 1e-12));
      CHECK(kinetic_inertial_number(0.639, e) < 0.4 * imax);
      CHECK(kinetic_inertial_number(1e-4, e) < 0.1 * imax);
      CHECK(imax < prev);
      prev = imax;
    }
    // Nearly elastic: I_max ~ sqrt(1 - e^2) (every f but f5 tends to its e = 1 value).
    const double r1 = kinetic_max_inertial_number(0.99) / std::sqrt(1 - 0.99 * 0.99);
    const double r2 = kinetic_max_inertial_number(0.999) / std::sqrt(1 - 0.999 * 0.999);
    CHECK(r1 == doctest::Approx(r2).epsilon(0.01));
    CHECK(kinetic_max_inertial_number(1.0) == 0.0);
  }

  TEST_CASE("effective restitution: e_n for smooth grains, lowered most near mu = 1/3, clamped at 0") {
    CHECK(effective_restitution(0.9, 0.0) == 0.9);
    // d/dmu [mu exp(-3 mu)] = 0 at mu = 1/3: the largest drop, 0.5 exp(-1).
    CHECK(effective_restitution(0.99, 1.0 / 3) == doctest::Approx(0.99 - 0.5 * std::exp(-1.0)).epsilon(1e-12));
    CHECK(effective_restitution(0.99, 1.0 / 3) < effective_restitution(0.99, 0.2));
    CHECK(effective_restitution(0.99, 1.0 / 3) < effective_restitution(0.99, 0.5));
    CHECK(effective_restitution(0.05, 0.3) == 0.0);
  }

  TEST_CASE("refusal: just above I_max, not below; the suggested rate and e_n pass") {
    const double en = 0.99, mu = 1e-4, imax = kinetic_max_inertial_number(effective_restitution(en, mu));
    CHECK(steady_shear_refusal(0.99 * imax, 10.0, en, mu).empty());
    const std::string m = steady_shear_refusal(1.01 * imax, 10.0, en, mu);
    REQUIRE_FALSE(m.empty());
    for (const char* w : {"--rate", "--en", "--mu", "I_max", "bound 5"}) CHECK(m.find(w) != std::string::npos);
    // I = 1: the suggestion "--en to at most X" passes, a little more does not.
    const std::string m1 = steady_shear_refusal(1.0, 10.0, en, mu);
    const auto at = m1.find("--en to at most ");
    REQUIRE(at != std::string::npos);
    const double en_ok = std::stod(m1.substr(at + 16));
    CHECK(steady_shear_refusal(1.0, 10.0, en_ok * (1 - 1e-6), mu).empty());
    CHECK_FALSE(steady_shear_refusal(1.0, 10.0, std::min(1.0, en_ok + 0.01), mu).empty());
    // Perfectly elastic smooth grains never reach a steady state; any friction makes one possible.
    CHECK_FALSE(steady_shear_refusal(1e-4, 1e-3, 1.0, 0.0).empty());
    CHECK(steady_shear_refusal(1e-4, 1e-3, 1.0, 0.3).empty());
    // The warning band: above half the bound, below it silent.
    CHECK(steady_shear_warning(0.49 * imax, en, mu).empty());
    CHECK(steady_shear_warning(0.51 * imax, en, mu).find("--rate") != std::string::npos);
  }

  TEST_CASE("both scenes refuse the nearly elastic gas at I = 1; the box at constant volume does not") {
    ShearCellConfig c;
    c.diameters.assign(200, 0.02);
    c.pressure = 1000, c.kappa = 1e4, c.strain = 1, c.mu = 1e-4;
    c.rate = 1.0 * std::sqrt(c.pressure / c.density) / 0.02;  // I_cw = 1
    c.en = 0.1;
    CHECK_NOTHROW(validate(c));
    c.en = 0.99;
    CHECK_THROWS_AS(validate(c), UsageError);
    CHECK_NOTHROW(validate_model(c));
    LeBoxConfig b;
    b.diameters.assign(1000, 0.02);
    b.kn = 2e5, b.phi = 0.3, b.strain = 1, b.mu = 1e-4, b.en = 0.99, b.phi_init = 0.2;
    b.rate = c.rate;
    CHECK_NOTHROW(validate(b));  // constant volume: heating and dissipation balance at any e_n < 1
    b.pressure = 1000;
    CHECK_THROWS_AS(validate(b), UsageError);
    b.en = 0.1;
    CHECK_NOTHROW(validate(b));
  }

  TEST_CASE("static overlap: S = 7 (d_max/d_aw)(d_max/d_min)/kappa; refused above 0.25, warned above 0.05") {
    ShearCellConfig c;
    c.diameters.assign(200, 0.02);
    c.pressure = 1000, c.rate = 0.1, c.strain = 1;  // I_cw = 3e-3: far from the steady-state bound
    c.kappa = 100;
    CHECK(static_overlap_estimate(c) == doctest::Approx(kStaticOverlapCoefficient / 100).epsilon(1e-12));
    // --kn gives the same as the equivalent --kappa; a 2:1 mix scales with (d_max/d_aw)(d_max/d_min).
    ShearCellConfig k = c;
    k.kappa = kUnset, k.kn = 100 * c.pressure * 0.02;
    CHECK(static_overlap_estimate(k) == doctest::Approx(static_overlap_estimate(c)).epsilon(1e-12));
    ShearCellConfig two = c;
    for (int i = 0; i < 100; ++i) two.diameters[i] = 0.01;
    const double daw = (100 * 1e-6 * 0.01 + 100 * 8e-6 * 0.02) / (100 * 1e-6 + 100 * 8e-6);
    CHECK(static_overlap_estimate(two) == doctest::Approx(7.0 * (0.02 / daw) * 2 / 100).epsilon(1e-12));
    // Equal spheres: refused below kappa = 28, warned below 140.
    auto at = [&](double kappa) { ShearCellConfig x = c; x.kappa = kappa; return x; };
    auto count = [](const std::vector<std::string>& w, const char* s) {
      int n = 0;
      for (const auto& x : w) n += x.find(s) != std::string::npos;
      return n;
    };
    try {
      validate(at(27));
      FAIL("accepted S = 0.26");
    } catch (const UsageError& e) {
      const std::string m = e.what();
      CHECK(m.find("--kappa") != std::string::npos);
      CHECK(m.find("bound 6") != std::string::npos);
      CHECK(m.find("at least 28") != std::string::npos);
    }
    CHECK_NOTHROW(validate(at(29)));
    CHECK(count(warnings(at(139)), "static overlap") == 1);
    CHECK(count(warnings(at(141)), "static overlap") == 0);
    // The box: only at constant pressure.
    LeBoxConfig b;
    b.diameters.assign(1000, 0.02);
    b.kn = 27 * 1000 * 0.02, b.phi = 0.6, b.strain = 1, b.rate = 0.1;
    CHECK_NOTHROW(validate(b));
    b.pressure = 1000;
    CHECK_THROWS_AS(validate(b), UsageError);
    b.kn = 139 * 1000 * 0.02;
    CHECK_NOTHROW(validate(b));
    CHECK(count(warnings(b), "static overlap") == 1);
  }
}

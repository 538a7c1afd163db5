// Strongly damped contacts (issue 9, "extremes"): the energy bookkeeping of the predicted-velocity
// dashpot (docs/shear-sim.md) as a function of gamma dt = (sum of the c_n of a grain's contacts /
// its mass) dt. One grain between two plane walls (two contacts, c_n = 2 xi sqrt(m kn) each),
// started at the symmetric rest position with a velocity: after 200 damping times all of its
// kinetic energy has gone, and `dissipated` should hold it. The dashpot velocity (contact_law.h,
// beta = 1/4) is stable up to the bound of the scalar recursion dashpot_recursion_radius(), which
// the runs below check (docs/extremes.md, bound 1).
#include <doctest/doctest.h>

#include <cmath>
#include <exception>
#include <numbers>
#include <string>
#include <vector>

#include "polyshear/dem/contact_law.h"
#include "polyshear/dem/system.h"

using namespace polyshear::dem;

namespace {

struct Pinch {
  double gamma_dt, dt_over_tc, lost, dissipated;
  std::string failure; // the blow-up message, if the run stopped
  // Completed, lost energy, and booked a positive part of it (an unstable run gains energy or
  // books many times what it had).
  bool stable() const {
    return failure.empty() && lost > 0 && dissipated > 0 && dissipated <= lost;
  }
};

// w dt of the pinched grain (two wall springs kn on mass m) at gamma dt (gamma = 2 c_n / m).
double pinch_w_dt(double en, double gamma_dt) {
  return gamma_dt * std::sqrt(2.0) / (4 * damping_ratio(en));
}

// The gamma dt at which the recursion of the pinched grain becomes unstable (bisection).
double recursion_bound(double en) {
  double lo = 0, hi = 3;
  for (int it = 0; it < 50; ++it) {
    const double mid = 0.5 * (lo + hi);
    (dashpot_recursion_radius(pinch_w_dt(en, mid), mid) <= 1 + 1e-7 ? lo : hi) = mid;
  }
  return lo;
}

Pinch pinch(double en, double gamma_dt) {
  const double r = 0.002, rho = 2500, kn = 1e5, L = 40 * r, delta0 = 2e-5, v0 = 0.01;
  System s;
  s.box = Box{L, L, L, false};
  s.params = ContactParams{kn, en, 2.0 / 7.0, 0.0};
  const double m = rho * 4.0 / 3.0 * std::numbers::pi * r * r * r;
  const double gamma = 2 * 2 * damping_ratio(en) * std::sqrt(m * kn) / m; // two wall dashpots
  s.dt = gamma_dt / gamma;
  s.skin = 0.2 * r;
  const double gap = 2 * (r - delta0);
  s.walls.push_back(Wall::plane(0.0, +1));
  s.walls.push_back(Wall::plane(gap, -1));
  s.p.add(L / 2, L / 2, gap / 2, r, rho);
  s.p.vz[0] = v0;
  s.initialise();
  const double e_start = 0.5 * m * v0 * v0 + kn * delta0 * delta0; // kinetic + two springs
  const double dt_tc = s.dt / contact_time(kn, m / 2, en);
  const int n = static_cast<int>(std::ceil(200 / (gamma * s.dt))); // 200 damping times
  try {
    for (int k = 0; k < n; ++k)
      s.step();
  } catch (const std::exception &ex) {
    return {gamma_dt, dt_tc, 0, s.dissipated, ex.what()};
  }
  const double z = s.p.z[0];
  const double e_end = 0.5 * m * s.p.vz[0] * s.p.vz[0] +
                       0.5 * kn * (std::pow(r - z, 2) + std::pow(r - (gap - z), 2));
  return {gamma_dt, dt_tc, e_start - e_end, s.dissipated, ""};
}

} // namespace

TEST_SUITE("unit/tradeoff") {
  TEST_CASE(
      "strong damping: the dashpot's energy bookkeeping converges to first order in gamma dt") {
    // Measured (both e_n): deficit 1 - dissipated/lost = 0.0126, 0.0255, 0.0517, 0.106 at gamma dt
    // = 0.0125 ... 0.1 (0.22 at 0.2, 0.35 at 0.34): the bookkeeping w c vn^2 dt misses a fraction
    // ~gamma dt of the energy of a sustained damped contact (the grain itself comes to rest).
    for (double en : {0.05, 0.5}) {
      CAPTURE(en);
      std::vector<double> g{0.0125, 0.025, 0.05, 0.1}, def;
      for (double gdt : g) {
        const Pinch p = pinch(en, gdt);
        def.push_back(1 - p.dissipated / p.lost);
        MESSAGE("gamma dt ", gdt, ": lost ", p.lost, " J, dissipated ", p.dissipated,
                " J, deficit ", def.back());
      }
      for (std::size_t k = 0; k + 1 < g.size(); ++k) {
        const double order = std::log(def[k + 1] / def[k]) / std::log(g[k + 1] / g[k]);
        CHECK(order > 0.85);
        CHECK(order < 1.15);
      }
      CHECK(def[0] > 0);
      CHECK(def[0] < 0.02); // the deficit vanishes with gamma dt (here 1.3 % at gamma dt = 0.0125)
    }
  }

  TEST_CASE("dashpot stability: the real code is stable up to the recursion's bound, not beyond") {
    // The recursion of contact_law.h predicts, for the pinched grain, gamma dt = 0.77 (e_n =
    // 0.05), 0.76 (0.1), 0.70 (0.3); the former extrapolation (beta = 1) was unstable from 0.48.
    // The real code must be stable 5 % below the bound and unstable 5 % above it.
    for (double en : {0.05, 0.1, 0.3}) {
      CAPTURE(en);
      const double g = recursion_bound(en);
      MESSAGE("recursion bound gamma dt ", g);
      CHECK(g > 0.65); // wider than the former 0.48
      const Pinch below = pinch(en, 0.95 * g), above = pinch(en, 1.05 * g);
      MESSAGE("0.95 bound: ratio ", below.dissipated / below.lost, " ", below.failure,
              "; 1.05 bound: ratio ", above.dissipated / above.lost, " ", above.failure);
      CHECK(below.stable());
      CHECK_FALSE(above.stable());
    }
  }

  TEST_CASE(
      "dashpot bound of shear-sim (12-contact cage): below the undamped bound, stable at it") {
    double prev = 0;
    for (double en : {0.01, 0.05, 0.1, 0.5, 0.9, 0.99, 1.0}) {
      CAPTURE(en);
      const ContactParams p{1.0, en, 2.0 / 7.0, 0.3};
      const double f = max_dt_fraction_dashpot(p);
      CHECK(f > prev); // less damping, larger step
      prev = f;
      CHECK(f <= 2 / (std::sqrt(6.0) * std::numbers::pi) * (1 + 1e-9)); // w dt <= 2, undamped cage
      CHECK(dashpot_cage_radius(en, f) <= 1 + 1e-6);
      if (en < 1)
        CHECK(dashpot_cage_radius(en, 1.01 * f) > 1);
    }
    // e_n = 0.05 at t_c/20 (the quick profile's step) is beyond it; t_c/50 (the default) is not.
    CHECK(max_dt_fraction_dashpot(ContactParams{1.0, 0.05, 2.0 / 7.0, 0.3}) < 0.05);
    CHECK(max_dt_fraction_dashpot(ContactParams{1.0, 0.05, 2.0 / 7.0, 0.3}) > 0.02);
  }

  // The stability bound, scanned (a measurement, skipped in the suite); run it with
  //   build/bin/polyshear_tests -tc="*dashpot stability bound*" --no-skip -s
  // Measured (bisection, docs/extremes.md): gamma dt = 0.751, 0.744, 0.701, 0.598 at e_n = 0.05,
  // 0.1, 0.3, 0.5 (beta = 1/4); the former beta = 1: 0.478, 0.477, 0.466, 0.437; beta = 0: 0.926,
  // 0.912, 0.837, 0.664.
  TEST_CASE("dashpot stability bound: scan of gamma dt (measurement)" * doctest::skip()) {
    for (double en : {0.05, 0.1, 0.5}) {
      for (double gdt : {0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 0.75, 0.8, 0.9, 1.0}) {
        const Pinch p = pinch(en, gdt);
        if (p.dt_over_tc > 0.254)
          continue; // beyond the spring's bound (shear-sim refuses it)
        MESSAGE("en ", en, " gamma dt ", gdt, " dt/tc ", p.dt_over_tc, ": lost ", p.lost,
                " J, dissipated ", p.dissipated, " J, ratio ", p.dissipated / p.lost, " ",
                p.failure);
      }
    }
  }
}

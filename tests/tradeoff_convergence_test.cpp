// Time-step convergence of the integrator (issue 9): the observed order of the velocity-Verlet
// scheme with the predicted-velocity dashpot and the sub-step onset weight (docs/shear-sim.md,
// "Numerics of the dashpot") on a deterministic observable with an exact reference.
//
// Observable: two equal spheres in a head-on collision (linear spring-dashpot, e_n = 0.5). The
// exact solution: contact from t_s = gap0/v0 to t_s + t_c, then separation at e_n v0. At a time
// T = t_s + 2 t_c (one contact time after the exact release) the gap is exactly e_n v0 (T - t_s -
// t_c). The error of the simulated gap, relative to v0 t_c, is measured for dt = t_c/12.5 ...
// t_c/200 and averaged (rms) over 8 phases of the contact onset within a step (the error of one
// collision depends on where onset and release fall in the step, so a single phase gives a noisy
// order).
#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <vector>

#include "polyshear/dem/contact_law.h"
#include "polyshear/dem/system.h"

using namespace polyshear::dem;

namespace {

constexpr double kRho = 2500;

// Gap error (relative to v0 t_c) at T = t_s + 2 t_c for dt = dt_frac t_c and onset phase q in [0,
// 1).
double gap_error(double dt_frac, double phase, double en) {
  const double r = 0.002, v0 = 0.05;
  System s;
  const double L = 40 * r;
  s.box = Box{L, L, L, false};
  s.params = ContactParams{1e5, en, 2.0 / 7.0, 0.3};
  const double m = kRho * 4.0 / 3.0 * std::numbers::pi * r * r * r;
  const double tc = contact_time(s.params.kn, m / 2, en);
  s.dt = dt_frac * tc;
  s.skin = 0.2 * r;
  // Onset after 3 steps plus the phase: gap0 = v0 dt (3 + phase).
  const double gap0 = v0 * s.dt * (3 + phase);
  s.p.add(L / 2, L / 2, L / 2, r, kRho);
  s.p.add(L / 2 + 2 * r + gap0, L / 2, L / 2, r, kRho);
  s.p.vx[0] = v0 / 2;
  s.p.vx[1] = -v0 / 2;
  s.initialise();
  const double ts = gap0 / v0, T = ts + 2 * tc;
  const long n = std::lround(std::ceil(T / s.dt));
  for (long k = 0; k < n; ++k)
    s.step();
  double dx = s.p.x[1] - s.p.x[0], dy = 0, dz = 0;
  s.box.minimum_image(dx, dy, dz);
  const double gap = dx - 2 * r;
  const double exact = en * v0 * (s.time - ts - tc);
  return (gap - exact) / (v0 * tc);
}

double rms_error(double dt_frac, double en) {
  double sum = 0;
  const int nphase = 8;
  for (int q = 0; q < nphase; ++q) {
    const double e = gap_error(dt_frac, (q + 0.5) / nphase, en);
    sum += e * e;
  }
  return std::sqrt(sum / nphase);
}

// Restitution of a head-on collision of spheres of radii r and ratio r, e_n at dt = dt_frac t_c
// (relative velocity after / before, measured once the pair has separated).
double restitution(double dt_frac, double en, double ratio) {
  const double r1 = 0.002, r2 = ratio * r1, v0 = 0.05;
  System s;
  const double L = 20 * (r1 + r2);
  s.box = Box{L, L, L, false};
  s.params = ContactParams{1e5, en, 2.0 / 7.0, 0.3};
  const double m1 = kRho * 4.0 / 3.0 * std::numbers::pi * r1 * r1 * r1,
               m2 = m1 * ratio * ratio * ratio;
  s.dt = dt_frac * contact_time(s.params.kn, m1 * m2 / (m1 + m2), en);
  s.skin = 0.1 * r1;
  s.p.add(L / 2, L / 2, L / 2, r1, kRho);
  s.p.add(L / 2 + r1 + r2 + 0.3 * r1, L / 2, L / 2, r2, kRho);
  s.p.vx[0] = v0 * m2 / (m1 + m2);
  s.p.vx[1] = -v0 * m1 / (m1 + m2);
  s.initialise();
  bool touched = false;
  for (int k = 0; k < 1000000; ++k) {
    s.step();
    const bool c = s.p.x[1] - s.p.x[0] < r1 + r2;
    touched = touched || c;
    if (touched && !c)
      break;
  }
  for (int k = 0; k < 5; ++k)
    s.step();
  return (s.p.vx[1] - s.p.vx[0]) / v0;
}

} // namespace

TEST_SUITE("unit/tradeoff") {
  // The restitution error against dt of docs/extremes.md (bound 1, "Restitution error"), a
  // measurement (skipped in the suite); the columns for other beta come from the same case run with
  // dem::kDashpotBeta edited:
  //   build/bin/polyshear_tests -tc="*restitution error against dt*" --no-skip -s
  TEST_CASE("restitution error against dt (measurement)" * doctest::skip()) {
    for (double ratio : {1.0, 10.0})
      for (double en : {0.05, 0.1, 0.5, 0.9, 0.99})
        for (double f : {0.005, 0.01, 0.02, 0.05, 0.1})
          MESSAGE("beta ", kDashpotBeta, " ratio ", ratio, " e_n ", en, " dt/t_c ", f,
                  ": relative error of e_n ", restitution(f, en, ratio) / en - 1);
  }

  TEST_CASE("time-step convergence: the collision error falls like dt^2 (second order)") {
    for (double en : {0.5, 0.9}) {
      CAPTURE(en);
      std::vector<double> fr{0.08, 0.04, 0.02, 0.01, 0.005}, err;
      for (double f : fr)
        err.push_back(rms_error(f, en));
      for (std::size_t k = 0; k < fr.size(); ++k)
        MESSAGE("dt/tc ", fr[k], ": rms gap error / (v0 tc) ", err[k]);
      // least-squares slope of log(err) against log(dt), over dt <= t_c/25 (the asymptotic range:
      // at e_n = 0.9 the error at t_c/12.5 is 40 times that at t_c/25, a pre-asymptotic jump)
      double sx = 0, sy = 0, sxx = 0, sxy = 0;
      const double n = double(fr.size() - 1);
      for (std::size_t k = 1; k < fr.size(); ++k) {
        const double x = std::log(fr[k]), y = std::log(err[k]);
        sx += x, sy += y, sxx += x * x, sxy += x * y;
      }
      const double order = (n * sxy - sx * sy) / (n * sxx - sx * sx);
      MESSAGE("observed order ", order);
      // second order expected (velocity Verlet; the dashpot's predicted velocity and onset weight
      // are built to keep it); measured 2.01 (e_n = 0.5) and 2.14 (e_n = 0.9) with beta = 1/4
      // (contact_law.h; 1.93 and 2.14 over all five steps with the former beta = 1)
      CHECK(order > 1.7);
      CHECK(order < 2.3);
      // and the error at the default dt = t_c/50 is small against the gap scale v0 t_c
      CHECK(rms_error(0.02, en) < 1e-3);
    }
  }
}

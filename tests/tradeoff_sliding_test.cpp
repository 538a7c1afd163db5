// The energy bookkeeping of sliding contacts (issue 9, "extremes"; dem/contact_law.h): the friction
// work of a step that slides is booked with the midpoint rule (the mean of the tangential forces at
// both ends of the step times the slip increment), which matches velocity Verlet's trapezoidal
// work, so the energy balance kinetic + elastic + dissipated closes to second order in dt. The
// former booking (the end-of-step force times the relative displacement, minus the spring's energy
// change) missed (kt/2) (h - h_o) . v_t dt per step, first order where the Coulomb cap changes
// while a contact slides (e_n = 0.99 in a sheared cell: -2.7 ... -5.7 % of the plate work).
//
// Set-up: one grain pinched between two plane walls with e_n = 1 (no dashpot), both contacts
// closed all the time (initial overlap delta0, normal oscillation of amplitude delta0/2, so the
// Coulomb caps mu kn delta of both contacts oscillate by +-50 %), sliding tangentially at u0 with
// friction mu: the only dissipation is sliding. E0 = kinetic + elastic at the start; after a fixed
// time, closure error = |kinetic + elastic + dissipated - E0| / dissipated (averaged over one
// normal period, below).
#include <doctest/doctest.h>

#include <cmath>
#include <numbers>
#include <vector>

#include "polyshear/dem/contact_law.h"
#include "polyshear/dem/system.h"

using namespace polyshear::dem;

namespace {

struct Closure {
  double error;       // |<E + D - E0>| / D over the last normal period
  double dissipated;  // J
  double e0;          // J
};

Closure pinched_slider(double dt_frac, double mu) {
  const double r = 0.002, rho = 2500, kn = 1e5, L = 40 * r, delta0 = 2e-6;
  System s;
  s.box = Box{L, L, L, false};
  s.params = ContactParams{kn, 1.0, 2.0 / 7.0, mu};
  const double m = rho * 4.0 / 3.0 * std::numbers::pi * r * r * r;
  const double w = std::sqrt(2 * kn / m);  // normal mode of the pinched grain (two springs kn)
  const double tc = contact_time(kn, m / 2, 1.0);
  s.dt = dt_frac * tc;
  s.skin = 0.2 * r;
  const double gap = 2 * (r - delta0);
  s.walls.push_back(Wall::plane(0.0, +1));
  s.walls.push_back(Wall::plane(gap, -1));
  s.p.add(L / 2, L / 2, gap / 2, r, rho);
  s.p.vz[0] = 0.5 * delta0 * w;  // amplitude delta0/2: both contacts stay closed
  s.p.vx[0] = 3.0;               // sliding on both walls
  s.p.vy[0] = 1.0;               // and obliquely, so the slip direction turns as the grain spins up
  s.initialise();
  const double e0 = s.kinetic_energy() + s.elastic_energy();
  // 40 contact times (a fixed duration), then the signed closure error averaged over every step of
  // one more period of the normal oscillation (2 t_c): velocity Verlet's own energy error
  // oscillates with that period (amplitude ~ (w dt)^2 / 4 of the mode's energy, second order), and
  // the average removes its dependence on the phase at which the run stops.
  const long n = std::lround(std::ceil(40 * tc / s.dt)), n_avg = std::lround(std::ceil(2 * tc / s.dt));
  for (long k = 0; k < n; ++k) s.step();
  double sum = 0;
  for (long k = 0; k < n_avg; ++k) {
    s.step();
    sum += s.kinetic_energy() + s.elastic_energy() + s.dissipated - e0;
  }
  return {std::abs(sum / double(n_avg)) / s.dissipated, s.dissipated, e0};
}

}  // namespace

// The law alone, with prescribed kinematics: a contact slides at constant speed v along x while
// its overlap oscillates, delta(t) = delta0 (1 + sin(W t) / 2), so the Coulomb cap is
// cap(t) = mu kn delta(t). Started at the cap, the spring slides at every step (v kt dt exceeds the
// change of the cap), and the exact dissipation of the continuous model over [0, T] is
//   D = int_0^T cap v dt - (cap(T)^2 - cap(0)^2) / (2 kt).
// The booked energy is that expression with the trapezoidal rule for the integral (error O(dt^2));
// the former booking used the end-of-step cap, a right Riemann sum (error O(dt)).
double booked_minus_exact(double n_steps_per_period, double mu) {
  const double kn = 1e5, kt = kn * 2.0 / 7.0, delta0 = 2e-6, W = 2 * std::numbers::pi / 1e-4;
  const double v = 4 * mu * kn * delta0 * W / kt;  // v kt > 4 max |d cap / dt|: always sliding
  const double T = 2.3e-4, dt = 1e-4 / n_steps_per_period;  // not a whole number of periods
  const long n = std::lround(T / dt);
  const auto delta = [&](double t) { return delta0 * (1 + 0.5 * std::sin(W * t)); };
  FrictionalLaw law(ContactParams{kn, 1.0, 2.0 / 7.0, mu});
  double h[3] = {mu * kn * delta(0) / kt, 0, 0};  // at the cap, resisting +x
  double booked = 0;
  for (long k = 1; k <= n; ++k) {
    ContactKinematics c;
    c.delta = delta(double(k) * dt);
    c.nx = 0, c.ny = 0, c.nz = 1;
    c.vx = v, c.vy = 0, c.vz = 0;  // tangential (normal part 0: no dashpot, e_n = 1 anyway)
    c.cn = 0, c.vn_damp = 0, c.weight = 1;
    double fx, fy, fz, fn, d;
    law.evaluate(c, dt, h, fx, fy, fz, fn, d);
    booked += d;
  }
  const double cap0 = mu * kn * delta(0), capT = mu * kn * delta(T);
  // int_0^T mu kn delta0 (1 + sin(W t)/2) v dt
  const double integral = mu * kn * delta0 * v * (T + 0.5 * (1 - std::cos(W * T)) / W);
  const double exact = integral - (capT * capT - cap0 * cap0) / (2 * kt);
  return (booked - exact) / exact;
}

TEST_SUITE("unit/tradeoff") {
  TEST_CASE("sliding bookkeeping: the booked friction work converges to second order in dt") {
    for (double mu : {0.3, 2.0}) {
      CAPTURE(mu);
      const std::vector<double> steps{20, 40, 80, 160};  // steps per period of the overlap
      std::vector<double> err;
      for (double k : steps) {
        err.push_back(std::abs(booked_minus_exact(k, mu)));
        MESSAGE(k, " steps per period: relative error of the booked dissipation ", err.back());
      }
      for (std::size_t k = 0; k + 1 < steps.size(); ++k) {
        const double order = std::log(err[k] / err[k + 1]) / std::log(steps[k + 1] / steps[k]);
        MESSAGE("observed order ", order);
        CHECK(order > 1.8);  // trapezoidal rule: 2 (the former right Riemann sum: 1)
        CHECK(order < 2.2);
      }
    }
  }

  TEST_CASE("sliding bookkeeping: a pinched sliding grain closes its energy balance (integrator)") {
    // With the midpoint booking what is left is velocity Verlet's own, bounded energy error,
    // (w dt)^2 / 4 of the oscillating modes' energy: here below 1e-6 of the dissipation for the
    // normal mode (1e-7 J against 4.2e-4 J dissipated, w dt <= 0.13) and a few 1e-6 with the
    // stick-slip of mu_p = 2 at the end. Measured: 1.8e-7, 1.4e-7, 7.7e-8 (mu_p = 0.3) and 5.8e-6,
    // 1.2e-6, 6.2e-7 (mu_p = 2) at t_c/25, /50, /100. The former booking left 3.5e-4 ... 9.8e-5 and
    // 5.9e-3 ... 7.8e-4 (first order): the bound 1e-4 separates the two.
    for (double mu : {0.3, 2.0}) {
      CAPTURE(mu);
      for (double x : {0.04, 0.02, 0.01}) {
        const Closure c = pinched_slider(x, mu);
        CAPTURE(x);
        REQUIRE(c.dissipated > 0.5 * c.e0);  // sliding took most of the energy
        MESSAGE("dt/t_c ", x, ": dissipated ", c.dissipated, " J of ", c.e0, " J, closure error ", c.error);
        CHECK(c.error < 1e-4);
      }
    }
  }
}

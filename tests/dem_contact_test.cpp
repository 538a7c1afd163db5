// DEM contact law validation (issue 3, tests 1 and 2): head-on restitution and contact time of the
// linear spring-dashpot against the analytic solution; oblique sphere-wall impacts against the
// impulse relations of the linear model in the sticking and the sliding regime.
#include <doctest/doctest.h>

#include <bit>
#include <cmath>
#include <cstdint>
#include <numbers>
#include <random>

#include "polyshear/dem/contact_law.h"
#include "polyshear/dem/system.h"

// Relative comparison: doctest::Approx adds an absolute scale of 1 by default, which would make
// tolerances on small quantities (seconds, m/s) meaningless.
inline doctest::Approx approx_rel(double v) { return doctest::Approx(v).scale(0.0); }

using namespace polyshear::dem;

namespace {

constexpr double kRho = 2500;

double sphere_mass(double r) { return kRho * 4.0 / 3.0 * std::numbers::pi * r * r * r; }

struct HeadOn {
  double restitution, contact_time, analytic_time;
};

// Two spheres approaching along x with relative speed v0; returns measured e and t_c.
HeadOn head_on(double r1, double r2, double en, double dt_frac) {
  System s;
  const double L = 20 * (r1 + r2);
  s.box = Box{L, L, L, false};
  s.params = ContactParams{1e5, en, 2.0 / 7.0, 0.3};
  const double m1 = sphere_mass(r1), m2 = sphere_mass(r2);
  const double m_eff = 1 / (1 / m1 + 1 / m2);
  const double tc = contact_time(s.params.kn, m_eff, en);
  s.dt = dt_frac * tc;
  s.skin = 0.1 * r1;
  const double gap0 = 0.3 * r1;
  s.p.add(L / 2, L / 2, L / 2, r1, kRho);
  s.p.add(L / 2 + r1 + r2 + gap0, L / 2, L / 2, r2, kRho);
  const double v0 = 0.05;
  // Centre-of-mass frame velocities.
  s.p.vx[0] = v0 * m2 / (m1 + m2);
  s.p.vx[1] = -v0 * m1 / (m1 + m2);
  s.initialise();
  auto gap = [&] {
    double dx = s.p.x[1] - s.p.x[0], dy = 0, dz = 0;
    s.box.minimum_image(dx, dy, dz);
    return dx - r1 - r2;
  };
  double t_start = -1, t_end = -1, g_prev = gap();
  for (int k = 0; k < 100000 && t_end < 0; ++k) {
    s.step();
    const double g = gap();
    if (t_start < 0 && g < 0 && g_prev >= 0) t_start = s.time - s.dt * g / (g - g_prev);
    if (t_start >= 0 && g >= 0 && g_prev < 0) t_end = s.time - s.dt * g / (g - g_prev);
    g_prev = g;
  }
  for (int k = 0; k < 5; ++k) s.step();  // separated: velocities constant
  const double v_after = s.p.vx[1] - s.p.vx[0];
  return {v_after / v0, t_end - t_start, tc};
}

struct Impact {
  double vx, vz, wy;
};

// Sphere of radius R hitting the plane z = 0 with velocity (vt0, 0, -vn0), no spin.
Impact oblique(double en, double mu, double vn0, double vt0, double R, double kn) {
  System s;
  const double L = 40 * R;
  s.box = Box{L, L, L, false};
  s.params = ContactParams{kn, en, 2.0 / 7.0, mu};
  const double m = sphere_mass(R);
  s.dt = 0.02 * contact_time(kn, m, en);
  s.skin = 0.1 * R;
  s.walls.push_back(Wall::plane(0.0, +1));
  s.p.add(L / 2, L / 2, R + 0.01 * R, R, kRho);
  s.p.vx[0] = vt0;
  s.p.vz[0] = -vn0;
  s.initialise();
  bool touched = false;
  for (int k = 0; k < 1000000; ++k) {
    s.step();
    const bool c = s.p.z[0] < R;
    if (c) touched = true;
    if (touched && !c) break;
  }
  s.step();
  REQUIRE(touched);
  return {s.p.vx[0], s.p.vz[0], s.p.wy[0]};
}

// Integral of |F_n| over one contact of the damped linear oscillator (analytic trajectory,
// fine quadrature): delta(t) = v0/wd e^{-xi w0 t} sin(wd t).
double abs_normal_impulse(double kn, double m, double en, double v0) {
  const double xi = damping_ratio(en), w0 = std::sqrt(kn / m), wd = w0 * std::sqrt(1 - xi * xi);
  const double cn = 2 * xi * std::sqrt(m * kn);
  const double tc = std::numbers::pi / wd;
  const int n = 200000;
  double sum = 0;
  for (int q = 0; q < n; ++q) {
    const double t = (q + 0.5) * tc / n;
    const double e = std::exp(-xi * w0 * t);
    const double d = v0 / wd * e * std::sin(wd * t);
    const double dd = v0 / wd * e * (wd * std::cos(wd * t) - xi * w0 * std::sin(wd * t));
    sum += std::abs(kn * d + cn * dd);
  }
  return sum * tc / n;
}

}  // namespace

TEST_SUITE("unit/dem") {
  TEST_CASE("damping ratio inverts the restitution of the linear spring-dashpot") {
    for (double en : {0.1, 0.5, 0.9, 0.99, 1.0}) {
      const double xi = damping_ratio(en);
      // en = exp(-pi xi / sqrt(1 - xi^2))
      CHECK(std::exp(-std::numbers::pi * xi / std::sqrt(1 - xi * xi)) == approx_rel(en).epsilon(1e-12));
    }
  }

  TEST_CASE("test 1: head-on restitution within 0.5% and contact time within 1%, equal and 10:1") {
    for (double ratio : {1.0, 10.0}) {
      for (double en : {0.1, 0.5, 0.9, 0.99}) {
        CAPTURE(ratio);
        CAPTURE(en);
        const auto h = head_on(0.002, 0.002 * ratio, en, 0.02);
        CHECK(h.restitution == approx_rel(en).epsilon(0.005));
        CHECK(h.contact_time == approx_rel(h.analytic_time).epsilon(0.01));
      }
    }
  }

  TEST_CASE("test 2: oblique sphere-wall impact, sticking regime (en = 1, tangential reversal)") {
    // With kt/kn = 2/7 the tangential oscillator of a sphere (effective mass 2m/7) has the
    // normal frequency; the ratio Ft/Fn = (2/7) vt0/vn0 is constant, so for vt0/vn0 < 3.5 mu the
    // contact sticks throughout and the contact-point velocity reverses: vx' = 3/7 vt0,
    // R wy' = 10/7 vt0, vz' = vn0.
    const double R = 0.005, kn = 1e6, vn0 = 0.1;
    for (double mu : {1e-4, 0.3, 0.9}) {
      CAPTURE(mu);
      const double vt0 = 0.5 * 3.5 * mu * vn0;
      const auto r = oblique(1.0, mu, vn0, vt0, R, kn);
      CHECK(r.vz == approx_rel(vn0).epsilon(1e-3));
      CHECK(r.vx == approx_rel(3.0 / 7.0 * vt0).epsilon(0.01));
      CHECK(R * r.wy == approx_rel(10.0 / 7.0 * vt0).epsilon(0.01));
    }
  }

  TEST_CASE("test 2: oblique sphere-wall impact, sliding regime (tangential impulse mu int|Fn|)") {
    // Gross sliding throughout (vt0 ten times the no-reversal threshold 3.5 mu (1+en) vn0):
    // J_t = mu int |F_n| dt, so vx' = vt0 - J_t/m and R wy' = 5/2 J_t/m; vz' = en vn0.
    const double R = 0.005, kn = 1e6, vn0 = 0.1, en = 0.5;
    const double m = sphere_mass(R);
    for (double mu : {1e-4, 0.3, 0.9}) {
      CAPTURE(mu);
      const double vt0 = std::max(10 * 3.5 * mu * (1 + en) * vn0, 1e-3);
      const auto r = oblique(en, mu, vn0, vt0, R, kn);
      const double jt = mu * abs_normal_impulse(kn, m, en, vn0) / m;
      CHECK(r.vz == approx_rel(en * vn0).epsilon(0.005));
      CHECK((vt0 - r.vx) == approx_rel(jt).epsilon(0.01));
      CHECK(R * r.wy == approx_rel(2.5 * jt).epsilon(0.01));
    }
  }

  TEST_CASE("frictionless limit: no tangential impulse at all") {
    const auto r = oblique(0.5, 0.0, 0.1, 0.5, 0.005, 1e6);
    CHECK(r.vx == 0.5);
    CHECK(r.wy == 0.0);
  }
}

// The pair loop evaluates the contacts of a batch with the element-wise law (evaluate_batch,
// vectorised in the default -march=native build): every lane must carry evaluate()'s bits, so that
// the trajectory does not depend on the instruction set. The lanes cover the branches of
// evaluate(): no history, history along the normal (nothing to rotate), sticking and sliding,
// the dashpot weight between 0 and 1, and lanes of other kinds, which must keep their values.
namespace {
template <class Law>
void check_batch_bitwise(const Law& law, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const double dt = 1e-5;
  ContactBatch b{};
  ContactKinematics cs[kContactBatch];
  double hs[kContactBatch][3];
  for (std::size_t l = 0; l < kContactBatch; ++l) {
    ContactKinematics& c = cs[l];
    double nx = u(rng), ny = u(rng), nz = u(rng);
    const double nn = std::sqrt(nx * nx + ny * ny + nz * nz);
    c.nx = nx / nn, c.ny = ny / nn, c.nz = nz / nn;
    c.delta = 1e-5 * (1.0 + u(rng));
    c.vx = 0.1 * u(rng), c.vy = 0.1 * u(rng), c.vz = 0.1 * u(rng);
    c.cn = 50.0 * (1.5 + u(rng)), c.vn_damp = 0.1 * u(rng);
    c.weight = l % 5 == 0 ? 0.5 + 0.5 * u(rng) : 1.0;
    // The stored spring: zero, along the normal (p2 = 0), small (sticks) or large (slides).
    const double scale = (l % 4 == 0) ? 0.0 : (l % 4 == 1 ? 1e-7 : 1e-4);
    double* h = hs[l];
    if (l % 7 == 3) h[0] = 1e-6 * c.nx, h[1] = 1e-6 * c.ny, h[2] = 1e-6 * c.nz;
    else h[0] = scale * u(rng), h[1] = scale * u(rng), h[2] = scale * u(rng);
    b.set(l, c);
    b.hx[l] = h[0], b.hy[l] = h[1], b.hz[l] = h[2];
    b.kind[l] = l % 9 == 8 ? 1 : 2;
    if (b.kind[l] != 2) b.fx[l] = b.fy[l] = b.fz[l] = b.diss[l] = b.cx[l] = b.cy[l] = b.cz[l] = 42.0;
  }
  const std::size_t n = kContactBatch - 3;  // the last lanes are not part of the batch
  for (std::size_t l = n; l < kContactBatch; ++l) b.fx[l] = 7.0;
  law.evaluate_batch(b, n, dt);
  int sliding = 0, sticking = 0;
  auto same = [](double a, double e) { return std::bit_cast<std::uint64_t>(a) == std::bit_cast<std::uint64_t>(e); };
  for (std::size_t l = 0; l < kContactBatch; ++l) {
    CAPTURE(l);
    if (l >= n || b.kind[l] != 2) {
      CHECK(b.fx[l] == (l >= n ? 7.0 : 42.0));
      if (l < n) CHECK(b.diss[l] == 42.0);
      if constexpr (Law::kHistory) CHECK(same(b.hx[l], hs[l][0]));
      continue;
    }
    double h[3] = {hs[l][0], hs[l][1], hs[l][2]}, fx, fy, fz, fn, d;
    law.evaluate(cs[l], dt, h, fx, fy, fz, fn, d);
    CHECK(same(b.fx[l], fx));
    CHECK(same(b.fy[l], fy));
    CHECK(same(b.fz[l], fz));
    CHECK(same(b.diss[l], d));
    if constexpr (Law::kHistory) {
      CHECK(same(b.hx[l], h[0]));
      CHECK(same(b.hy[l], h[1]));
      CHECK(same(b.hz[l], h[2]));
      const ContactKinematics& c = cs[l];
      CHECK(same(b.cx[l], c.ny * fz - c.nz * fy));
      CHECK(same(b.cy[l], c.nz * fx - c.nx * fz));
      CHECK(same(b.cz[l], c.nx * fy - c.ny * fx));
      const double ht2 = h[0] * h[0] + h[1] * h[1] + h[2] * h[2];
      (law.kt * std::sqrt(ht2) < law.mu * std::abs(fn) * (1 - 1e-12) ? sticking : sliding) += 1;
    }
  }
  if constexpr (Law::kHistory) {
    CHECK(sliding > 10);  // both regimes are exercised
    CHECK(sticking > 10);
  }
}
}  // namespace

TEST_SUITE("dem/contact") {
  TEST_CASE("the batched contact law gives evaluate()'s bits in every lane (frictional, frictionless)") {
    ContactParams p;
    p.kn = 1e5;
    for (std::uint64_t seed : {1u, 2u, 3u}) {
      check_batch_bitwise(FrictionalLaw(p), seed);
      check_batch_bitwise(FrictionlessLaw(p), seed);
    }
  }
}

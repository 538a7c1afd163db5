// DEM system validation (issue 3, tests 3 and 4): momentum and energy conservation in a periodic
// box, the hierarchical-grid neighbour search against brute force (10:1 sizes, periodic images,
// sawtooth teeth), history surviving neighbour rebuilds, and bitwise determinism.
#include <doctest/doctest.h>

#include <cmath>
#include <limits>
#include <string>
#include <numbers>
#include <sstream>
#include <tuple>
#include <vector>

#include "polyshear/core/errors.h"
#include "polyshear/core/rng.h"
#include "polyshear/dem/system.h"

// Relative comparison: doctest::Approx adds an absolute scale of 1 by default, which would make
// tolerances on small quantities (seconds, m/s) meaningless.
inline doctest::Approx approx_rel(double v) { return doctest::Approx(v).scale(0.0); }

using namespace polyshear;
using namespace polyshear::dem;

namespace {

// Random non-overlapping spheres (radii in [rmin, rmax], ~ r^-3 number pdf) in a fully periodic
// box at a given solid fraction, with random velocities.
System gas(int n, double rmin, double rmax, double phi, double en, double mu, std::uint64_t seed,
           double skin_frac = 0.2) {
  Rng rng(seed);
  std::vector<double> r(static_cast<std::size_t>(n));
  double vol = 0;
  for (auto& x : r) {
    // inverse CDF of p(r) ~ r^-3 on [rmin, rmax]
    const double u = rng.uniform();
    x = 1.0 / std::sqrt(1.0 / (rmin * rmin) - u * (1.0 / (rmin * rmin) - 1.0 / (rmax * rmax)));
    vol += 4.0 / 3.0 * std::numbers::pi * x * x * x;
  }
  std::sort(r.rbegin(), r.rend());
  System s;
  double L = std::cbrt(vol / phi);
  L = std::max(L, 4.5 * (2 * rmax + std::max(1.0, skin_frac) * rmin));
  s.box = Box{L, L, L, true};
  s.params = ContactParams{1e4, en, 2.0 / 7.0, mu};
  const double m_min = 2500 * 4.0 / 3.0 * std::numbers::pi * rmin * rmin * rmin;
  s.dt = 0.02 * contact_time(s.params.kn, 0.5 * m_min, en);
  s.skin = skin_frac * rmin;
  for (double ri : r) {
    for (int attempt = 0;; ++attempt) {
      REQUIRE(attempt < 100000);
      const double x = rng.uniform() * L, y = rng.uniform() * L, z = rng.uniform() * L;
      bool ok = true;
      for (std::size_t j = 0; j < s.p.size() && ok; ++j) {
        double dx = s.p.x[j] - x, dy = s.p.y[j] - y, dz = s.p.z[j] - z;
        s.box.minimum_image(dx, dy, dz);
        const double c = s.p.radius[j] + ri;
        ok = dx * dx + dy * dy + dz * dz > c * c;
      }
      if (ok) {
        s.p.add(x, y, z, ri, 2500);
        break;
      }
    }
  }
  for (std::size_t i = 0; i < s.p.size(); ++i) {
    s.p.vx[i] = rng.uniform() - 0.5, s.p.vy[i] = rng.uniform() - 0.5, s.p.vz[i] = rng.uniform() - 0.5;
    s.p.wx[i] = (rng.uniform() - 0.5) / s.p.radius[i];
  }
  s.initialise();
  return s;
}

std::vector<std::pair<int, int>> as_pairs(const PairList& l) {
  std::vector<std::pair<int, int>> v;
  for (std::size_t i = 0; i + 1 < l.start.size(); ++i)
    for (int k = l.start[i]; k < l.start[i + 1]; ++k) v.emplace_back(int(i), l.j[std::size_t(k)]);
  return v;
}

}  // namespace

TEST_SUITE("unit/dem") {
  TEST_CASE("test 3: linear momentum conserved to round-off in a periodic box (frictional, dissipative)") {
    System s = gas(120, 0.001, 0.004, 0.35, 0.5, 0.3, 7);
    auto momentum = [&](double& px, double& py, double& pz, double& scale) {
      px = py = pz = scale = 0;
      for (std::size_t i = 0; i < s.p.size(); ++i) {
        px += s.p.mass[i] * s.p.vx[i], py += s.p.mass[i] * s.p.vy[i], pz += s.p.mass[i] * s.p.vz[i];
        scale += s.p.mass[i] * std::sqrt(s.p.vx[i] * s.p.vx[i] + s.p.vy[i] * s.p.vy[i] + s.p.vz[i] * s.p.vz[i]);
      }
    };
    double px0, py0, pz0, sc0;
    momentum(px0, py0, pz0, sc0);
    std::size_t contacts = 0;
    for (int k = 0; k < 20000; ++k) {
      s.step();
      if (k % 1000 == 0) contacts += s.contacts().size();
    }
    double px, py, pz, sc;
    momentum(px, py, pz, sc);
    CHECK(contacts > 0);                  // collisions did happen
    CHECK(sc < 0.9 * sc0);                // ... and dissipated energy
    CHECK(std::abs(px - px0) < 1e-12 * sc0);
    CHECK(std::abs(py - py0) < 1e-12 * sc0);
    CHECK(std::abs(pz - pz0) < 1e-12 * sc0);
  }

  TEST_CASE("test 3: with en = 1 and mu = 0 the total energy is conserved within 1e-4 over 1e5 steps") {
    // dt = t_c/100 (at the default t_c/50 the largest deviation is 9e-5: the O(dt^2) energy
    // oscillation of velocity Verlet during contacts, bounded, no drift).
    System s = gas(60, 0.002, 0.004, 0.3, 1.0, 0.0, 11);
    s.dt *= 0.5;
    const double e0 = s.kinetic_energy() + s.elastic_energy();
    double worst = 0;
    std::size_t collisions = 0;
    for (int k = 0; k < 100000; ++k) {
      s.step();
      if (k % 100 == 0) {
        const double e = s.kinetic_energy() + s.elastic_energy();
        worst = std::max(worst, std::abs(e - e0) / e0);
        collisions += s.contacts().size();
      }
    }
    CAPTURE(worst);
    CHECK(collisions > 100);
    CHECK(worst < 1e-4);
  }

  TEST_CASE("test 4: hierarchical grid finds exactly the brute-force pairs (10:1, periodic)") {
    for (bool periodic_z : {true, false}) {
      Rng rng(3);
      Particles p;
      const double L = 0.2;
      for (int i = 0; i < 3000; ++i) {
        const double u = rng.uniform();
        const double r = 0.001 * std::pow(10.0, u * u);  // radii in [1, 10] mm, mostly small
        p.add(rng.uniform() * L, rng.uniform() * L, rng.uniform() * (periodic_z ? L : 0.7 * L), r, 2500);
      }
      // a few grains straddling the periodic boundaries
      p.add(1e-6, 0.5 * L, 0.05, 0.01, 2500);
      p.add(L - 1e-6, L - 1e-6, 0.06, 0.001, 2500);
      Box box{L, L, L, periodic_z};
      for (double skin : {0.0, 0.0002, 0.002}) {
        PairList a, b;
        build_pairs(p, box, skin, a);
        build_pairs_brute_force(p, box, skin, b);
        CAPTURE(skin);
        CHECK(a.size() > 500);
        CHECK(as_pairs(a) == as_pairs(b));
      }
    }
  }

  TEST_CASE("test 4: the local tooth search finds exactly the brute-force wall contacts") {
    Rng rng(5);
    const double lx = 0.1;
    for (double apex : {0.5, 0.3, 1.0}) {
      for (int side : {+1, -1}) {
        Wall w = Wall::sawtooth(0.05, side, 0.02, 0.01, 5, apex);
        w.x_offset = 0.0371;
        std::size_t found = 0, vertex = 0;
        for (int q = 0; q < 20000; ++q) {
          const double r = 0.001 + 0.009 * rng.uniform();
          const double x = rng.uniform() * lx;
          const double z = 0.05 + side * (0.0005 + rng.uniform() * 0.02);
          std::vector<WallTouch> a, b;
          touching_features(w, x, z, r, lx, a);
          touching_features_brute_force(w, x, z, r, lx, b);
          REQUIRE(a.size() == b.size());
          for (std::size_t k = 0; k < a.size(); ++k) {
            CHECK(a[k].feature == b[k].feature);
            CHECK(std::abs(a[k].delta - b[k].delta) < 1e-15);  // m; rounding of the images only
            vertex += a[k].feature % w.features_per_period() >= 2;
          }
          found += a.size();
        }
        CHECK(found > 1000);
        CHECK(vertex > 10);  // tooth edges were touched too
      }
    }
  }

  TEST_CASE("tooth geometry: a sphere resting in a valley touches both faces, none of the edges") {
    // Isosceles teeth of length 2 and height 1 (faces at 45 degrees); sphere of radius 0.5 centred
    // above the valley at x = 0 (period 2): both faces at distance (h)/sqrt(2) for centre height h.
    Wall w = Wall::sawtooth(0.0, +1, 2.0, 1.0, 3, 0.5);
    std::vector<WallTouch> t;
    const double h = 0.6;  // distance to each face 0.6/sqrt2 = 0.4243 < 0.5
    touching_features(w, 0.0, h, 0.5, 6.0, t);
    REQUIRE(t.size() == 2);
    for (const auto& c : t) CHECK(c.delta == approx_rel(0.5 - h / std::sqrt(2.0)));
    t.clear();
    touching_features(w, 1.0, 1.3, 0.5, 6.0, t);  // above a tip: only the edge
    REQUIRE(t.size() == 1);
    CHECK(t[0].feature % w.features_per_period() == 3);  // vertex 1 = apex
    CHECK(t[0].delta == approx_rel(0.2));
    CHECK(t[0].nz == approx_rel(-1.0));
  }

  TEST_CASE("contact history survives rebuilds: trajectories do not depend on the skin, bitwise") {
    System a = gas(80, 0.001, 0.005, 0.45, 0.5, 0.5, 21, 0.05);
    System b = gas(80, 0.001, 0.005, 0.45, 0.5, 0.5, 21, 1.0);
    for (int k = 0; k < 4000; ++k) a.step(), b.step();
    CHECK(a.rebuilds > 2 * b.rebuilds);  // the small skin rebuilt far more often
    bool same = true;
    for (std::size_t i = 0; i < a.p.size(); ++i)
      same = same && a.p.x[i] == b.p.x[i] && a.p.vz[i] == b.p.vz[i] && a.p.wy[i] == b.p.wy[i];
    CHECK(same);
  }

  TEST_CASE("save/load continues bitwise") {
    System a = gas(60, 0.001, 0.004, 0.4, 0.5, 0.3, 9);
    for (int k = 0; k < 500; ++k) a.step();
    std::stringstream ss;
    a.save(ss);
    System b;
    b.load(ss);
    for (int k = 0; k < 1500; ++k) a.step(), b.step();
    bool same = true;
    for (std::size_t i = 0; i < a.p.size(); ++i) same = same && a.p.x[i] == b.p.x[i] && a.p.wz[i] == b.p.wz[i];
    CHECK(same);
    CHECK(a.rebuilds == b.rebuilds);
  }
}

TEST_SUITE("unit/dem") {
  TEST_CASE("blow-up: an overlap beyond half the smaller radius stops with step, particles and quantity") {
    System s;
    s.box = Box{0.1, 0.1, 0.1, false};
    s.params = ContactParams{1e3, 0.5, 2.0 / 7.0, 0.3};
    s.p.add(0.05, 0.05, 0.05, 0.002, 2500);
    s.p.add(0.0545, 0.05, 0.05, 0.002, 2500);
    s.p.vx[0] = 50;  // absurd speed for this stiffness
    s.dt = 1e-5;
    s.skin = 0.001;
    s.initialise();
    std::string msg;
    try {
      for (int k = 0; k < 100000; ++k) s.step();
    } catch (const RuntimeFailure& e) {
      msg = e.what();
    }
    CHECK(msg.find("step ") != std::string::npos);
    CHECK(msg.find("particles 0 and 1") != std::string::npos);
    CHECK(msg.find("overlap") != std::string::npos);
  }

  TEST_CASE("blow-up: a non-finite velocity or a grain through a wall is reported") {
    System s;
    s.box = Box{0.1, 0.1, 0.1, false};
    s.params = ContactParams{1e3, 0.5, 2.0 / 7.0, 0.3};
    s.walls.push_back(Wall::plane(0.0, +1));
    s.p.add(0.05, 0.05, 0.01, 0.002, 2500);
    s.p.add(0.02, 0.05, 0.05, 0.002, 2500);
    s.dt = 1e-4;
    s.skin = 0.001;
    s.initialise();
    s.p.vz[1] = std::numeric_limits<double>::quiet_NaN();
    try {
      s.step();
      FAIL("no failure");
    } catch (const RuntimeFailure& e) {
      CHECK(std::string(e.what()).find("particle 1: velocity is not finite") != std::string::npos);
    }
    s.p.vz[1] = 0;
    s.p.z[0] = -0.001;  // centre below the wall
    try {
      s.step();
      FAIL("no failure");
    } catch (const RuntimeFailure& e) {
      CHECK(std::string(e.what()).find("particle 0: position") != std::string::npos);
    }
  }
}

TEST_SUITE("unit/dem") {
  TEST_CASE("test 5 inputs: a hand-built static column gives the hand-computed contact list and stress") {
    // Two spheres (r = 5 mm) stacked on z between two flat walls, every contact overlapped by
    // delta = 10 um, at rest: each contact carries kn delta along z. With the branch vectors of the
    // contact list, -(1/V) sum f (x) l gives sigma_zz = kn delta (2 a_w + 2 a) / V where a_w = r -
    // delta is the wall arm and 2 a = 2r - delta the grain-grain branch; all other components 0.
    const double r = 0.005, delta = 1e-5, kn = 1e4, L = 0.03;
    System s;
    s.box = Box{L, L, 1.0, false};
    s.params = ContactParams{kn, 0.5, 2.0 / 7.0, 0.3};
    s.walls.push_back(Wall::plane(0.0, +1));
    const double z0 = r - delta, z1 = z0 + 2 * r - delta, ztop = z1 + r - delta;
    s.walls.push_back(Wall::plane(ztop, -1));
    s.p.add(0.01, 0.01, z0, r, 2500);
    s.p.add(0.01, 0.01, z1, r, 2500);
    s.dt = 1e-6;
    s.skin = 1e-4;
    s.initialise();
    const ContactSet c = s.contacts();
    REQUIRE(c.size() == 3);
    double szz = 0, sxz = 0, sxx = 0;
    for (std::size_t q = 0; q < c.size(); ++q) {
      CHECK(c.overlap[q] == approx_rel(delta).epsilon(1e-6));
      CHECK(std::abs(c.fz[q]) == approx_rel(kn * delta).epsilon(1e-6));
      CHECK(c.fx[q] == 0.0);
      szz -= c.fz[q] * c.lz[q];
      sxz -= c.fx[q] * c.lz[q];
      sxx -= c.fx[q] * c.lx[q];
    }
    // pair (0,1): force on 0 points down, branch up; wall contacts: branch to the contact point.
    CHECK(c.i[0] == 0);
    CHECK(c.j[0] == 1);
    CHECK(c.lz[0] == approx_rel(2 * r - delta));
    CHECK(c.j[1] == -1);
    CHECK(c.wall[1] == 0);
    CHECK(c.lz[1] == approx_rel(-(r - delta)));
    CHECK(c.wall[2] == 1);
    CHECK(c.lz[2] == approx_rel(r - delta));
    const double V = L * L * ztop;
    CHECK(szz / V == approx_rel(kn * delta * (2 * (r - delta) + (2 * r - delta)) / V).epsilon(1e-9));
    CHECK(sxz == 0.0);
    CHECK(sxx == 0.0);
    // The plates carry the column load.
    CHECK(s.walls[0].fz == approx_rel(-kn * delta));
    CHECK(s.walls[1].fz == approx_rel(kn * delta));
  }
}

TEST_SUITE("unit/dem") {
  TEST_CASE("energy balance: kinetic + elastic + dissipated is conserved (dashpots and sliding)") {
    for (double mu : {0.0, 0.3}) {
      CAPTURE(mu);
      System s = gas(100, 0.002, 0.004, 0.35, 0.5, mu, 17);
      const double e0 = s.kinetic_energy() + s.elastic_energy();
      for (int k = 0; k < 20000; ++k) s.step();
      const double e = s.kinetic_energy() + s.elastic_energy();
      CHECK(s.dissipated > 0.3 * e0);  // most of the energy went
      // Closure is limited by the O(dt^2) error of velocity Verlet on the springs: 0.02 % without
      // friction, 0.4 % with sliding contacts, at dt = t_c/50.
      CHECK((e + s.dissipated) == approx_rel(e0).epsilon(1e-2));
    }
  }

  TEST_CASE("energy balance: a contact that opens books the spring energy it still holds") {
    // Strong damping and friction: at release the dashpot's tensile force keeps the Coulomb cap
    // open, so a separating contact can still hold a stretched tangential spring. The model drops
    // that spring; its energy must be booked as dissipated, or the closure error stays at a few
    // per cent whatever the time step (it was 3 % in a sheared cell at mu_p = 0.9, e_n = 0.1).
    // With the booking, the closure error is that of the integrator and shrinks with dt (first
    // order in gamma dt for the dashpot, tests/tradeoff_dashpot_test.cpp): a factor 8 in dt must
    // shrink it by clearly more than 2.5. (Measured: 4.7e-4 at dt/2, 9.0e-5 at dt/16; at dt itself
    // 3.8e-4, a second-order term of the dashpot velocity partly cancelling the first-order one.)
    double err[2];
    for (int r = 0; r < 2; ++r) {
      const int sub = r == 0 ? 2 : 16;
      System s = gas(100, 0.002, 0.004, 0.35, 0.1, 0.9, 17);
      s.dt /= sub;
      const double e0 = s.kinetic_energy() + s.elastic_energy();
      for (int k = 0; k < 20000 * sub; ++k) s.step();
      const double e = s.kinetic_energy() + s.elastic_energy();
      REQUIRE(s.dissipated > 0.3 * e0);
      err[r] = std::abs(e + s.dissipated - e0) / s.dissipated;
    }
    MESSAGE("closure error / dissipated: dt/2 " << err[0] << ", dt/16 " << err[1]);
    CHECK(err[1] < err[0] / 2.5);
  }
}

// DEM system validation (issue 3, tests 3 and 4): momentum and energy conservation in a periodic
// box, the hierarchical-grid neighbour search against brute force (10:1 sizes, periodic images,
// sawtooth teeth), history surviving neighbour rebuilds, and bitwise determinism.
#include <doctest/doctest.h>

#include <algorithm>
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

  TEST_CASE("test 4: hierarchical grid in small periodic boxes (2 to 6 cells of the largest level per side) finds exactly the brute-force pairs") {
    // In a box of 3 cells per side (e.g. 1000 grains of the 10:1 benchmark mix), the z range of
    // some large grains covers every layer of their level and that of others does not; the rule
    // that decides which of two same-level grains lists their pair must not depend on that (it
    // did: a 1000-grain Lees-Edwards preparation lost a touching pair of large grains, which then
    // passed through each other; twenty-fourth session).
    Rng rng(11);
    int boxes = 0;
    for (double cells : {2.05, 2.5, 2.99, 3.0, 3.3, 3.7, 3.99, 4.0, 4.4, 4.9, 5.0, 5.6, 6.2}) {
      for (int rep = 0; rep < 6; ++rep) {
        const double rmax = 0.05, skin = rep % 2 ? 0.001 : 0.0;
        const double L = cells * (2 * rmax + skin);
        Particles p;
        const int n = static_cast<int>((150 + 40 * rep) * std::pow(cells / 3, 3));
        for (int i = 0; i < n; ++i) {
          // radii in [0.1, 1] r_max, number pdf ~ r^-2 (the benchmark's D3 law): every level
          const double r = 0.1 * rmax / (1 - 0.9 * rng.uniform());
          p.add(rng.uniform() * L, rng.uniform() * L, rng.uniform() * L, std::min(r, rmax), 2500);
        }
        p.add(0.5 * L, 0.5 * L, 0.5 * L, rmax, 2500);  // the largest radius, always
        for (bool le : {false, true}) {
          Box box{L, L, L, true};
          if (le) box.lees_edwards = true, box.le_offset = rng.uniform() * L;
          PairList a, b;
          build_pairs(p, box, skin, a);
          build_pairs_brute_force(p, box, skin, b);
          CAPTURE(cells);
          CAPTURE(rep);
          CAPTURE(le);
          CHECK(a.size() > 10);
          CHECK(as_pairs(a) == as_pairs(b));
          ++boxes;
        }
      }
    }
    CHECK(boxes == 13 * 6 * 2);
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
  TEST_CASE("contact_pieces: the pieces, in order, are contacts(); none is larger than asked") {
    auto same = [](const ContactSet& a, const ContactSet& b) {
      return a.i == b.i && a.j == b.j && a.wall == b.wall && a.fx == b.fx && a.fy == b.fy &&
             a.fz == b.fz && a.lx == b.lx && a.ly == b.ly && a.lz == b.lz && a.overlap == b.overlap;
    };
    auto append = [](ContactSet& a, const ContactSet& b) {
      a.i.insert(a.i.end(), b.i.begin(), b.i.end()), a.j.insert(a.j.end(), b.j.begin(), b.j.end());
      a.wall.insert(a.wall.end(), b.wall.begin(), b.wall.end());
      for (auto [x, y] : {std::pair{&a.fx, &b.fx}, {&a.fy, &b.fy}, {&a.fz, &b.fz}, {&a.lx, &b.lx},
                          {&a.ly, &b.ly}, {&a.lz, &b.lz}, {&a.overlap, &b.overlap}})
        x->insert(x->end(), y->begin(), y->end());
    };
    // A dense gas (many grain contacts) and a column between two plates (wall contacts last).
    System g = gas(1000, 0.002, 0.004, 0.45, 0.5, 0.3, 5);
    g.run(400);
    System c;
    {
      const double r = 0.005, delta = 1e-5;
      c.box = Box{0.03, 0.03, 1.0, false};
      c.params = ContactParams{1e4, 0.5, 2.0 / 7.0, 0.3};
      c.walls.push_back(Wall::plane(0.0, +1));
      c.walls.push_back(Wall::plane(4 * r - 3 * delta, -1));
      c.p.add(0.01, 0.01, r - delta, r, 2500);
      c.p.add(0.01, 0.01, 3 * r - 2 * delta, r, 2500);
      c.dt = 1e-6, c.skin = 1e-4;
      c.initialise();
    }
    for (const System* s : {&g, &c}) {
      const ContactSet all = s->contacts();
      const System::ContactCount n = s->contact_count();
      CHECK(n.pairs + n.walls == all.size());
      CHECK(n.walls == static_cast<std::size_t>(std::count_if(all.wall.begin(), all.wall.end(), [](int w) { return w >= 0; })));
      REQUIRE(all.size() >= (s == &g ? 30u : 3u));
      for (std::size_t piece : {std::size_t(1), std::size_t(2), std::size_t(7), all.size() - 1, all.size(), 4 * all.size()}) {
        CAPTURE(piece);
        ContactSet buf, joined;
        std::size_t calls = 0, largest = 0;
        s->contact_pieces(buf, piece, [&](const ContactSet& q) {
          ++calls, largest = std::max(largest, q.size());
          append(joined, q);
        });
        CHECK(same(joined, all));
        CHECK(largest <= piece);
        CHECK(calls == (all.size() + piece - 1) / piece);
      }
      ContactSet buf;
      CHECK_THROWS(s->contact_pieces(buf, 0, [](const ContactSet&) {}));
    }
  }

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

namespace {
// gas() sheared by Lees-Edwards images at `rate` (1/s), every grain at rest in the affine flow
// (vx = rate z, no other motion; its first collisions come from the shear alone) except, if
// `rattlers`, six grains with an extra (3, -1, 4) m/s (through the Lees-Edwards boundary).
System sheared_gas(double rate, double skin_frac, int partial, bool rattlers = false) {
  System s = gas(300, 0.001, 0.002, 0.3, 0.5, 0.5, 31, skin_frac);
  s.box.lees_edwards = true;
  s.box.le_velocity = rate * s.box.lz;
  for (std::size_t i = 0; i < s.p.size(); ++i) {
    s.p.vx[i] = rate * s.p.z[i], s.p.vy[i] = 0, s.p.vz[i] = 0;
    s.p.wx[i] = 0;
  }
  if (rattlers)
    for (std::size_t i : {7u, 50u, 111u, 160u, 222u, 290u}) s.p.vx[i] += 3, s.p.vy[i] = -1, s.p.vz[i] = 4;
  s.partial_rebuild_max = partial;
  return s;
}
// The list's promise (System::list_bound): every pair within r_i + r_j + skin - list_bound() is
// listed (brute force over all pairs, the minimum image; 1e-12 m for rounding).
bool list_covers(const System& s) {
  const PairList& l = s.pair_list();
  const auto& p = s.p;
  for (std::size_t i = 0; i < p.size(); ++i)
    for (std::size_t j = i + 1; j < p.size(); ++j) {
      double dx = p.x[j] - p.x[i], dy = p.y[j] - p.y[i], dz = p.z[j] - p.z[i];
      s.box.minimum_image(dx, dy, dz);
      const double reach = p.radius[i] + p.radius[j] + s.skin - s.list_bound() - 1e-12;
      if (dx * dx + dy * dy + dz * dz >= reach * reach) continue;
      const auto row = l.j.begin() + l.start[i], row_end = l.j.begin() + l.start[i + 1];
      if (!std::binary_search(row, row_end, static_cast<int>(j))) return false;
    }
  return true;
}
// An empty Lees-Edwards box sheared at `rate` (1/s), with gas()'s contact parameters.
System empty_le(double lx, double ly, double lz, double rate) {
  System s;
  s.box = Box{lx, ly, lz, true};
  s.box.lees_edwards = true;
  s.box.le_velocity = rate * lz;
  s.params = ContactParams{1e4, 0.5, 2.0 / 7.0, 0.5};
  return s;
}
bool same_grains(const System& a, const System& b) {
  bool same = a.dissipated == b.dissipated && a.p.size() == b.p.size();
  for (std::size_t i = 0; same && i < a.p.size(); ++i)
    same = a.p.x[i] == b.p.x[i] && a.p.y[i] == b.p.y[i] && a.p.z[i] == b.p.z[i] && a.p.vx[i] == b.p.vx[i] &&
           a.p.vz[i] == b.p.vz[i] && a.p.wy[i] == b.p.wy[i];
  return same;
}
}  // namespace

TEST_SUITE("unit/dem") {
  // The list check measures displacements relative to the affine flow of the Lees-Edwards
  // strain since the last full build (System::step_impl, Box::le_strain).
  TEST_CASE("Lees-Edwards list check: grains moving with the affine flow rebuild only as the strain term requires") {
    // A column of ten grains 10 mm apart in z (radius 4 mm: they never touch, not even across the
    // Lees-Edwards boundary), streaming at vx = rate z. The list may only be rebuilt when
    // 2 s r_max reaches the skin: every ceil(skin / (2 r_max rate dt)) = 625 steps, i.e. 3 times
    // in 2000 steps. (Measured in the lab frame, the top grain moves 0.04 skin per step.)
    const double rate = 100, dt = 1e-6, r = 0.004, lz = 0.1;
    System s = empty_le(0.02, 0.02, lz, rate);
    Rng rng(5);
    for (int k = 0; k < 10; ++k) s.p.add(0.02 * rng.uniform(), 0.02 * rng.uniform(), (k + 0.5) * 0.01, r, 2500);
    for (std::size_t i = 0; i < s.p.size(); ++i) s.p.vx[i] = rate * s.p.z[i];
    s.dt = dt;
    s.skin = 0.0005;
    s.initialise();
    const auto r0 = s.rebuilds;
    for (int k = 0; k < 2000; ++k) s.step();
    CHECK(s.rebuilds - r0 == 3);
    CHECK(s.contacts().size() == 0);
    CHECK(rate * (9.5 * 0.01) * dt * 2000 > 30 * s.skin);  // the streaming distance of the top grain
  }

  TEST_CASE("Lees-Edwards list check: two grains at rest in the affine flow collide, whatever the skin") {
    // B, 6 mm above A and 8 mm behind it in x (gap 2 mm), catches up at rate * 6 mm = 0.6 m/s and
    // hits it (contact at |dx| < 5.3 mm) after ~450 steps. With a skin of 0.5 mm the pair is not
    // in the first list, and no grain moves relative to the flow before the collision, so only
    // the strain term of the check (2 s r_max) can bring the pair into the list in time; with a
    // skin of 4 mm it is listed from the start.
    auto pair = [](double skin) {
      System s = empty_le(0.1, 0.05, 0.03, 100);
      s.p.add(0.03, 0.025, 0.012, 0.004, 2500);
      s.p.add(0.022, 0.025, 0.018, 0.004, 2500);
      for (std::size_t i = 0; i < 2; ++i) s.p.vx[i] = 100 * s.p.z[i];
      s.dt = 1e-5;
      s.skin = skin;
      s.initialise();
      CHECK(s.pair_list().size() == (skin > 0.002 ? 1u : 0u));
      for (int k = 0; k < 1500; ++k) s.step();
      return s;
    };
    const System a = pair(0.0005), b = pair(0.004);
    CHECK(a.dissipated > 0);
    CHECK(std::abs(a.p.z[1] - 0.018) > 1e-4);  // deflected
    CHECK(a.rebuilds > 5 * b.rebuilds);
    CHECK(same_grains(a, b));
  }

  TEST_CASE("Lees-Edwards list check: a grain through the boundary keeps its displacement; a partial rebuild across it lists its pairs") {
    // Twelve grains (radius 2 mm) at rest in the affine flow, 8.3 mm apart in z, never touching;
    // grain 6 also moves up at 2 m/s, in its own y column. With shift 0 it goes through the
    // Lees-Edwards boundary after 500 steps, with shift lz / 2 it does not.
    const double rate = 100, dt = 1e-6, lz = 0.1;
    auto column = [&](double shift) {
      System s = empty_le(0.03, 0.03, lz, rate);
      Rng rng(9);
      for (int k = 0; k < 12; ++k) {
        double z = (k == 6 ? lz - 0.001 : (k + 0.3) * lz / 12) - shift;
        z -= lz * std::floor(z / lz);
        s.p.add(0.03 * rng.uniform(), k == 6 ? 0.015 : 0.0, z, 0.002, 2500);
      }
      for (std::size_t i = 0; i < s.p.size(); ++i) s.p.vx[i] = rate * s.p.z[i];
      s.p.vz[6] = 2;
      s.dt = dt;
      s.skin = 0.0005;
      s.partial_rebuild_max = 1;
      s.initialise();
      return s;
    };
    // The displacements relative to the flow, and with them the list's rebuilds, do not depend
    // on where the column is: grain 6's reference moves with it through the boundary, so that
    // x - x_ref - s z_ref is continuous.
    System s = column(0), t = column(0.5 * lz);
    bool crossed = false, same = true;
    for (int k = 0; k < 1000; ++k) {
      const double z0 = s.p.z[6];
      s.step(), t.step();
      crossed = crossed || s.p.z[6] < z0;
      same = same && s.rebuilds == t.rebuilds && s.partial_rebuilds == t.partial_rebuilds;
    }
    CHECK(crossed);
    CHECK(same);
    CHECK(s.rebuilds + s.partial_rebuilds > 3);
    // A partial rebuild of one grain moved next to the image of another across the boundary:
    // the search for its pairs uses the images of the last full build (offset le_offset -
    // le_strain lz; 4 mm away from le_offset here). Grain 6 is put 4.2 mm below the image above
    // of grain 0 (gap 0.2 mm).
    // (Grain 6 stopped and a new list: every grain at rest in the flow, 400 steps of strain.)
    s.p.vz[6] = 0, s.p.vx[6] = rate * s.p.z[6];
    s.initialise();
    for (int k = 0; k < 400; ++k) s.step();
    REQUIRE(s.list_bound() < 2e-4);
    REQUIRE(s.box.le_strain > 0.04);
    const auto full0 = s.rebuilds, part0 = s.partial_rebuilds;
    double x6 = s.p.x[0] + s.box.le_offset;
    Box::wrap1(x6, s.box.lx);
    s.p.x[6] = x6, s.p.y[6] = s.p.y[0], s.p.z[6] = s.p.z[0] + lz - 0.0042, s.p.vx[6] = rate * s.p.z[6];
    CHECK(list_covers(s) == false);  // (the pair is not listed yet)
    s.step();
    CHECK(s.partial_rebuilds == part0 + 1);
    CHECK(s.rebuilds == full0);
    CHECK(list_covers(s));
  }

  TEST_CASE("Lees-Edwards list check: collisions made by the shear are never missed (bitwise independent of the skin and of partial rebuilds)") {
    // 300 grains (phi 0.3) sheared at strain ~0.6, at rest in the affine flow: every collision
    // starts from the relative streaming of two grains. Listed pairs that are far apart change no
    // result (below 512 grains there is no storage sorting), so a list that missed a pair coming
    // into contact would change the trajectory. Without the strain terms of the check
    // (gap_bound), the small skin misses such collisions.
    System small = sheared_gas(100, 0.2, 0), big = sheared_gas(100, 1.0, 0);
    const auto r_small = small.rebuilds, r_big = big.rebuilds;
    for (int k = 0; k < 4000; ++k) small.step(), big.step();
    CHECK(small.dissipated > 0);
    CHECK(small.rebuilds - r_small > 3 * (big.rebuilds - r_big));  // the small skin rebuilt far more often
    CHECK(same_grains(small, big));
    // With six fast grains, partial rebuilds (up to 4 grains) give the bits of full rebuilds.
    // Every pair within reach of the list's bound is listed, at every step.
    System full = sheared_gas(100, 0.2, 0, true), part = sheared_gas(100, 0.2, 4, true);
    bool covered = true;
    for (int k = 0; k < 4000; ++k) {
      full.step(), part.step();
      covered = covered && list_covers(full) && list_covers(part);
    }
    CHECK(covered);
    CHECK(part.partial_rebuilds > 5);
    CHECK(part.rebuilds < full.rebuilds);
    CHECK(same_grains(full, part));
  }

  TEST_CASE("Lees-Edwards: run(k) gives bitwise the trajectory of k calls of step() (fused steps)") {
    // The next step's drift made in this step's pass uses the box advanced from the one after a
    // rebuild (a full rebuild resets the strain and the image travel).
    System a = sheared_gas(100, 0.2, 4, true), b = sheared_gas(100, 0.2, 4, true);
    for (int k = 0; k < 2000; ++k) a.step();
    for (int k = 0; k < 2000; k += 50) b.run(50);
    CHECK(a.rebuilds > 5);
    CHECK(a.partial_rebuilds > 5);
    CHECK(a.rebuilds == b.rebuilds);
    CHECK(a.box.le_offset == b.box.le_offset);
    CHECK(a.box.le_strain == b.box.le_strain);
    CHECK(same_grains(a, b));
  }

  TEST_CASE("list check: the bound after a step is the sum of the two largest displacements, wherever the two grains are") {
    // The drift reduces the squared displacements per chunk, with AVX-512 in eight lanes merged
    // after (and a scalar loop for a chunk's last grains). Two fast grains in the same lane
    // (slots 3 and 11), in neighbouring lanes, in the scalar remainder (1003 grains: the last
    // chunk has 235 = 29 * 8 + 3), across chunks, and on two threads (the blocks of 1003 grains
    // are [0, 256), [256, 768), [768, 1003), on threads 0, 1, 0: both grains on thread 0, both on
    // thread 1, one on each).
    struct Case {
      std::size_t a, b;
      int threads;
    };
    REQUIRE(System::block_bounds(1003) == std::vector<std::size_t>{256, 768});
    for (const Case c : {Case{3, 11, 1}, Case{3, 4, 1}, Case{1001, 5, 1}, Case{1000, 1002, 1}, Case{700, 200, 1},
                         Case{11, 3, 2}, Case{999, 1002, 2}, Case{400, 500, 2}, Case{300, 900, 2}}) {
      CAPTURE(c.a);
      CAPTURE(c.b);
      CAPTURE(c.threads);
      System s = gas(1003, 0.001, 0.002, 0.05, 0.5, 0.5, 11);
      s.threads = c.threads;
      for (std::size_t i = 0; i < s.p.size(); ++i) s.p.vx[i] = s.p.vy[i] = s.p.vz[i] = 0;
      s.p.vx[c.a] = 1.0, s.p.vy[c.b] = -0.8, s.p.vz[c.b] = 0.3, s.p.vz[(c.a + 500) % s.p.size()] = 0.5;
      const std::vector<double> x0 = s.p.x, y0 = s.p.y, z0 = s.p.z;  // the references of the build
      const auto rebuilds = s.rebuilds;
      s.step();
      REQUIRE(s.rebuilds == rebuilds);
      std::vector<double> u;
      for (std::size_t i = 0; i < s.p.size(); ++i) {
        double dx = s.p.x[i] - x0[i], dy = s.p.y[i] - y0[i], dz = s.p.z[i] - z0[i];
        s.box.minimum_image(dx, dy, dz);
        u.push_back(std::sqrt(dx * dx + dy * dy + dz * dz));
      }
      std::sort(u.rbegin(), u.rend());
      REQUIRE(u[1] > 1.5 * u[2]);  // the two set grains are the fastest
      CHECK(s.list_bound() == doctest::Approx(u[0] + u[1]).epsilon(1e-12));
    }
  }

  TEST_CASE("pair loop: the superset bound from the drift's largest dashpot speed gives the bits of the exact decision") {
    // A dilute gas at rest but for 50 pairs of neighbours sent head-on at each other at 2.5 m/s.
    // A pair acts once it is within 0.5 |vn| dt of contact (boundary_weight: its dashpot share),
    // and the bound 2 dt max |q|_1 >= dt |dv|_1 >= dt |vn| covers that with room: taken from a
    // wrong maximum (checked: a tenth of the largest dashpot speed; lanes of the drift's
    // reduction left out), it skips such a step, which gives other bits. On one and two threads
    // (the drift's reductions are per block).
    for (int threads : {1, 2}) {
      CAPTURE(threads);
      System a = gas(2000, 0.001, 0.002, 0.05, 0.5, 0.5, 5);
      std::vector<char> used(a.p.size(), 0);
      for (std::size_t i = 0; i < a.p.size(); ++i) a.p.vx[i] = a.p.vy[i] = a.p.vz[i] = a.p.wx[i] = 0;
      int sent = 0;
      for (std::size_t i = 0; i < a.p.size() && sent < 50; i += 37) {
        if (used[i]) continue;
        std::size_t best = i;
        double bd = HUGE_VAL, bx = 0, by = 0, bz = 0;
        for (std::size_t j = 0; j < a.p.size(); ++j) {
          if (j == i || used[j]) continue;
          double dx = a.p.x[j] - a.p.x[i], dy = a.p.y[j] - a.p.y[i], dz = a.p.z[j] - a.p.z[i];
          a.box.minimum_image(dx, dy, dz);
          const double d = std::sqrt(dx * dx + dy * dy + dz * dz) - a.p.radius[i] - a.p.radius[j];
          if (d < bd) bd = d, best = j, bx = dx, by = dy, bz = dz;
        }
        if (best == i || bd > 0.002) continue;
        const double l = std::sqrt(bx * bx + by * by + bz * bz), u = 2.5;
        a.p.vx[i] = u * bx / l, a.p.vy[i] = u * by / l, a.p.vz[i] = u * bz / l;
        a.p.vx[best] = -a.p.vx[i], a.p.vy[best] = -a.p.vy[i], a.p.vz[best] = -a.p.vz[i];
        used[i] = used[best] = 1, ++sent;
      }
      REQUIRE(sent >= 40);
      a.threads = threads;
      System b = a;
      b.exact_pair_filter = true;
      for (int k = 0; k < 600; ++k) a.step(), b.step();
      CHECK(a.dissipated > 0);
      CHECK(same_grains(a, b));
    }
  }

  TEST_CASE("partial rebuilds: the search by chunk boxes lists every pair within reach (periodic box, fast grains through every face)") {
    // 1000 grains: storage sorting is on, so the chunks of partial_rebuild's search are compact
    // and most of them are skipped (axis_gap). Sixteen fast grains cross the periodic faces in x,
    // y and z; a chunk box that did not account for the images would leave out their pairs
    // across a face.
    // With 143 fast grains in every direction and a cap of 160, the search visits each chunk's
    // fast grains by their reference z (partial_rebuild): the periodic images in z must be there;
    // with z not periodic (as between walls; here no walls, and the grains spread beyond the box
    // in z) the z intervals have no images.
    struct Case {
      int every, cap;
      bool periodic_z;
      int steps;
    };
    for (const Case& c : {Case{61, 16, true, 1500}, Case{7, 160, true, 1500}, Case{7, 160, false, 800}}) {
      CAPTURE(c.cap);
      CAPTURE(c.periodic_z);
      System s = gas(1000, 0.001, 0.002, 0.3, 0.5, 0.5, 47);
      if (!c.periodic_z) s.box.periodic_z = false, s.initialise();
      for (std::size_t i = 0; i < s.p.size(); i += static_cast<std::size_t>(c.every)) {
        const double sx = i % 2 ? 1 : -1, sz = i % 3 ? 1 : -1;
        s.p.vx[i] = 3 * sx, s.p.vy[i] = -2, s.p.vz[i] = 4 * sz;
      }
      s.partial_rebuild_max = c.cap;
      bool covered = true;
      for (int k = 0; k < c.steps && covered; ++k) s.step(), covered = list_covers(s);
      CHECK(covered);
      CHECK(s.partial_rebuilds > 10);
    }
  }

  TEST_CASE("partial rebuilds: the search's grid in a Lees-Edwards box many reaches wide (x through the image offset)") {
    // 2000 grains at phi 0.1: the box is ~12 reaches wide, so that partial_rebuild's grid of the
    // chunks has cells that a chunk does not reach, and each fast grain's image through the
    // Lees-Edwards boundary is looked up with its x shifted by that image's offset. Every seventh
    // grain is fast and crosses the boundary in both directions while the offset sweeps the box
    // (~1.3 lx in 1500 steps); right after every partial rebuild every pair within reach of the
    // list's bound must be listed. (Checked: with the offset's sign turned, pairs across the
    // boundary are missed; so are pairs when a chunk is put only into its first cell along x, or
    // along y, or z.)
    System s = gas(2000, 0.001, 0.002, 0.1, 0.5, 0.5, 53);
    const double rate = 600;
    s.box.lees_edwards = true;
    s.box.le_velocity = rate * s.box.lz;
    for (std::size_t i = 0; i < s.p.size(); ++i) s.p.vx[i] = rate * s.p.z[i], s.p.vy[i] = s.p.vz[i] = 0;
    for (std::size_t i = 0; i < s.p.size(); i += 7) {
      const double sx = i % 2 ? 1 : -1, sz = i % 3 ? 1 : -1;
      s.p.vx[i] += 3 * sx, s.p.vy[i] = -2, s.p.vz[i] = 4 * sz;
    }
    s.partial_rebuild_max = 400;
    s.initialise();
    bool covered = true;
    int checked = 0;
    for (int k = 0; k < 1500 && covered; ++k) {
      const auto part = s.partial_rebuilds;
      s.step();
      if (s.partial_rebuilds != part) covered = list_covers(s), ++checked;
    }
    MESSAGE(checked << " partial rebuilds checked, " << s.rebuilds << " full rebuilds, offset travelled "
                    << s.box.le_velocity * s.time / s.box.lx << " lx");
    CHECK(covered);
    CHECK(checked > 20);
    CHECK(s.box.le_velocity * s.time > s.box.lx);
  }

  TEST_CASE("partial rebuilds: a slow grain through z = 0 / lz is still found by the fast grains' search (Lees-Edwards)") {
    // 256 equal grains (r = 1 mm) at rest on a lattice of 5 mm in a Lees-Edwards box of 40 x 40 x
    // 20 mm with a fixed image offset of 17.5 mm. Slot 0 (A), in the bottom layer with the other
    // grains of its search chunk (slots 0-63), sits 30 um above z = 0 and drifts down slowly
    // (never among the grains a partial rebuild refreshes); it crosses z = 0 after ~700 steps and
    // re-enters at the top, shifted by the offset, and the drift moves its list reference there.
    // A fast grain F rises towards that point and meets A after ~1100 steps; every partial
    // rebuild refreshes F and searches its pairs, which must include A once within reach. (Before
    // the drift grew the chunk's search box to the moved reference, F's search never found A:
    // the box was the one made at the first partial rebuild, at the bottom; a 1000-grain run of
    // the 3:1 mix lost a touching pair this way; twenty-fourth session.)
    const double r = 0.001, a = 0.005, L = 8 * a, H = 4 * a;
    System s;
    s.box = Box{L, L, H, true};
    s.box.lees_edwards = true;
    s.box.le_offset = 3.5 * a;
    s.params = ContactParams{1e4, 0.5, 2.0 / 7.0, 0.5};
    const double m = 2500 * 4.0 / 3.0 * std::numbers::pi * r * r * r;
    s.dt = 0.02 * contact_time(s.params.kn, 0.5 * m, s.params.en);
    s.skin = 0.2 * r;
    for (int iz = 0; iz < 4; ++iz)
      for (int iy = 0; iy < 8; ++iy)
        for (int ix = 0; ix < 8; ++ix) {
          const bool grain_a = ix == 0 && iy == 0 && iz == 0;
          s.p.add((ix + 0.5) * a, (iy + 0.5) * a, grain_a ? 3e-5 : (iz + 0.5) * a, r, 2500);
        }
    s.p.vz[0] = -3e-5 / 1e-3;  // A: through z = 0 after 1 ms
    // F: under A's point of re-entry (x + offset, between two lattice columns), rising at 2 m/s
    // (one skin in ~70 steps), 3 mm from touching A once A is at the top.
    const double xf = 0.5 * a + 3.5 * a, zf = H - 5e-3;
    s.p.add(xf, 0.5 * a, zf, r, 2500);
    s.p.vz.back() = 2.0;
    s.initialise();
    const std::size_t f = s.p.size() - 1;
    bool covered = true, met = false, crossed = false;
    int checked = 0;
    for (int k = 0; k < 1500 && covered; ++k) {
      const auto part = s.partial_rebuilds, full = s.rebuilds;
      s.step();
      crossed = crossed || s.p.z[0] > 0.5 * H;
      double dx = s.p.x[0] - s.p.x[f], dy = s.p.y[0] - s.p.y[f], dz = s.p.z[0] - s.p.z[f];
      s.box.minimum_image(dx, dy, dz);
      met = met || std::sqrt(dx * dx + dy * dy + dz * dz) < 2 * r;
      REQUIRE(s.rebuilds == full);  // (every list failure is a partial rebuild's)
      if (s.partial_rebuilds != part) covered = list_covers(s), ++checked;
    }
    CHECK(crossed);
    CHECK(met);
    CHECK(covered);
    CHECK(checked > 10);
  }

  TEST_CASE("partial rebuilds: more than 32 fast grains at once give the bits of full rebuilds (Lees-Edwards)") {
    // sheared_gas with every fifth grain fast (60 grains, in directions that differ): a partial
    // rebuild must refresh about all of them at once. With a cap of 32 that is not possible and
    // full rebuilds follow; with 64 partial rebuilds take their place, and the trajectory stays
    // bitwise that of full rebuilds (300 grains: no storage sorting, so only a missed pair could
    // change it). Every pair within reach of the list's bound is listed at every step.
    auto fast_gas = [](int cap) {
      System s = sheared_gas(100, 0.2, cap);
      for (std::size_t i = 0; i < s.p.size(); i += 5) {
        const double sx = i % 2 ? 1 : -1, sy = i % 3 ? 1 : -1, sz = i % 7 ? 1 : -1;
        s.p.vx[i] += 2 * sx, s.p.vy[i] = 1.5 * sy, s.p.vz[i] = 2.5 * sz;
      }
      return s;
    };
    System full = fast_gas(0), p32 = fast_gas(32), p64 = fast_gas(64);
    bool covered = true;
    for (int k = 0; k < 3000; ++k) {
      full.step(), p32.step(), p64.step();
      covered = covered && list_covers(p64);
    }
    CHECK(covered);
    MESSAGE("full rebuilds: " << full.rebuilds << " without partial ones, " << p32.rebuilds << " with a cap of 32 ("
                              << p32.partial_rebuilds << " partial), " << p64.rebuilds << " with 64 ("
                              << p64.partial_rebuilds << " partial)");
    CHECK(p64.partial_rebuilds > 5);
    CHECK(p64.rebuilds < p32.rebuilds);
    CHECK(same_grains(full, p64));
    CHECK(same_grains(full, p32));
  }

  TEST_CASE("partial rebuilds: the cap grows with the system, so that the share of grains one may refresh does not fall") {
    System s;
    s.partial_rebuild_max = 32;
    for (std::size_t n : {100u, 4999u, 5000u, 9999u, 10000u, 20000u, 100000u, 1000000u}) {
      CAPTURE(n);
      const std::size_t cap = s.partial_rebuild_cap(n);
      CHECK(cap >= 32);
      // at least half the share 32 / kPartialGrains from kPartialGrains grains on
      if (n >= System::kPartialGrains) CHECK(2 * cap * System::kPartialGrains >= 32 * n);
      CHECK(cap * System::kPartialGrains <= 32 * std::max(n, System::kPartialGrains));
    }
    s.partial_rebuild_max = 0;
    CHECK(s.partial_rebuild_cap(100000) == 0);  // (off stays off)
  }
}

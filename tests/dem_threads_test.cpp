// DEM threading (issue 4): the OpenMP force and integration loops reduce in a fixed order, so a
// run on two threads is bitwise identical to the same run on one thread (frictional and
// frictionless laws, with sawtooth walls so that the wall-candidate list is exercised too).
#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <sstream>
#include <tuple>
#include <utility>
#include <vector>

#include "polyshear/core/errors.h"
#include "polyshear/core/rng.h"
#include "polyshear/dem/system.h"

using namespace polyshear;
using namespace polyshear::dem;

namespace {

// The time step (a fiftieth of the contact time of the lightest pair), skin, threads and sorting,
// then the first evaluation.
void start(System& s, double r_min, int threads, int sort_every) {
  const double m_min = 2500 * 4.0 / 3.0 * 3.14159 * r_min * r_min * r_min;
  s.dt = 0.02 * contact_time(s.params.kn, 0.5 * m_min, 0.5);
  s.skin = 0.0002;
  s.threads = threads;
  s.sort_every = sort_every;
  s.initialise();
}

// 10 x 10 x 8 grains (radii in [2, 3.6] mm) on a lattice of 7.5 mm between two sawtooth plates that
// approach each other, with random velocities: collisions, sliding and wall contacts in 300 steps.
System lattice(double mu, int threads, std::uint64_t seed, int sort_every = 8, bool periodic = false) {
  Rng rng(seed);
  const double a = 0.0075, L = 10 * a;
  System s;
  s.box = periodic ? Box{L, L, 8 * a, true} : Box{L, L, 1.0, false};
  s.params = ContactParams{1e4, 0.5, 2.0 / 7.0, mu};
  for (int iz = 0; iz < 8; ++iz)
    for (int iy = 0; iy < 10; ++iy)
      for (int ix = 0; ix < 10; ++ix) {
        const double r = 0.002 + 0.0016 * rng.uniform();
        s.p.add((ix + 0.5) * a, (iy + 0.5) * a, (periodic ? 0.0 : 0.019) + (iz + 0.5) * a, r, 2500);
      }
  for (std::size_t i = 0; i < s.p.size(); ++i) {
    s.p.vx[i] = 5 * (rng.uniform() - 0.5), s.p.vy[i] = 5 * (rng.uniform() - 0.5), s.p.vz[i] = 5 * (rng.uniform() - 0.5);
    s.p.wy[i] = (rng.uniform() - 0.5) / s.p.radius[i];
  }
  if (!periodic) {
    s.walls.push_back(Wall::sawtooth(0.01, +1, 0.015, 0.008, 5));
    s.walls.push_back(Wall::sawtooth(0.09, -1, 0.015, 0.008, 5));
    s.walls[0].vz = 0.05, s.walls[1].vz = -0.05, s.walls[1].vx = 0.2;
  }
  start(s, 0.002, threads, sort_every);
  return s;
}

}  // namespace

TEST_SUITE("unit/dem") {
  TEST_CASE("threads: two and three OpenMP threads give bitwise the one-thread trajectory (mu > 0 and mu = 0)") {
    // 800 grains = 4 row chunks of 256: 2 and 3 threads make 2 and 3 row blocks, so pairs cross
    // from each block into the later ones (the stored "cross" results of the pair loop).
    for (const auto& [threads, mu] : {std::pair{2, 0.3}, {2, 0.0}, {3, 0.3}, {3, 0.0}}) {
      CAPTURE(threads);
      CAPTURE(mu);
      System a = lattice(mu, 1, 5), b = lattice(mu, threads, 5);
      REQUIRE(a.p.size() >= 512);  // large enough for the threaded path
      for (int k = 0; k < 300; ++k) a.step(), b.step();
      CHECK(a.rebuilds > 1);
      CHECK(a.contacts().size() > 50);
      bool same = a.rebuilds == b.rebuilds && a.dissipated == b.dissipated && a.wall_work == b.wall_work;
      for (std::size_t i = 0; i < a.p.size(); ++i)
        same = same && a.p.x[i] == b.p.x[i] && a.p.z[i] == b.p.z[i] && a.p.vx[i] == b.p.vx[i] &&
               a.p.wy[i] == b.p.wy[i] && a.p.tz[i] == b.p.tz[i];
      CHECK(same);
      CHECK(a.walls[1].fz == b.walls[1].fz);
    }
  }
}

TEST_SUITE("unit/dem") {
  TEST_CASE("threads: bitwise the one-thread trajectory in a periodic box (no walls: a thread's second kick may overlap another's pair loop)") {
    // Without walls the threads do not meet between the pair loop and the second half kick; the
    // pair loop must then read no velocity that another thread's kick is changing (the packed
    // mid-step velocities), and cross pairs evaluated on both sides must see the same history.
    for (const auto& [threads, mu] : {std::pair{2, 0.3}, {3, 0.3}, {2, 0.0}}) {
      CAPTURE(threads);
      CAPTURE(mu);
      System a = lattice(mu, 1, 5, 8, true), b = lattice(mu, threads, 5, 8, true);
      for (int k = 0; k < 300; ++k) a.step(), b.step();
      CHECK(a.rebuilds > 10);
      CHECK(a.contacts().size() > 50);
      bool same = a.rebuilds == b.rebuilds && a.dissipated == b.dissipated;
      for (std::size_t i = 0; i < a.p.size(); ++i)
        same = same && a.p.x[i] == b.p.x[i] && a.p.z[i] == b.p.z[i] && a.p.vx[i] == b.p.vx[i] &&
               a.p.wy[i] == b.p.wy[i] && a.p.tz[i] == b.p.tz[i];
      CHECK(same);
      CHECK(a.state_fingerprint() == b.state_fingerprint());
    }
  }

  TEST_CASE("state_fingerprint: equal states give equal fingerprints; one ulp of any grain's state changes it") {
    // The benchmarks compare runs by it (their printed series hide last-bit differences).
    System a = lattice(0.3, 1, 5, 8, true);
    for (int k = 0; k < 50; ++k) a.step();
    System b = a;
    const std::uint64_t f0 = a.state_fingerprint();
    CHECK(b.state_fingerprint() == f0);
    const std::size_t n = a.p.size();
    for (auto* arr : {&b.p.x, &b.p.vx, &b.p.wz, &b.p.fy, &b.p.tz, &b.p.radius}) {
      for (std::size_t i : {std::size_t{0}, n / 2, n - 1}) {
        const double v = (*arr)[i];
        (*arr)[i] = std::nextafter(v, v >= 0 ? HUGE_VAL : -HUGE_VAL);
        CHECK(b.state_fingerprint() != f0);
        (*arr)[i] = v;
      }
    }
    CHECK(b.state_fingerprint() == f0);
    // Two grains' states swapped: the same multiset of values, another state.
    std::swap(b.p.vx[1], b.p.vx[2]);
    CHECK(b.state_fingerprint() != f0);
    std::swap(b.p.vx[1], b.p.vx[2]);
    b.time = std::nextafter(b.time, HUGE_VAL);
    CHECK(b.state_fingerprint() != f0);
    // The storage slots do not enter it: the same grains in grain-index order, unsorted.
    std::size_t moved = 0;  // (the lattice's storage is sorted: grains away from their index)
    for (std::size_t s = 0; s < n; ++s) moved += a.id(s) != static_cast<int>(s) ? 1 : 0;
    REQUIRE(moved > n / 2);
    System c;
    c.p = a.particles();
    c.time = a.time, c.dissipated = a.dissipated;
    CHECK(c.state_fingerprint() == f0);
  }

  TEST_CASE("fused steps: run(k) gives bitwise the trajectory of k calls of step(), and the same blow-up messages") {
    // run() makes each step's second half kick and the next step's drift in one pass (no walls:
    // the periodic lattice, with full and partial rebuilds and storage sorting), on 1 to 3
    // threads; runs of 1, 2, 7 and 64 steps.
    for (const auto& [threads, mu] : {std::pair{1, 0.3}, {2, 0.3}, {3, 0.3}, {2, 0.0}}) {
      CAPTURE(threads);
      CAPTURE(mu);
      System a = lattice(mu, 1, 5, 8, true), b = lattice(mu, threads, 5, 8, true);
      for (System* s : {&a, &b})  // a few fast grains: partial rebuilds
        for (std::size_t i = 0; i < s->p.size(); i += 97) s->p.vx[i] = 12, s->p.vz[i] = -9;
      for (int k = 0; k < 300; ++k) a.step();
      for (const int m : {1, 2, 7, 64, 1, 64, 7, 2, 64, 64, 24}) b.run(m);
      CHECK(b.step_count == a.step_count);
      CHECK(a.rebuilds > 10);
      CHECK(a.partial_rebuilds > 0);
      bool same = a.rebuilds == b.rebuilds && a.partial_rebuilds == b.partial_rebuilds &&
                  a.dissipated == b.dissipated && a.time == b.time && a.box.le_offset == b.box.le_offset;
      for (std::size_t i = 0; i < a.p.size(); ++i)
        same = same && a.p.x[i] == b.p.x[i] && a.p.y[i] == b.p.y[i] && a.p.z[i] == b.p.z[i] &&
               a.p.vx[i] == b.p.vx[i] && a.p.vz[i] == b.p.vz[i] && a.p.wy[i] == b.p.wy[i] &&
               a.p.fx[i] == b.p.fx[i] && a.p.tz[i] == b.p.tz[i];
      const ContactSet ca = a.contacts(), cb = b.contacts();
      same = same && ca.size() == cb.size();
      for (std::size_t c = 0; same && c < ca.size(); ++c) same = ca.fx[c] == cb.fx[c] && ca.overlap[c] == cb.overlap[c];
      CHECK(same);
      // A blow-up inside a run: the step and the grain of single steps. A non-finite velocity
      // (found by the scan of the step's second kick), and an overlap beyond half the smaller
      // radius (a grain shot at 200 m/s into the lattice, found by the pair loop steps later).
      for (int kind = 0; kind < 2; ++kind) {
        CAPTURE(kind);
        System u = a, v = b;
        const std::size_t g = 123;
        if (kind == 0) u.p.vy[g] = v.p.vy[g] = std::nan("");
        else u.p.vx[g] = v.p.vx[g] = 200, u.p.vy[g] = v.p.vy[g] = u.p.vz[g] = v.p.vz[g] = 0;
        std::string mu_single, mu_run;
        try {
          for (int k = 0; k < 64; ++k) u.step();
        } catch (const RuntimeFailure& e) {
          mu_single = e.what();
        }
        try {
          v.run(64);
        } catch (const RuntimeFailure& e) {
          mu_run = e.what();
        }
        CHECK(!mu_single.empty());
        CHECK(mu_run == mu_single);
      }
    }
  }

  TEST_CASE("threads: the threaded neighbour search gives the one-thread (and brute-force) list") {
    System s = lattice(0.3, 1, 17, 8, true);
    for (int k = 0; k < 50; ++k) s.step();  // disordered positions
    PairList one, two, three, ref;
    build_pairs(s.p, s.box, s.skin, one, 1);
    build_pairs(s.p, s.box, s.skin, two, 2);
    build_pairs(s.p, s.box, s.skin, three, 3);
    build_pairs_brute_force(s.p, s.box, s.skin, ref);
    CHECK(one.size() > 20);  // not a trivial list
    CHECK(two.start == one.start);
    CHECK(two.j == one.j);
    CHECK(three.j == one.j);
    CHECK(ref.start == one.start);
    CHECK(ref.j == one.j);
  }

  TEST_CASE("spatial_order: the radix sort gives the order of (z quarter, Morton code, index)") {
    // An independent definition: the cell coordinates' bits interleaved one at a time (x lowest),
    // the tuples sorted by comparison. Grains share cells (ties by index), some lie exactly on
    // the box faces, and a flat box needs more bits per axis than a cube.
    auto reference = [](const Particles& p, const Box& box) {
      const std::size_t n = p.size();
      double zlo = 0, zspan = box.lz;
      if (!box.periodic_z) {
        const auto [a, b] = std::minmax_element(p.z.begin(), p.z.end());
        zlo = *a, zspan = std::max(*b - *a, 1e-300);
      }
      double w = std::cbrt(box.lx * box.ly * zspan / static_cast<double>(n));
      w = std::max({w, box.lx / 2097151.0, box.ly / 2097151.0, zspan / 2097151.0});
      auto cell = [&](double v) { return static_cast<std::uint64_t>(std::clamp(std::floor(v / w), 0.0, 2097151.0)); };
      std::vector<std::tuple<int, std::uint64_t, int>> key;
      for (std::size_t i = 0; i < n; ++i) {
        const std::uint64_t c[3] = {cell(p.x[i]), cell(p.y[i]), cell(p.z[i] - zlo)};
        std::uint64_t code = 0;
        for (int bit = 0; bit < 21; ++bit)
          for (int a = 0; a < 3; ++a) code |= ((c[a] >> bit) & 1u) << (3 * bit + a);
        const int q = static_cast<int>(std::clamp(std::floor((p.z[i] - zlo) * (4.0 / zspan)), 0.0, 3.0));
        key.emplace_back(q, code, static_cast<int>(i));
      }
      std::sort(key.begin(), key.end());
      std::vector<int> perm;
      for (const auto& k : key) perm.push_back(std::get<2>(k));
      return perm;
    };
    Rng rng(17);
    for (const auto& [lx, lz, periodic] : {std::tuple{1.0, 1.0, true}, std::tuple{1.0, 3.0, false}, std::tuple{50.0, 0.02, true}}) {
      Box box;
      box.lx = box.ly = lx, box.lz = lz, box.periodic_z = periodic;
      Particles p;
      for (int i = 0; i < 3000; ++i) {
        double x = rng.uniform() * lx, y = rng.uniform() * lx, z = rng.uniform() * lz;
        if (i % 7 == 0) x = p.size() ? p.x.back() : x, y = p.size() ? p.y.back() : y, z = p.size() ? p.z.back() : z;
        if (i % 11 == 0) x = 0, z = periodic ? 0.0 : z;
        p.add(x, y, z, 0.01, 2500);
      }
      const std::vector<int> got = spatial_order(p, box);
      CHECK(got == reference(p, box));
    }
  }

  TEST_CASE("storage sorting: slots are a permutation, particles() undoes it, the list is the brute-force one") {
    System s = lattice(0.3, 1, 7, 2);
    const std::size_t n = s.p.size();
    REQUIRE(n >= System::kSortMinGrains);
    // The lattice was added in x-fastest order with random radii: the Morton order moves most grains.
    std::vector<int> seen(n, 0);
    std::size_t moved = 0;
    for (std::size_t k = 0; k < n; ++k) {
      const int g = s.id(k);
      REQUIRE(g >= 0);
      REQUIRE(static_cast<std::size_t>(g) < n);
      ++seen[static_cast<std::size_t>(g)];
      moved += static_cast<std::size_t>(g) != k ? 1 : 0;
    }
    CHECK(std::all_of(seen.begin(), seen.end(), [](int c) { return c == 1; }));
    CHECK(moved > n / 2);
    // particles() is p in grain order: grain g of the unsorted twin has the same radius and mass.
    System u = lattice(0.3, 1, 7, 0);
    const Particles q = s.particles();
    bool same = true;
    for (std::size_t g = 0; g < n; ++g) same = same && q.radius[g] == u.p.radius[g] && q.x[g] == u.p.x[g];
    CHECK(same);
    for (int k = 0; k < 200; ++k) s.step();
    CHECK(s.rebuilds >= 4);  // sorted again at least once (every second rebuild)
    // The Verlet list is exactly the brute-force list of the (sorted) storage at a fresh build.
    System t = lattice(0.3, 1, 7, 1);
    PairList ref;
    build_pairs_brute_force(t.p, t.box, t.skin, ref);
    CHECK(ref.start == t.pair_list().start);
    CHECK(ref.j == t.pair_list().j);
  }

  TEST_CASE("storage sorting: trajectory agrees with the unsorted one to round-off over a short run") {
    // Sorting changes only the order of the force sums: the trajectories separate from 1e-16
    // relative at the rate of the system's instability; over 60 steps (a few collisions per
    // grain) they agree far better than the skin (0.2 mm) and the velocities than 1e-6 of 5 m/s.
    System s = lattice(0.3, 1, 11, 1), u = lattice(0.3, 1, 11, 0);
    for (int k = 0; k < 60; ++k) s.step(), u.step();
    const Particles q = s.particles();
    double dx = 0, dv = 0;
    for (std::size_t g = 0; g < q.size(); ++g) {
      dx = std::max(dx, std::abs(q.z[g] - u.p.z[g]) + std::abs(q.x[g] - u.p.x[g]));
      dv = std::max(dv, std::abs(q.vz[g] - u.p.vz[g]) + std::abs(q.vx[g] - u.p.vx[g]));
    }
    CHECK(dx < 1e-9);
    CHECK(dv < 5e-6);
    CHECK(s.contacts().size() == u.contacts().size());
  }

  TEST_CASE("storage sorting: save/load continues bitwise through later re-sorts") {
    System a = lattice(0.3, 1, 13, 1);
    for (int k = 0; k < 100; ++k) a.step();
    std::stringstream ss;
    a.save(ss);
    System b;
    b.load(ss);
    const auto r0 = a.rebuilds;
    for (int k = 0; k < 200; ++k) a.step(), b.step();
    CHECK(a.rebuilds > r0);  // re-sorted after the save
    bool same = a.rebuilds == b.rebuilds && a.dissipated == b.dissipated;
    for (std::size_t i = 0; i < a.p.size(); ++i)
      same = same && a.p.x[i] == b.p.x[i] && a.p.vz[i] == b.p.vz[i] && a.p.wy[i] == b.p.wy[i] && a.id(i) == b.id(i);
    CHECK(same);
  }
}

namespace {
// lattice() with its velocities scaled to +-0.5 m/s and six "rattlers" at 8 m/s (the list check is
// failed by a few grains at a time), partial rebuilds of up to `partial` grains, optionally
// Lees-Edwards.
System rattlers(int partial, int sort_every, bool periodic, bool lees_edwards, int threads = 1) {
  System s = lattice(0.3, threads, 11, sort_every, periodic);
  if (lees_edwards) s.box.lees_edwards = true, s.box.le_velocity = 0.4;
  for (std::size_t i = 0; i < s.p.size(); ++i) s.p.vx[i] *= 0.2, s.p.vy[i] *= 0.2, s.p.vz[i] *= 0.2, s.p.wy[i] *= 0.2;
  for (std::size_t i : {7u, 150u, 333u, 404u, 561u, 790u}) s.p.vx[i] = 8, s.p.vy[i] = -3;
  s.skin = 0.0004;
  s.partial_rebuild_max = partial;
  return s;
}
bool same_state(const System& a, const System& b) {
  bool same = a.dissipated == b.dissipated && a.wall_work == b.wall_work && a.p.size() == b.p.size();
  for (std::size_t i = 0; same && i < a.p.size(); ++i)
    same = a.p.x[i] == b.p.x[i] && a.p.y[i] == b.p.y[i] && a.p.z[i] == b.p.z[i] && a.p.vx[i] == b.p.vx[i] &&
           a.p.vz[i] == b.p.vz[i] && a.p.wy[i] == b.p.wy[i] && a.p.tx[i] == b.p.tx[i];
  return same;
}
}  // namespace

TEST_SUITE("unit/dem") {
  // Partial rebuilds (System::partial_rebuild_max): listed pairs that are far apart change no
  // result and every grain sums its pair terms in increasing slot order, so without storage
  // sorting the trajectory is bitwise that of full rebuilds only.
  TEST_CASE("partial rebuilds: without sorting, bitwise the trajectory of full rebuilds, with fewer full rebuilds") {
    for (const auto& [periodic, le] : {std::pair{false, false}, {true, false}, {true, true}}) {
      CAPTURE(periodic);
      CAPTURE(le);
      System full = rattlers(0, 0, periodic, le), part = rattlers(8, 0, periodic, le);
      for (int k = 0; k < 300; ++k) full.step(), part.step();
      CHECK(full.partial_rebuilds == 0);
      CHECK(part.partial_rebuilds > 5);
      CHECK(part.rebuilds < full.rebuilds);
      CHECK(full.contacts().size() > 5);
      CHECK(same_state(full, part));
    }
  }

  TEST_CASE("partial rebuilds with sorting: two threads give the one-thread bits; a checkpoint continues bitwise") {
    System one = rattlers(8, 2, true, true, 1), two = rattlers(8, 2, true, true, 2);
    REQUIRE(one.p.size() >= System::kSortMinGrains);
    for (int k = 0; k < 150; ++k) one.step(), two.step();
    CHECK(one.partial_rebuilds > 2);
    CHECK(one.rebuilds == two.rebuilds);
    CHECK(same_state(one, two));
    std::stringstream ck;
    one.save(ck);
    System back;
    back.load(ck);
    back.partial_rebuild_max = 8;
    for (int k = 0; k < 150; ++k) one.step(), back.step();
    CHECK(one.rebuilds == back.rebuilds);
    CHECK(same_state(one, back));
  }
}

namespace {
// 10 x 10 x 8 grains at rest on a 6 mm lattice in a periodic box, radii in [2.8, 3.4] mm: about
// half the lattice neighbours overlap (by at most 0.8 mm), none by half a radius. Elastic (e_n = 1:
// no dashpot, so no pair acts without touching), frictional.
System packed_at_rest(int threads, std::uint64_t seed) {
  Rng rng(seed);
  const double a = 0.006, L = 10 * a;
  System s;
  s.box = Box{L, L, 8 * a, true};
  s.params = ContactParams{1e4, 1.0, 2.0 / 7.0, 0.3};
  for (int iz = 0; iz < 8; ++iz)
    for (int iy = 0; iy < 10; ++iy)
      for (int ix = 0; ix < 10; ++ix)
        s.p.add((ix + 0.5) * a, (iy + 0.5) * a, (iz + 0.5) * a, 0.0028 + 0.0006 * rng.uniform(), 2500);
  start(s, 0.0028, threads, kDefaultSortEvery);
  return s;
}
}  // namespace

TEST_SUITE("unit/dem") {
  TEST_CASE("blocks: every grain's force is the sum of its contact forces, cross pairs included once (1 and 2 threads)") {
    // The pair loop's canonical order sums a grain's cross pairs (row in the block before) apart
    // and adds them once (system.cpp, pair_block). A sum left out, added twice or onto another
    // grain moves a force by a contact force (~1e-2 N here); the reordering of the sums moves it
    // by round-off (1e-12 relative). Without a dashpot no pair acts without touching, so
    // contacts() holds every pair force.
    const std::vector<std::size_t> bounds = System::block_bounds(800);
    REQUIRE(bounds.size() == 2);
    for (int threads : {1, 2}) {
      System s = packed_at_rest(threads, 5);
      for (int step = 0; step <= 3; ++step) {
        if (step > 0) s.step();
        const ContactSet c = s.contacts();
        const std::size_t n = s.p.size();
        std::vector<double> f(3 * n, 0.0);
        double fmax = 0;
        std::size_t across[2] = {0, 0};  // contacts across the first and the second boundary
        for (std::size_t k = 0; k < c.size(); ++k) {
          const auto i = static_cast<std::size_t>(c.i[k]), j = static_cast<std::size_t>(c.j[k]);
          const double fk[3] = {c.fx[k], c.fy[k], c.fz[k]};
          for (int d = 0; d < 3; ++d) f[3 * i + d] += fk[d], f[3 * j + d] -= fk[d];
          fmax = std::max(fmax, std::abs(fk[0]) + std::abs(fk[1]) + std::abs(fk[2]));
          for (int b = 0; b < 2; ++b) across[b] += (i < bounds[b] && j >= bounds[b]) ? 1 : 0;
        }
        REQUIRE(c.size() > 1000);
        CHECK(across[0] > 20);
        CHECK(across[1] > 20);
        double err = 0;
        for (std::size_t i = 0; i < n; ++i)
          err = std::max({err, std::abs(s.p.fx[i] - f[3 * i]), std::abs(s.p.fy[i] - f[3 * i + 1]), std::abs(s.p.fz[i] - f[3 * i + 2])});
        CAPTURE(threads);
        CAPTURE(step);
        CHECK(err <= 1e-12 * fmax * 12);
      }
    }
  }

  TEST_CASE("far prefetch: the pair loop's requests for far j change no bit (1 and 2 threads)") {
    // The requests run from System::far_prefetch_min_grains grains on (2e5 by default), for the
    // pairs kFarPrefetchPairs ahead within a block; here on 800 touching grains (>1000 contacts,
    // more than 256 pairs per block, sorted: pairs up to hundreds of slots apart, cross pairs).
    for (int threads : {1, 2}) {
      CAPTURE(threads);
      System a = packed_at_rest(threads, 9), b = packed_at_rest(threads, 9);
      REQUIRE(a.far_prefetch_min_grains > a.p.size());
      b.far_prefetch_min_grains = 0;
      a.run(300), b.run(300);
      REQUIRE(a.contacts().size() > 1000);
      CHECK(a.step_count == b.step_count);
      CHECK(a.state_fingerprint() == b.state_fingerprint());
    }
  }
}

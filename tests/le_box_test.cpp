// The Lees-Edwards scene (issue 3, task LE): the sheared periodic image in the minimum image and
// the neighbour search (grid = brute force = an explicit search over the 27 images, for nonzero
// offsets), a grain crossing z = lz keeps its velocity relative to the affine profile, momentum
// relative to the affine flow is conserved, a short sheared run has the imposed linear profile,
// one and two threads give the same bytes, resume equals an uninterrupted run, and bad inputs
// exit 2.
#include <doctest/doctest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <fstream>
#include <limits>
#include <numbers>
#include <sstream>
#include <string>
#include <vector>

#include "polyshear/core/errors.h"
#include "polyshear/core/rng.h"
#include "polyshear/dem/system.h"
#include "polyshear/scene/le_box.h"
#include "polyshear/scene/shear_cell.h"
#include "support.h"

using namespace polyshear;
using namespace polyshear::dem;

namespace {

std::vector<std::pair<int, int>> as_pairs(const PairList& l) {
  std::vector<std::pair<int, int>> v;
  for (std::size_t i = 0; i + 1 < l.start.size(); ++i)
    for (int k = l.start[i]; k < l.start[i + 1]; ++k) v.emplace_back(int(i), l.j[std::size_t(k)]);
  return v;
}

/// Reference pairs from first principles: j's images are at r_j + (a lx + c off, b ly, c lz) for
/// a, b, c in {-1, 0, 1} (the image c layers up is shifted by c off); a pair is listed when the
/// nearest image is within the cut-off.
std::vector<std::pair<int, int>> pairs_by_images(const Particles& p, const Box& box, double skin) {
  std::vector<std::pair<int, int>> v;
  for (std::size_t i = 0; i < p.size(); ++i)
    for (std::size_t j = i + 1; j < p.size(); ++j) {
      double best = 1e300;
      for (int c = -1; c <= 1; ++c)
        for (int a = -2; a <= 2; ++a)
          for (int b = -1; b <= 1; ++b) {
            const double dx = p.x[j] + a * box.lx + c * box.le_offset - p.x[i];
            const double dy = p.y[j] + b * box.ly - p.y[i], dz = p.z[j] + c * box.lz - p.z[i];
            best = std::min(best, dx * dx + dy * dy + dz * dz);
          }
      const double cut = p.radius[i] + p.radius[j] + skin;
      if (best < cut * cut) v.emplace_back(int(i), int(j));
    }
  return v;
}

Box le_box(double L, double offset, double velocity) {
  Box b{L, L, L, true};
  b.lees_edwards = true;
  b.le_offset = offset;
  b.le_velocity = velocity;
  return b;
}

/// Monodisperse grains (radius r) on a jittered simple-cubic lattice in an LE cube, with random
/// velocities of zero mean plus the affine profile vx = rate z.
System lattice_gas(int per_side, double r, double spacing, double rate, double en, double mu, std::uint64_t seed) {
  System s;
  const double L = per_side * spacing;
  s.box = le_box(L, 0.0, rate * L);
  s.params = ContactParams{1e4, en, 2.0 / 7.0, mu};
  const double m = 2500 * 4.0 / 3.0 * std::numbers::pi * r * r * r;
  s.dt = 0.02 * contact_time(s.params.kn, 0.5 * m, en);
  s.skin = 0.2 * r;
  Rng rng(seed);
  const double jitter = 0.5 * (spacing - 2 * r);
  for (int a = 0; a < per_side; ++a)
    for (int b = 0; b < per_side; ++b)
      for (int c = 0; c < per_side; ++c)
        s.p.add((a + 0.5) * spacing + jitter * (2 * rng.uniform() - 1), (b + 0.5) * spacing + jitter * (2 * rng.uniform() - 1),
                (c + 0.5) * spacing + jitter * (2 * rng.uniform() - 1), r, 2500);
  const std::size_t n = s.p.size();
  double mx = 0, my = 0, mz = 0;
  for (std::size_t i = 0; i < n; ++i) {
    s.p.vx[i] = 0.5 * (2 * rng.uniform() - 1), s.p.vy[i] = 0.5 * (2 * rng.uniform() - 1);
    s.p.vz[i] = 0.5 * (2 * rng.uniform() - 1);
    mx += s.p.vx[i], my += s.p.vy[i], mz += s.p.vz[i];
  }
  for (std::size_t i = 0; i < n; ++i) {
    s.p.vx[i] += rate * s.p.z[i] - mx / double(n), s.p.vy[i] -= my / double(n), s.p.vz[i] -= mz / double(n);
  }
  s.initialise();
  return s;
}

/// Momentum relative to the affine flow, sum m (v - rate z e_x) (kg m/s).
std::array<double, 3> peculiar_momentum(const System& s, double rate) {
  std::array<double, 3> P{0, 0, 0};
  for (std::size_t i = 0; i < s.p.size(); ++i) {
    P[0] += s.p.mass[i] * (s.p.vx[i] - rate * s.p.z[i]);
    P[1] += s.p.mass[i] * s.p.vy[i];
    P[2] += s.p.mass[i] * s.p.vz[i];
  }
  return P;
}

std::string data_lines(const std::string& text) {
  std::string out, line;
  std::istringstream ss(text);
  while (std::getline(ss, line))
    if (!line.empty() && line[0] != '#') out += line + "\n";
  return out;
}

/// Column `name` of a TSV text (header row = first non-# line).
std::vector<double> column(const std::string& text, const std::string& name) {
  std::istringstream ss(data_lines(text));
  std::string line;
  std::getline(ss, line);
  std::vector<std::string> head;
  {
    std::istringstream h(line);
    for (std::string f; std::getline(h, f, '\t');) head.push_back(f);
  }
  const auto it = std::find(head.begin(), head.end(), name);
  REQUIRE(it != head.end());
  const auto c = static_cast<std::size_t>(it - head.begin());
  std::vector<double> v;
  while (std::getline(ss, line)) {
    std::istringstream r(line);
    std::string f;
    for (std::size_t k = 0; k <= c; ++k) std::getline(r, f, '\t');
    v.push_back(std::stod(f));
  }
  return v;
}

}  // namespace

TEST_SUITE("unit/le") {
  TEST_CASE("Lees-Edwards minimum image: nearest of the sheared images") {
    const Box b = le_box(1.0, 0.3, 0.0);
    Rng rng(5);
    for (int t = 0; t < 2000; ++t) {
      const double x0 = rng.uniform(), z0 = rng.uniform(), x1 = rng.uniform(), z1 = rng.uniform();
      double dx = x1 - x0, dy = 0.1, dz = z1 - z0;
      b.minimum_image(dx, dy, dz);
      CHECK(std::abs(dz) <= 0.5 + 1e-15);
      CHECK(std::abs(dx) <= 0.5 + 1e-15);
      // The result is one of the images r1 + (a + c off, c) - r0 (an integer a, c = layer).
      const double c = std::round((dz - (z1 - z0)) / 1.0);
      const double a = (dx - (x1 - x0) - c * 0.3);
      CHECK(std::abs(a - std::round(a)) < 1e-12);
    }
  }

  TEST_CASE("Lees-Edwards neighbour search = brute force = explicit images (10:1, offsets)") {
    Rng rng(11);
    Particles p;
    const double L = 0.12;
    for (int i = 0; i < 1500; ++i) {
      const double u = rng.uniform();
      p.add(rng.uniform() * L, rng.uniform() * L, rng.uniform() * L, 0.001 * std::pow(10.0, u * u), 2500);
    }
    // grains straddling z = 0 / lz and x = 0 / lx
    p.add(0.3 * L, 0.5 * L, 1e-6, 0.01, 2500);
    p.add(0.9 * L, 0.5 * L, L - 1e-6, 0.005, 2500);
    p.add(L - 1e-6, 0.2 * L, L - 2e-6, 0.004, 2500);
    for (double off : {0.0, 0.013, 0.5 * L, 0.77 * L, L - 1e-9}) {
      const Box box = le_box(L, off, 1.0);
      for (double skin : {0.0, 0.002}) {
        PairList a, b;
        build_pairs(p, box, skin, a);
        build_pairs_brute_force(p, box, skin, b);
        CAPTURE(off);
        CAPTURE(skin);
        const auto pa = as_pairs(a);
        CHECK(pa.size() > 200);
        int across = 0;  // pairs through the sheared z boundary
        for (const auto& [i, j] : pa) across += std::abs(p.z[std::size_t(j)] - p.z[std::size_t(i)]) > 0.5 * L;
        CHECK(across > 3);
        CHECK(pa == as_pairs(b));
        CHECK(pa == pairs_by_images(p, box, skin));
      }
    }
  }

  TEST_CASE("LE compression schedule: linear by default; staged = fast ramp, then ramps and holds to phi") {
    const double l0 = 1.3, l1 = 1.0, phi = 0.658, phi0 = phi * std::pow(l1 / l0, 3.0);
    const auto frac = [&](double L) { return phi * std::pow(l1 / L, 3.0); };
    // stages 0: the former expression, bitwise (default runs are unchanged)
    for (double s : {1e-4, 0.25, 0.5, 0.999}) CHECK(scene::compression_side(s, l0, l1, phi, 0) == l0 + (l1 - l0) * s);
    for (int n : {0, 1, 6}) CHECK(scene::compression_side(1.0, l0, l1, phi, n) == l1);
    const int n = 6;
    const double f_fast = phi0 + scene::kCompressFastShare * (phi - phi0);
    CHECK(frac(scene::compression_side(scene::kCompressFastTime, l0, l1, phi, n)) == doctest::Approx(f_fast).epsilon(1e-12));
    // non-increasing, and flat over the second half of every cycle (the holds) at the cycle's target
    double prev = l0, held = 0;
    const int m = 20000;
    for (int q = 1; q <= m; ++q) {
      const double s = double(q) / m, L = scene::compression_side(s, l0, l1, phi, n);
      CHECK(L <= prev);
      if (L == prev) held += 1.0 / m;
      prev = L;
    }
    CHECK(held == doctest::Approx(0.5 * (1 - scene::kCompressFastTime)).epsilon(1e-3));
    for (int k = 0; k < n; ++k) {  // the middle of hold k: the fraction of k + 1 equal increments
      const double s = scene::kCompressFastTime + (1 - scene::kCompressFastTime) * (k + 0.75) / n;
      CHECK(frac(scene::compression_side(s, l0, l1, phi, n)) == doctest::Approx(f_fast + (phi - f_fast) * (k + 1) / n).epsilon(1e-12));
    }
  }

  TEST_CASE("a grain crossing the Lees-Edwards boundary keeps its velocity relative to the affine profile") {
    const double rate = 3.0, L = 0.2;
    for (int dir : {+1, -1}) {
      System s;
      s.box = le_box(L, 0.07, rate * L);
      s.params = ContactParams{1e4, 0.5, 2.0 / 7.0, 0.3};
      s.dt = 1e-4;
      s.skin = 0.002;
      const double z0 = dir > 0 ? L - 1e-5 : 1e-5;
      s.p.add(0.05, 0.1, z0, 0.01, 2500);
      const double c = 0.02;  // peculiar vx
      s.p.vx[0] = rate * z0 + c, s.p.vz[0] = dir * 0.5;
      s.initialise();
      const double x_expect = 0.05 + s.p.vx[0] * s.dt - dir * (0.07 + rate * L * s.dt);
      s.step();
      CAPTURE(dir);
      CHECK((dir > 0 ? s.p.z[0] < 0.01 : s.p.z[0] > L - 0.01));
      // The peculiar velocity changes only as without a crossing: by -rate vz dt (the grain
      // moves along the profile); the jump of vx by -/+ rate lz is exactly the jump of rate z.
      CHECK(s.p.vx[0] - rate * s.p.z[0] == doctest::Approx(c - rate * s.p.vz[0] * s.dt).epsilon(1e-9));
      double dx = s.p.x[0] - x_expect;
      dx -= L * std::round(dx / L);
      CHECK(std::abs(dx) < 1e-12);
    }
  }

  TEST_CASE("LE blow-up: a non-finite position or velocity is reported at the step it appears") {
    // Without walls the positions are checked by the drift (a non-finite one always fails its
    // box test) and only the velocities after the kick: every component, NaN and +-inf, at the
    // first step, naming the grain.
    const double inf = std::numeric_limits<double>::infinity(), nan = std::numeric_limits<double>::quiet_NaN();
    for (int field = 0; field < 6; ++field)
      for (double bad : {nan, inf, -inf}) {
        System s;
        s.box = le_box(0.2, 0.07, 0.6);
        s.params = ContactParams{1e4, 0.5, 2.0 / 7.0, 0.3};
        s.dt = 1e-4;
        s.skin = 0.002;
        s.p.add(0.05, 0.1, 0.1, 0.01, 2500);
        s.p.add(0.15, 0.1, 0.1, 0.01, 2500);
        s.initialise();
        s.step();
        std::vector<double>* v[6] = {&s.p.x, &s.p.y, &s.p.z, &s.p.vx, &s.p.wy, &s.p.vz};
        (*v[field])[1] = bad;
        std::string msg;
        try {
          s.step();
        } catch (const RuntimeFailure& e) {
          msg = e.what();
        }
        CAPTURE(field);
        CAPTURE(bad);
        CHECK(msg.find("particle 1") != std::string::npos);
        CHECK(msg.find("not finite") != std::string::npos);
      }
  }

  TEST_CASE("frictionless elastic LE run: momentum relative to the affine flow conserved") {
    const double rate = 20.0;
    System s = lattice_gas(7, 0.005, 0.0125, rate, 1.0, 0.0, 3);
    const auto P0 = peculiar_momentum(s, rate);
    double scale = 0;
    for (std::size_t i = 0; i < s.p.size(); ++i) scale += s.p.mass[i] * std::abs(s.p.vx[i] - rate * s.p.z[i]);
    int crossings = 0;
    std::vector<double> zp = s.p.z;
    for (int t = 0; t < 3000; ++t) {
      s.step();
      for (std::size_t i = 0; i < s.p.size(); ++i) crossings += std::abs(s.p.z[i] - zp[i]) > 0.5 * s.box.lz;
      zp = s.p.z;
    }
    const auto P1 = peculiar_momentum(s, rate);
    CAPTURE(crossings);
    CHECK(crossings > 20);
    CHECK(s.dissipated == 0.0);
    for (int a = 0; a < 3; ++a) CHECK(std::abs(P1[a] - P0[a]) < 1e-11 * scale);
  }
}

TEST_SUITE("cli/shear-sim-le") {
  const std::string sim = test::tool("shear-sim");
  const std::string gen = test::tool("gsd-gen");
  // The small LE case of the thread, resume and extension tests: 600 equal 2 cm grains written to
  // t/d.tsv, and the shear-sim command (--kn 2e4 --phi 0.58 --rate 4, 800 compression steps) with
  // `flags` (run length, output interval) added.
  std::string le600(const test::TempDir& t, const std::string& flags) {
    REQUIRE(test::run(gen + " --dist mono --diameter 0.02 -n 600 --seed 1 -o " + t.file("d.tsv")).status == 0);
    return sim + " --scene le --diameters " + t.file("d.tsv") + " --kn 2e4 --phi 0.58 --rate 4 " + flags +
           " --compress-steps 800 --quiet --tsv";
  }

  TEST_CASE("short LE shear run: linear mean vx(z) at the imposed rate, sigma_zz > 0, phi exact") {
    test::TempDir t;
    REQUIRE(test::run(gen + " --dist mono --diameter 0.02 -n 300 --seed 1 -o " + t.file("d.tsv")).status == 0);
    const auto r = test::run(sim + " --scene le --diameters " + t.file("d.tsv") +
                             " --kn 2e4 --phi 0.56 --rate 8.9 --strain 2 --output-every 0.1 --compress-steps 5000 "
                             "--quiet --tsv");
    REQUIRE(r.status == 0);
    const auto strain = column(r.out, "strain"), slope = column(r.out, "shear_rate_measured");
    const auto r2 = column(r.out, "profile_r2"), szz = column(r.out, "sigma_zz"), phi = column(r.out, "phi_s");
    const auto mu = column(r.out, "mu_eff");
    REQUIRE(strain.size() >= 21);
    double s = 0, s2 = 0, q = 0, m = 0;
    int n = 0;
    for (std::size_t k = 0; k < strain.size(); ++k) {
      CHECK(phi[k] == doctest::Approx(0.56).epsilon(1e-9));
      if (strain[k] < 1 - 1e-9) continue;
      s += slope[k], s2 += slope[k] * slope[k], q += r2[k], m += mu[k], ++n;
      CHECK(szz[k] > 0);
    }
    const double mean = s / n, sd = std::sqrt(std::max(0.0, s2 / n - mean * mean));
    CAPTURE(mean);
    CAPTURE(sd);
    // The mean of 11 rows within 4 standard errors of the imposed rate, and within 10 %.
    CHECK(std::abs(mean - 8.9) < 4 * sd / std::sqrt(double(n)) + 0.02 * 8.9);
    CHECK(std::abs(mean - 8.9) < 0.1 * 8.9);
    CHECK(q / n > 0.9);
    CHECK(m / n > 0.2);  // a sheared frictional packing resists (mu_eff ~ 0.5 at I ~ 0.3)
    CHECK(m / n < 0.8);
  }

  TEST_CASE("LE: one and two threads give the same bytes; resume equals an uninterrupted run") {
    test::TempDir t;
    const std::string base = le600(t, "--steps 600 --output-every 0.0005");
    const auto a = test::run(base + " --threads 1");
    const auto b = test::run(base + " --threads 2");
    REQUIRE(a.status == 0);
    REQUIRE(b.status == 0);
    CHECK(data_lines(a.out).size() > 1000);
    CHECK(data_lines(a.out) == data_lines(b.out));
    const auto c = test::run(base + " --checkpoint " + t.file("c.ckpt") + " --stop-after-steps 1100");
    CHECK(c.status == 143);
    const auto d = test::run(sim + " --resume " + t.file("c.ckpt") + " --quiet --tsv");
    REQUIRE(d.status == 0);
    // The interrupted run's rows followed by the resumed run's rows (it re-prints every row).
    CHECK(data_lines(d.out) == data_lines(a.out));
    // A checkpoint of another layout (the last character of its magic) is refused by name.
    std::string ck = test::slurp(t.file("c.ckpt"));
    REQUIRE(ck.size() > 8);
    CHECK(ck.compare(0, 8, "PSHLECK2") == 0);
    ck[7] = '1';
    std::ofstream(t.file("old.ckpt"), std::ios::binary) << ck;
    const auto e = test::run(sim + " --resume " + t.file("old.ckpt") + " --quiet --tsv");
    CHECK(e.status != 0);
    CHECK(e.err.find("Lees-Edwards checkpoint of layout 1, this build reads layout 2") != std::string::npos);
  }

  TEST_CASE("LE: a staged compression resumed mid-compression equals the uninterrupted run") {
    test::TempDir t;
    const std::string base = le600(t, "--steps 200 --output-every 0.0005");
    const auto lin = test::run(base);
    const auto a = test::run(base + " --compress-stages 3");
    REQUIRE(lin.status == 0);
    REQUIRE(a.status == 0);
    CHECK(a.out.find("# compression_stages: 3") != std::string::npos);
    CHECK(lin.out.find("compression_stages") == std::string::npos);  // default runs: unchanged attributes
    CHECK(data_lines(a.out) != data_lines(lin.out));                  // another compression path
    // interrupted in the third cycle's hold: the schedule comes back from the checkpoint
    const auto c = test::run(base + " --compress-stages 3 --checkpoint " + t.file("c.ckpt") + " --stop-after-steps 700");
    CHECK(c.status == 143);
    const auto d = test::run(sim + " --resume " + t.file("c.ckpt") + " --quiet --tsv");
    REQUIRE(d.status == 0);
    CHECK(data_lines(d.out) == data_lines(a.out));
  }

  TEST_CASE("LE: --resume --strain extends a finished run to the rows of the longer run") {
    test::TempDir t;
    const std::string base = le600(t, "--output-every 0.004");
    const auto a = test::run(base + " --strain 0.04");
    REQUIRE(a.status == 0);
    const auto b = test::run(base + " --strain 0.02 --checkpoint " + t.file("c.ckpt"));
    REQUIRE(b.status == 0);
    const auto c = test::run(sim + " --resume " + t.file("c.ckpt") + " --strain 0.04 --quiet --tsv");
    REQUIRE(c.status == 0);
    CHECK(c.out.find("# resume_changes: --strain 0.04") != std::string::npos);
    // Every row of the uninterrupted run in order; at most one extra (the old end).
    const auto rows = [](const std::string& text) {
      std::vector<std::string> r;
      std::istringstream in(data_lines(text));
      for (std::string line; std::getline(in, line);) r.push_back(line);
      return r;
    };
    const auto ra = rows(a.out), rc = rows(c.out);
    REQUIRE(ra.size() > 10);
    std::size_t k = 0, extra = 0;
    for (const auto& row : rc) (k < ra.size() && row == ra[k]) ? ++k : ++extra;
    CHECK(k == ra.size());
    CHECK(extra <= 1);
    // The time step cannot change mid-run.
    const auto d = test::run(sim + " --resume " + t.file("c.ckpt") + " --dt-frac 0.01 --quiet");
    CHECK(d.status == 2);
    CHECK(d.err.find("only for a checkpoint of the start of the shear") != std::string::npos);
  }

  TEST_CASE("LE: the collision-overlap bound (omega <= 0.05 d_max/d_min) refuses just above, runs below") {
    // omega_L = rate d_max^(3/2) sqrt(rho/kn) depends on rate and kn only (no pressure): the box
    // has the cell's bound (docs/extremes.md, bound 2). 1000 grains of 2 cm, kn = 2e4 N/m:
    // omega_L = 1.0e-3 s x rate, the bound at rate = 50/s.
    scene::LeBoxConfig c;
    c.diameters.assign(1000, 0.02);
    c.kn = 2e4, c.phi = 0.58, c.strain = 1;
    const double per_rate = 0.02 * std::sqrt(0.02) * std::sqrt(c.density / c.kn);
    c.rate = 1.01 * scene::kMaxCollisionOmegaLargest / per_rate;
    try {
      scene::validate(c);
      FAIL("accepted omega_L = 1.01 of the bound");
    } catch (const UsageError &e) {
      const std::string msg = e.what();
      CHECK(msg.find("--rate") != std::string::npos);
      CHECK(msg.find("omega") != std::string::npos);
      CHECK(msg.find("--kn to at least") != std::string::npos);
    }
    c.rate = 0.99 * scene::kMaxCollisionOmegaLargest / per_rate;
    CHECK_NOTHROW(scene::validate(c));
    // The warning band of the cell applies too (omega_L above a quarter of the bound), and equal
    // spheres get no crystallisation warning in the periodic box.
    CHECK(scene::warnings(c).size() == 1);
    CHECK(scene::warnings(c)[0].find("omega") != std::string::npos);
    c.rate = 1.01 * scene::kWarnCollisionOmegaLargest / per_rate;
    CHECK(scene::warnings(c).size() == 1);
    c.rate = 0.99 * scene::kWarnCollisionOmegaLargest / per_rate;
    CHECK(scene::warnings(c).empty());
  }

  TEST_CASE("LE: bad inputs exit 2 and name the flag") {
    test::TempDir t;
    REQUIRE(test::run(gen + " --dist mono --diameter 0.02 -n 300 --seed 1 -o " + t.file("d.tsv")).status == 0);
    const std::string ok = " --diameters " + t.file("d.tsv") + " --kn 2e4 --rate 1 --strain 1";
    const std::pair<std::string, std::string> cases[] = {
        {" --scene le" + ok, "--phi"},
        {" --scene le" + ok + " --phi 0.8", "--phi"},
        {" --scene le" + ok + " --phi 0.2", "--phi"},
        {" --scene le" + ok + " --phi 0.58 --pressure -100", "--pressure"},
        {" --scene le" + ok + " --phi 0.58 --kappa 1e3", "--kappa"},
        {" --scene le" + ok + " --phi 0.58 --lx 0.2", "--lx"},
        {" --scene le --diameters " + t.file("d.tsv") + " --rate 1 --strain 1 --phi 0.58", "--kn"},
        {" --scene le" + ok + " --phi 0.58 --compress-steps 0", "--compress-steps"},
        {" --scene le" + ok + " --phi 0.58 --compress-stages -1", "--compress-stages"},
        {ok + " --pressure 100 --compress-stages 2", "--compress-stages"},
        {" --scene le" + ok + " --phi 0.58 --rate 1e5", "--rate"},
        {" --scene box" + ok + " --phi 0.58", "--scene"},
        {ok + " --pressure 100 --phi 0.58", "--phi"},
    };
    for (const auto& [args, flag] : cases) {
      const auto r = test::run(sim + args);
      CAPTURE(args);
      CHECK(r.status == 2);
      CHECK(r.err.find(flag) != std::string::npos);
    }
    // too few grains for a cube of at least 2 (d_max + skin)
    REQUIRE(test::run(gen + " --dist mono --diameter 0.02 -n 4 --seed 1 -o " + t.file("d4.tsv")).status == 0);
    const auto r = test::run(sim + " --scene le --diameters " + t.file("d4.tsv") + " --kn 2e4 --rate 1 --strain 1 --phi 0.5");
    CHECK(r.status == 2);
    CHECK(r.err.find("--phi") != std::string::npos);
  }
}

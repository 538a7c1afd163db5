// Shear-cell scene (issue 3, test 6): a short steady shear run of a few hundred grains. The
// time-averaged bulk normal stress equals the target pressure, the time-averaged velocity
// profile is linear with the imposed rate, and the plate loads balance the bulk stresses.
#include <algorithm>
#include <doctest/doctest.h>

#include <cmath>
#include <numbers>
#include <sstream>
#include <string>
#include <vector>

#include "polyshear/core/errors.h"
#include "polyshear/core/rng.h"
#include "polyshear/scene/shear_cell.h"

// Relative comparison: doctest::Approx adds an absolute scale of 1 by default, which would make
// tolerances on small quantities (seconds, m/s) meaningless.
inline doctest::Approx approx_rel(double v) { return doctest::Approx(v).scale(0.0); }

using namespace polyshear;
using namespace polyshear::scene;

namespace {

ShearCellConfig small_cell(int n, double strain, std::uint64_t seed = 3) {
  ShearCellConfig c;
  Rng rng(seed);
  for (int k = 0; k < n; ++k) c.diameters.push_back(0.008 + 0.004 * rng.uniform());
  c.pressure = 1000;
  c.rate = 3.16;  // I ~ 0.05 with d ~ 1 cm, rho 2500
  c.kappa = 1000;
  c.strain = strain;
  c.output_every = 0.01;
  c.seed = seed;
  c.dist = "uniform";
  c.command = "test";
  return c;
}

std::size_t col(const rw::RunWriter& w, const std::string& name) {
  const auto& n = w.series_names();
  for (std::size_t k = 0; k < n.size(); ++k)
    if (n[k] == name) return k;
  FAIL("no series " << name);
  return 0;
}

}  // namespace

TEST_SUITE("slow/shear-sim") {
  TEST_CASE("test 6: steady shear: sigma_zz = P within 2%, linear profile at the imposed rate, walls balance") {
    ShearCell cell(small_cell(400, 5.0));
    REQUIRE(cell.run({}));
    const auto& w = cell.writer();
    const auto& rows = w.state().rows;
    const double P = 1000, rate = 3.16;
    double n = 0, szz = 0, top = 0, bot = 0, tau = 0, ttop = 0, tbot = 0;
    std::vector<double> prof;
    std::vector<double> cnt;
    for (const auto& r : rows) {
      if (r.scalars[col(w, "strain")] < 1.0) continue;  // transient
      n += 1;
      szz += r.scalars[col(w, "sigma_zz")] + r.scalars[col(w, "sigma_kin_zz")];
      top += r.scalars[col(w, "wall_sigma_n_top")];
      bot += r.scalars[col(w, "wall_sigma_n_bottom")];
      tau += r.scalars[col(w, "tau")] - r.scalars[col(w, "sigma_kin_xz")];
      ttop += r.scalars[col(w, "wall_tau_top")];
      tbot += r.scalars[col(w, "wall_tau_bottom")];
      prof.resize(r.vx_profile.size(), 0.0), cnt.resize(r.vx_profile.size(), 0.0);
      for (std::size_t b = 0; b < r.vx_profile.size(); ++b)
        if (std::isfinite(r.vx_profile[b])) prof[b] += r.vx_profile[b], cnt[b] += 1;
    }
    REQUIRE(n > 300);
    // Energy balance over the averaging window: plate work = change of kinetic + elastic energy
    // + energy dissipated by dashpots and sliding, to the O(dt^2) accuracy of the integrator.
    {
      const rw::SeriesRow* first = nullptr;
      for (const auto& r : rows)
        if (!first && r.scalars[col(w, "strain")] >= 1.0) first = &r;
      const auto& last = rows.back();
      auto v = [&](const rw::SeriesRow& r, const char* k) { return r.scalars[col(w, k)]; };
      const double W = v(last, "plate_work") - v(*first, "plate_work");
      const double dE = v(last, "kinetic_energy") + v(last, "elastic_energy") -
                        v(*first, "kinetic_energy") - v(*first, "elastic_energy");
      const double D = v(last, "energy_dissipated") - v(*first, "energy_dissipated");
      CAPTURE(W);
      CHECK(W > 0);
      CHECK(std::abs(W - dE - D) < 0.01 * W);
    }
    szz /= n, top /= n, bot /= n, tau /= n, ttop /= n, tbot /= n;
    CAPTURE(szz);
    CAPTURE(top);
    CAPTURE(bot);
    CHECK(szz == approx_rel(P).epsilon(0.02));
    // Momentum balance: both plates carry the bulk normal and shear stress.
    CHECK(top == approx_rel(szz).epsilon(0.02));
    CHECK(bot == approx_rel(szz).epsilon(0.02));
    CAPTURE(tau);
    CHECK(tau > 0.2 * P);  // a frictional packing in flow: mu_eff ~ 0.3-0.4
    CHECK(ttop == approx_rel(tau).epsilon(0.05));
    CHECK(tbot == approx_rel(tau).epsilon(0.05));
    // Time-averaged profile: least squares over the bins.
    const auto& z = w.state().vx_profile_z;
    REQUIRE(z.size() == prof.size());
    double m = 0, sz = 0, sv = 0, szz2 = 0, szv = 0, svv = 0;
    for (std::size_t b = 0; b < z.size(); ++b) {
      if (cnt[b] < 0.5 * n) continue;
      const double v = prof[b] / cnt[b];
      m += 1, sz += z[b], sv += v, szz2 += z[b] * z[b], szv += z[b] * v, svv += v * v;
    }
    REQUIRE(m >= 4);
    const double czz = szz2 - sz * sz / m, czv = szv - sz * sv / m, cvv = svv - sv * sv / m;
    const double slope = czv / czz, r2 = czv * czv / (czz * cvv);
    CAPTURE(slope);
    CHECK(r2 > 0.98);
    CHECK(slope == approx_rel(rate).epsilon(0.05));
  }
}

TEST_SUITE("unit/shear-sim") {
  TEST_CASE("validation names the flag and the range") {
    auto c = small_cell(50, 1.0);
    auto expect = [&](auto mutate, const std::string& flag) {
      ShearCellConfig x = c;
      mutate(x);
      try {
        validate(x);
        FAIL("accepted a bad " << flag);
      } catch (const UsageError& e) {
        CHECK(std::string(e.what()).find(flag) != std::string::npos);
      }
    };
    expect([](ShearCellConfig& x) { x.en = 0; }, "--en");
    expect([](ShearCellConfig& x) { x.en = 1.5; }, "--en");
    expect([](ShearCellConfig& x) { x.mu = 5e-5; }, "--mu");
    expect([](ShearCellConfig& x) { x.mu = -1; }, "--mu");
    expect([](ShearCellConfig& x) { x.dt_frac = 0.3; }, "--dt-frac");
    expect([](ShearCellConfig& x) { x.pressure = -1; }, "--pressure");
    expect([](ShearCellConfig& x) { x.rate = 0; }, "--rate");
    expect([](ShearCellConfig& x) { x.kn = 1e5; x.kappa = 1e3; }, "--kn");
    expect([](ShearCellConfig& x) { x.lx = 0.01; }, "--lx");
    expect([](ShearCellConfig& x) { x.density = 0; }, "--density");
    expect([](ShearCellConfig& x) { x.diameters[3] = -1; }, "--diameters");
    expect([](ShearCellConfig& x) { x.steps = 10; }, "--strain and --steps");
    // accepted extremes
    for (double mu : {0.0, 1e-4, 1.0}) {
      ShearCellConfig x = c;
      x.mu = mu;
      CHECK_NOTHROW(validate(x));
    }
  }

  TEST_CASE("collision overlap estimate: formula, scaling, and the refused 10:1 corner") {
    // Monodisperse: E = (I/2) sqrt(pi/(6 kappa)) with I = rate d sqrt(rho/P).
    ShearCellConfig m;
    m.diameters.assign(10, 0.02);
    m.pressure = 1000, m.rate = 31.6, m.kappa = 1000, m.strain = 1;
    const double I = m.rate * 0.02 * std::sqrt(m.density / m.pressure);
    CHECK(collision_overlap_estimate(m) == approx_rel(0.5 * I * std::sqrt(std::numbers::pi / 6000)).epsilon(1e-12));
    ShearCellConfig m2 = m;
    m2.rate *= 2, m2.kappa *= 4;  // E ~ rate / sqrt(kappa): unchanged
    CHECK(collision_overlap_estimate(m2) == approx_rel(collision_overlap_estimate(m)).epsilon(1e-12));
    m2.kappa = kUnset, m2.kn = 1000 * m.pressure * 0.02;  // --kn gives the same as the equivalent --kappa
    CHECK(collision_overlap_estimate(m2) == approx_rel(2 * collision_overlap_estimate(m)).epsilon(1e-12));
    CHECK_NOTHROW(validate(m));  // mono at I = 1, kappa = 1e3: E = 0.011
    // D3, eta = 2, [1, 10] cm (inverse CDF of C = 1 - (d/dmin)^-eta, truncated at dmax).
    ShearCellConfig d3 = m;
    d3.diameters.clear();
    Rng rng(7);
    const double dmin = 0.01, dmax = 0.1, cmax = 1 - std::pow(dmin / dmax, 2.0);
    for (int k = 0; k < 4000; ++k) d3.diameters.push_back(dmin * std::pow(1 - cmax * rng.uniform(), -0.5));
    d3.diameters.push_back(dmax), d3.diameters.push_back(dmin);
    double n = 0, sd = 0, sv = 0, sdv = 0;
    for (double x : d3.diameters) n += 1, sd += x, sv += x * x * x, sdv += x * x * x * x;
    const double v_in = std::sqrt(m.pressure / m.density);
    // I = 1 with the number-mean diameter (the old validation setting) and kappa = 1e3: refused,
    // E about 0.8 (3 of 4 such runs stopped on the overlap check); the message names the flags.
    d3.rate = 1.0 * v_in / (sd / n), d3.kappa = 1000;
    CHECK(collision_overlap_estimate(d3) > 0.5);
    try {
      validate(d3);
      FAIL("accepted the D3 corner");
    } catch (const UsageError& e) {
      CHECK(std::string(e.what()).find("--rate") != std::string::npos);
      CHECK(std::string(e.what()).find("collision overlap") != std::string::npos);
    }
    // The validation's setting: I_cw = 1 (d_aw, the paper's inertial number) and kappa = 1e4: E < 0.1.
    d3.rate = 1.0 * v_in / (sdv / sv), d3.kappa = 1e4;
    CHECK(collision_overlap_estimate(d3) < 0.1);
    CHECK_NOTHROW(validate(d3));
  }

  TEST_CASE("compaction reaches the target pressure; strain counts from its end") {
    auto c = small_cell(150, 0.02);
    ShearCell cell(c);
    REQUIRE(cell.run({}));
    const auto& rows = cell.writer().state().rows;
    REQUIRE(rows.size() >= 2);
    const auto& w = cell.writer();
    CHECK(rows.front().scalars[col(w, "strain")] == 0.0);
    CHECK(rows.front().scalars[col(w, "time")] == 0.0);
    CHECK(rows.front().scalars[col(w, "wall_sigma_n_top")] == approx_rel(1000).epsilon(0.1));
    CHECK(rows.front().scalars[col(w, "phi_s")] > 0.5);
    CHECK(rows.back().scalars[col(w, "strain")] == approx_rel(0.02).epsilon(1e-3));
    CHECK(cell.compaction_end_time() > 0);
  }

  TEST_CASE("compaction of a frictional column under a heavy plate (small rate) does not crush it") {
    // Regression (docs/validation.md): 200 grains of 2 cm, mu_p = 0.9, e_n = 0.1, I = 1e-3 (the
    // plate mass M ~ 1/rate is about 70 times the grains' mass). The servo used to take over at the
    // approach speed and the plate's M v^2/2 overlapped two grains by half a radius at step 7007.
    ShearCellConfig c;
    c.diameters.assign(200, 0.02);
    c.pressure = 1000, c.rate = 0.0316227766, c.kappa = 1000, c.mu = 0.9, c.en = 0.1;
    c.strain = 0.002, c.output_every = 0.001;
    ShearCell cell(c);
    REQUIRE_NOTHROW(cell.run({}));
    const auto& w = cell.writer();
    const auto& first = w.state().rows.front();
    // Static load: the largest overlap is a few times d/kappa = 0.001 d; 0.05 d is far from it
    // and far below the blow-up bound 0.25 d.
    CHECK(first.scalars[col(w, "max_overlap")] < 0.05);
    CHECK(first.scalars[col(w, "wall_sigma_n_top")] == approx_rel(1000).epsilon(0.1));
  }

  TEST_CASE(
      "compaction with the light plate: I = 1e-4 at kappa = 1e2 compacts (it crushed before)") {
    // Regression (docs/extremes.md, bound 3): 52 grains of 5 cm in a 3 x 3 d box, I = 1e-4,
    // kappa = 1e2, dt = t_c/20. The shear's plate mass M ~ 1/rate is about 1000 times the grains'
    // mass; compacting with it crushed the packing (overlap beyond half a radius within the first
    // few thousand steps, at dt and dt/2). The compaction plate now has the grains' mass.
    ShearCellConfig c;
    c.diameters.assign(52, 0.05);
    c.lx = c.ly = 0.15;
    c.pressure = 1000, c.kappa = 100, c.mu = 0.3, c.en = 0.5, c.dt_frac = 0.05;
    c.rate = 1e-4 * std::sqrt(c.pressure / c.density) / 0.05;
    c.strain = 1e-4, c.output_every = 5e-5;
    ShearCell cell(c);
    double grains = 0;
    for (double d : c.diameters)
      grains += c.density * std::numbers::pi / 6 * d * d * d;
    CHECK(cell.compaction_mass() == approx_rel(grains).epsilon(1e-12));
    REQUIRE_NOTHROW(cell.run({}));
    const auto &w = cell.writer();
    const auto &first = w.state().rows.front();
    // Static load at kappa = 1e2: the largest overlap is 6-16 / kappa (docs/extremes.md), far below
    // the blow-up bound 0.25; the plate carries the target stress; the packing is dense.
    CHECK(first.scalars[col(w, "max_overlap")] < 0.2);
    CHECK(first.scalars[col(w, "wall_sigma_n_top")] == approx_rel(1000).epsilon(0.1));
    CHECK(first.scalars[col(w, "phi_s")] > 0.5);
  }

  TEST_CASE(
      "up-front refusal: the dashpot bound names --dt-frac, --en and the bound; omega warns") {
    auto c = small_cell(50, 1.0);
    c.en = 0.05, c.dt_frac = 0.05; // 12-contact gamma dt = 1.8, bound dt-frac 0.022
    try {
      validate(c);
      FAIL("accepted e_n = 0.05 at t_c/20");
    } catch (const UsageError &e) {
      const std::string m = e.what();
      CHECK(m.find("--dt-frac") != std::string::npos);
      CHECK(m.find("--en") != std::string::npos);
      CHECK(m.find("dashpot stability bound 0.0219") != std::string::npos);
    }
    c.dt_frac = 0.02;
    CHECK_NOTHROW(validate(c));
    // omega = I_cw kappa^(-1/2) (d_max/d_aw)^(3/2) (d_max/d_min); mono at I = 0.9, kappa = 1e2:
    // 0.09.
    ShearCellConfig m;
    m.diameters.assign(10, 0.02);
    m.pressure = 1000, m.kappa = 100, m.strain = 1;
    m.rate = 0.9 * std::sqrt(m.pressure / m.density) / 0.02;
    CHECK(collision_omega(m) == approx_rel(0.09).epsilon(1e-12));
    CHECK(collision_omega_largest(m) == approx_rel(0.09).epsilon(1e-12)); // d_max/d_min = 1
    const auto count = [](const std::vector<std::string>& ws, const char* what) {
      return std::count_if(ws.begin(), ws.end(), [&](const std::string& x) { return x.find(what) != std::string::npos; });
    };
    // The warning band: omega_L in (0.0125, 0.05] warns and runs.
    m.rate *= 0.0124 / 0.09;
    CHECK(count(warnings(m), "omega") == 0);
    m.rate *= 0.0126 / 0.0124;
    CHECK(count(warnings(m), "omega") == 1);
    CHECK_NOTHROW(validate(m));
    m.rate *= 0.0499 / 0.0126;
    CHECK(count(warnings(m), "omega") == 1);
    CHECK_NOTHROW(validate(m)); // a warning, not a refusal
    // Equal spheres crystallise in the cell (docs/validation.md): warned; a 10 % spread is not.
    CHECK(count(warnings(m), "crystallise") == 1);
    for (std::size_t k = 0; k < m.diameters.size(); ++k) m.diameters[k] = 0.018 + 0.004 * double(k) / 9.0;
    m.rate /= 8;
    // d_max/d_min = 1.22, omega_L about 0.007 (kappa = 1e2 still warns of static overlaps, bound 6)
    CHECK(count(warnings(m), "omega") == 0);
    CHECK(count(warnings(m), "crystallise") == 0);
    CHECK(count(warnings(m), "static overlap") == 1);
    m.diameters.back() = 0.0215; // d_max/d_min = 1.19
    CHECK(count(warnings(m), "crystallise") == 1);
    // A column that will probably leave no measuring slab: N grains of 1 cm in the default 5 x 5
    // cm box (teeth and margin 1 cm) stand N pi d / (6 25 0.64) - d between the tooth tips at
    // solid fraction 0.64, above 2 --margin for N >= 92; validate refuses only N <= 47 (solid
    // fraction 0.5, empty valleys).
    ShearCellConfig col;
    col.pressure = 1000, col.kappa = 1e4, col.rate = 1, col.strain = 1;
    const char* slab = "measuring slab will probably be empty";
    col.diameters.assign(91, 0.01);
    CHECK(count(warnings(col), slab) == 1);
    CHECK_NOTHROW(validate(col));
    col.diameters.assign(92, 0.01);
    CHECK(count(warnings(col), slab) == 0);
    col.diameters.assign(91, 0.01);
    col.margin = 0.009;  // 2 --margin below the estimate 1.98 cm
    CHECK(count(warnings(col), slab) == 0);
  }

  TEST_CASE("up-front refusal: omega above 0.05 d_max/d_min is refused, just below it runs") {
    // docs/extremes.md, bound 2: the largest overlap is up to ~4 omega_L = 4 omega d_min/d_max of the
    // smallest diameter; the cell refuses omega_L > 0.05 (mono, a 3.16:1 mix), naming the flags,
    // d_max/d_min, the bound and the smallest kappa that would pass.
    for (double ratio : {1.0, 3.16}) {
      CAPTURE(ratio);
      ShearCellConfig c;
      for (int k = 0; k < 20; ++k) c.diameters.push_back(0.02 * std::pow(ratio, double(k) / 19.0));
      c.pressure = 1000, c.kappa = 1000, c.strain = 1;
      c.rate = 1.0; // omega_L scales as rate: set it to 1.01 and 0.99 of the bound
      const double per_rate = collision_omega_largest(c);
      CHECK(collision_omega(c) == approx_rel(per_rate * ratio).epsilon(1e-12));
      c.rate = 1.01 * kMaxCollisionOmegaLargest / per_rate;
      try {
        validate(c);
        FAIL("accepted omega_L = 1.01 of the bound");
      } catch (const UsageError &e) {
        const std::string msg = e.what();
        MESSAGE(msg);
        CHECK(msg.find("--rate") != std::string::npos);
        CHECK(msg.find("--kappa") != std::string::npos);
        const auto after = [&](const std::string &key) {
          const auto pos = msg.find(key);
          REQUIRE(pos != std::string::npos);
          return std::stod(msg.substr(pos + key.size()));
        };
        CHECK(after("(d_max/d_min = ") == approx_rel(c.diameters.back() / c.diameters.front()).epsilon(1e-9));
        CHECK(after("exceeds the bound ") == approx_rel(kMaxCollisionOmegaLargest).epsilon(1e-12));
        CHECK(msg.find("bound 0.05 d_max/d_min") != std::string::npos);
        // the smallest kappa that passes: kappa (omega_L / bound)^2 = 1000 x 1.01^2
        CHECK(after("--kappa to at least ") == approx_rel(1000 * 1.01 * 1.01).epsilon(1e-9));
      }
      ShearCellConfig k = c;
      k.kappa = 1000 * 1.01 * 1.01 * 1.0001; // that kappa passes
      CHECK_NOTHROW(validate(k));
      c.rate = 0.99 * kMaxCollisionOmegaLargest / per_rate;
      CHECK_NOTHROW(validate(c));
    }
  }

  TEST_CASE("--no-slip-compensation: the plate moves at exactly rate H(t)") {
    auto c = small_cell(150, 0.05);
    c.slip_compensation = false;
    ShearCell cell(c);
    REQUIRE(cell.run({}));
    const auto& w = cell.writer();
    const auto& rows = w.state().rows;
    REQUIRE(rows.size() >= 3);
    for (const auto& r : rows) {
      CHECK(r.scalars[col(w, "slip_factor")] == 1.0);
      if (r.scalars[col(w, "strain")] > 0)  // shear phase: vx = rate H (H one step earlier: 1e-4)
        CHECK(r.scalars[col(w, "plate_vx")] == approx_rel(c.rate * r.scalars[col(w, "height")]).epsilon(1e-4));
    }
  }
}

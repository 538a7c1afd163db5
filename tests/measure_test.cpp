// Bulk-slab observables (src/polyshear/measure): exact sphere-slab volumes, the contact stress of
// hand-built configurations (issue 3, validation test 5), contact statistics on a hand-built
// contact list, granular temperature and velocity profile on synthetic velocity fields.
#include "polyshear/measure/measure.h"

#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>
#include <string>
#include <vector>

#include "polyshear/core/rng.h"

using namespace polyshear;
using namespace polyshear::measure;

namespace {

constexpr double kPi = std::numbers::pi;

// Owning storage for particles and contacts, handing out the views measure/ reads.
struct Particles {
  std::vector<double> x, y, z, vx, vy, vz, r, m, wx, wy, wz, inertia;
  std::size_t add(double px, double py, double pz, double radius, double mass = 1.0) {
    x.push_back(px);
    y.push_back(py);
    z.push_back(pz);
    vx.push_back(0);
    vy.push_back(0);
    vz.push_back(0);
    r.push_back(radius);
    m.push_back(mass);
    return x.size() - 1;
  }
  ParticleView view() const {
    ParticleView v{x, y, z, vx, vy, vz, r, m};  // the optional spans default to empty
    v.wx = wx;
    v.wy = wy;
    v.wz = wz;
    v.inertia = inertia;
    return v;
  }
};

struct Contacts {
  std::vector<int> i, j, wall;
  std::vector<double> fx, fy, fz, lx, ly, lz, ov;
  void add(int a, int b, std::array<double, 3> f, std::array<double, 3> l, double overlap,
           int wall_id = -1) {
    i.push_back(a);
    j.push_back(b);
    wall.push_back(wall_id);
    fx.push_back(f[0]);
    fy.push_back(f[1]);
    fz.push_back(f[2]);
    lx.push_back(l[0]);
    ly.push_back(l[1]);
    lz.push_back(l[2]);
    ov.push_back(overlap);
  }
  ContactView view(bool with_wall_id = true) const {
    ContactView v{i, j, fx, fy, fz, lx, ly, lz, ov};  // wall_id defaults to empty
    if (with_wall_id) v.wall_id = wall;
    return v;
  }
};

// A simple cubic lattice of nx x ny columns and nz layers with spacing a, layer k at
// z = (k + 1/2) a, filling a periodic box lx = nx a, ly = ny a between plates at z = 0 and nz a.
// Every bond is loaded: vertical bonds and wall contacts carry normal force F and shear force T
// (the upper body drags the lower one in +x), x bonds carry P, y bonds Q (compressive).
struct Lattice {
  Particles p;
  Contacts c;
  double a, lx, ly;
  Lattice(int nx, int ny, int nz, double a_, double radius, double F, double T, double P, double Q)
      : a(a_), lx(nx * a_), ly(ny * a_) {
    auto id = [&](int ix, int iy, int iz) { return (iz * ny + iy) * nx + ix; };
    for (int iz = 0; iz < nz; ++iz)
      for (int iy = 0; iy < ny; ++iy)
        for (int ix = 0; ix < nx; ++ix)
          p.add((ix + 0.5) * a, (iy + 0.5) * a, (iz + 0.5) * a, radius);
    const double ov = 2 * radius - a;
    for (int iz = 0; iz < nz; ++iz)
      for (int iy = 0; iy < ny; ++iy)
        for (int ix = 0; ix < nx; ++ix) {
          const int k = id(ix, iy, iz);
          // x and y bonds to the next column (periodic): force on k points away from the partner.
          c.add(k, id((ix + 1) % nx, iy, iz), {-P, 0, 0}, {a, 0, 0}, ov);
          c.add(k, id(ix, (iy + 1) % ny, iz), {0, -Q, 0}, {0, a, 0}, ov);
          if (iz + 1 < nz) c.add(k, id(ix, iy, iz + 1), {T, 0, -F}, {0, 0, a}, ov);
          if (iz == 0) c.add(k, -1, {-T, 0, F}, {0, 0, -0.5 * a}, radius - 0.5 * a, 0);
          if (iz == nz - 1) c.add(k, -1, {T, 0, -F}, {0, 0, 0.5 * a}, radius - 0.5 * a, 1);
        }
  }
};

}  // namespace

TEST_SUITE("unit/measure") {
  TEST_CASE("sphere-slab intersection volumes are the exact spherical-cap volumes") {
    const double R = 0.37, zc = 1.3;
    const double full = 4.0 / 3.0 * kPi * R * R * R;
    CHECK(sphere_slab_volume(zc, R, zc - 2 * R, zc + 2 * R) ==
          doctest::Approx(full).epsilon(1e-14));
    CHECK(sphere_slab_volume(zc, R, zc, zc + 5 * R) == doctest::Approx(full / 2).epsilon(1e-14));
    // Slab through the centre, half-thickness R/2: pi (R^3 - R^3/12) = 11/16 of the sphere.
    CHECK(sphere_slab_volume(zc, R, zc - R / 2, zc + R / 2) ==
          doctest::Approx(full * 11.0 / 16.0).epsilon(1e-14));
    // A cap of height h = R/2 above the plane z = zc + R/2: pi h^2 (3R - h)/3.
    const double h = R / 2;
    CHECK(sphere_slab_volume(zc, R, zc + R - h, zc + 10) ==
          doctest::Approx(kPi * h * h * (3 * R - h) / 3).epsilon(1e-14));
    CHECK(sphere_slab_volume(zc, R, zc + R, zc + 2 * R) == 0.0);
    CHECK(sphere_slab_volume(zc, R, zc - 3 * R, zc - R) == 0.0);
    // Additivity over thin slices.
    double sum = 0;
    for (int k = 0; k < 37; ++k)
      sum += sphere_slab_volume(zc, R, zc - R + k * (2 * R / 37), zc - R + (k + 1) * (2 * R / 37));
    CHECK(sum == doctest::Approx(full).epsilon(1e-13));
  }

  TEST_CASE("phi_s of a simple cubic lattice is pi/6 for a slab of whole layers at any offset") {
    // Touching spheres (R = a/2): any slab whose height is an integer number of lattice spacings
    // holds exactly the volume of that many layers, whatever its offset.
    const double a = 0.002;
    Lattice L(3, 2, 10, a, 0.5 * a, 0, 0, 0, 0);
    for (double off : {0.0, 0.137, 0.5, 0.77}) {
      const Slab s{(2 + off) * a, (4 + off) * a, L.lx, L.ly};
      CHECK(solid_fraction(L.p.view(), s) == doctest::Approx(kPi / 6).epsilon(1e-12));
    }
    // A thin slab of height a/2 centred on a layer cuts each sphere of that layer alone, through
    // its centre, at +-R/2: phi = (11/16)(4/3 pi R^3) / (a^2 a/2) = 11 pi / 48.
    const Slab thin{4.25 * a, 4.75 * a, L.lx, L.ly};
    CHECK(solid_fraction(L.p.view(), thin) == doctest::Approx(11 * kPi / 48).epsilon(1e-12));
  }

  TEST_CASE("segment fraction inside the slab") {
    CHECK(segment_fraction_in_slab(0.5, 0.8, 0.8, 1.6) == doctest::Approx(0.625));
    CHECK(segment_fraction_in_slab(1.3, -0.8, 0.8, 1.6) == doctest::Approx(0.625));
    CHECK(segment_fraction_in_slab(1.0, 0.2, 0.8, 1.6) == 1.0);
    CHECK(segment_fraction_in_slab(0.0, 0.5, 0.8, 1.6) == 0.0);
    CHECK(segment_fraction_in_slab(0.0, 2.0, 0.8, 1.6) == doctest::Approx(0.4));
    CHECK(segment_fraction_in_slab(1.0, 0.0, 0.8, 1.6) == 1.0);
    CHECK(segment_fraction_in_slab(1.6, 0.0, 0.8, 1.6) == 0.0);
  }

  TEST_CASE(
      "validation test 5: stress tensor of a hand-built configuration equals the hand value") {
    // Slab 0.8 <= z < 1.6 in a 2 x 2 periodic box: V = 3.2.
    //   particle 0 at z = 0.5 (r 0.52) touches the bottom plate and particle 1;
    //   particle 1 at z = 1.3 (r 0.5)  touches the top plate (contact point z = 1.79);
    //   particle 2 at z = 1.3 (r 0.45) touches particle 1 across the periodic x boundary.
    Particles p;
    p.add(0.1, 0.2, 0.5, 0.52);
    p.add(0.7, 0.2, 1.3, 0.50);
    p.add(1.9, 0.2, 1.3, 0.45);
    Contacts c;
    // grain-grain, straddles the lower slab boundary: weight (1.3 - 0.8)/0.8 = 0.625
    c.add(0, 1, {-0.3, 0.1, -2.0}, {0.6, 0, 0.8}, 0.02);
    // bottom plate, branch entirely below the slab: weight 0
    c.add(0, -1, {0.25, 0, 3.0}, {0, 0, -0.5}, 0.02, 0);
    // top plate, branch from z = 1.3 to 1.79 straddles the upper boundary: weight 0.3/0.49
    c.add(1, -1, {0.4, -0.05, -1.5}, {0, 0, 0.49}, 0.01, 1);
    // grain-grain across the periodic boundary (minimum image 0.7 - 1.9 + 2 = 0.8), horizontal at
    // z = 1.3 inside the slab: weight 1
    c.add(2, 1, {-5.0, 0.0, 0.3}, {0.8, 0, 0}, 0.15);
    const Slab s{0.8, 1.6, 2.0, 2.0};
    const Observables o = measure_all(p.view(), c.view(), s, 0.0, 4);
    const Tensor3& t = o.sigma_contact;
    // sigma_ab = -(1/3.2) [0.625 f0a l0b + (0.3/0.49) f2a l2b + f3a l3b], by hand:
    CHECK(t[0][0] == doctest::Approx(4.1125 / 3.2).epsilon(1e-13));  // -(0.625*-0.3*0.6 + -5*0.8)
    CHECK(t[1][1] == doctest::Approx(0.0).epsilon(1e-13));
    CHECK(t[2][2] == doctest::Approx(1.45 / 3.2).epsilon(1e-13));    // -(0.625*-2*0.8 + -1.5*0.3)
    CHECK(t[0][2] == doctest::Approx(0.03 / 3.2).epsilon(1e-13));    // -(0.625*-0.3*0.8 + 0.4*0.3)
    CHECK(t[2][0] == doctest::Approx(0.51 / 3.2).epsilon(1e-13));    // -(0.625*-2*0.6 + 0.3*0.8)
    CHECK(t[1][2] == doctest::Approx(-0.035 / 3.2).epsilon(1e-13));  // -(0.625*0.1*0.8 + -0.05*0.3)
    CHECK(t[1][0] == doctest::Approx(-0.0375 / 3.2).epsilon(1e-13));  // -(0.625*0.1*0.6)
    CHECK(t[0][1] == 0.0);
    CHECK(t[2][1] == 0.0);
    CHECK(o.sigma_n == t[2][2]);
    CHECK(o.tau == -t[0][2]);
    CHECK(o.mu_eff == doctest::Approx(-0.03 / 1.45).epsilon(1e-13));
    CHECK(o.n_contacts_slab == doctest::Approx(0.625 + 0.3 / 0.49 + 1.0).epsilon(1e-14));
    // Wall loads: force on a plate = minus the forces on its grains, per area 4.
    CHECK(o.walls.force_bottom[2] == doctest::Approx(-3.0));
    CHECK(o.walls.sigma_n_bottom == doctest::Approx(0.75));
    CHECK(o.walls.tau_bottom == doctest::Approx(-0.0625));
    CHECK(o.walls.sigma_n_top == doctest::Approx(0.375));
    CHECK(o.walls.tau_top == doctest::Approx(0.1));
    CHECK(o.walls.force_top[1] == doctest::Approx(0.05));
    // Largest overlap relative to the smaller diameter: contact 3, 0.15 / 0.9.
    CHECK(o.max_overlap == doctest::Approx(0.15 / 0.9).epsilon(1e-14));
    // Without wall ids the plate loads are unknown, the bulk stress is unchanged.
    const Observables o2 = measure_all(p.view(), c.view(false), s, 0.0, 4);
    CHECK(std::isnan(o2.walls.sigma_n_top));
    CHECK(o2.sigma_contact == t);
    // A separated neighbour pair (overlap <= 0) in the list changes nothing.
    c.add(2, 0, {7.0, 7.0, 7.0}, {1.8, 0, -0.8}, -0.01);
    c.add(2, -1, {7.0, 7.0, 7.0}, {0, 0, 0.4}, 0.0, 1);
    const Observables o3 = measure_all(p.view(), c.view(), s, 0.0, 4);
    CHECK(o3.sigma_contact == t);
    CHECK(o3.walls.sigma_n_top == o.walls.sigma_n_top);
    CHECK(o3.contacts.Z_c == o.contacts.Z_c);
  }

  TEST_CASE(
      "loaded lattice: slab stress is exact for any slab of whole layers and balances the walls") {
    const double a = 0.004, F = 2.5, T = 0.7, P = 1.9, Q = 1.1;
    Lattice L(3, 2, 6, a, 0.51 * a, F, T, P, Q);
    const double a2 = a * a;
    // Slabs cutting bonds (offset 0.37 a), and one cutting the bottom wall branches (from 0.2 a).
    for (double z_lo : {1.37 * a, 0.2 * a, 2.0 * a}) {
      CAPTURE(z_lo / a);
      const int layers = z_lo < 0.5 * a ? 2 : 3;
      const Slab s{z_lo, z_lo + layers * a, L.lx, L.ly};
      const Observables o = measure_all(L.p.view(), L.c.view(), s, 0.0, 3);
      const Tensor3& t = o.sigma_contact;
      CHECK(t[2][2] == doctest::Approx(F / a2).epsilon(1e-12));
      CHECK(t[0][0] == doctest::Approx(P / a2).epsilon(1e-12));
      CHECK(t[1][1] == doctest::Approx(Q / a2).epsilon(1e-12));
      CHECK(o.tau == doctest::Approx(T / a2).epsilon(1e-12));
      CHECK(std::abs(t[2][0]) < 1e-12 * F / a2);
      CHECK(std::abs(t[0][1]) + std::abs(t[1][2]) < 1e-12 * F / a2);
      CHECK(o.mu_eff == doctest::Approx(T / F).epsilon(1e-12));
      // Plates: the grains push both plates apart with F per column and drag them with T.
      CHECK(o.walls.sigma_n_top == doctest::Approx(o.sigma_n).epsilon(1e-12));
      CHECK(o.walls.sigma_n_bottom == doctest::Approx(o.sigma_n).epsilon(1e-12));
      CHECK(o.walls.tau_top == doctest::Approx(o.tau).epsilon(1e-12));
      CHECK(o.walls.tau_bottom == doctest::Approx(o.tau).epsilon(1e-12));
      // Static lattice: no velocity, no kinetic stress, no temperature.
      CHECK(o.T_g == 0.0);
      CHECK(o.sigma_kinetic[2][2] == 0.0);
      CHECK(o.contacts.Z_c == doctest::Approx(6.0));  // interior layers: 6; edge layers: 5 + wall
      CHECK(o.max_overlap == doctest::Approx(0.02 * a / (1.02 * a)).epsilon(1e-12));
    }
  }

  TEST_CASE(
      "force chains in equilibrium: the slab traction is exact for any slab, and balances the "
      "plates") {
    // Random, strongly inhomogeneous force-balanced networks: chains of grains from the bottom
    // plate (z = 0) to the top plate (z = H), each link carrying the same force vector G_chain
    // (every grain is in force balance), with a random, even non-monotonic path in z. The force
    // through every horizontal plane is then sum G, so the slab stress components sigma_zz and
    // sigma_xz must equal sum G_z / A and sum G_x / A for ANY slab, however thin or placed.
    Rng rng(2024);
    const double H = 0.1, lx = 0.05, ly = 0.04, A = lx * ly;
    Particles p;
    Contacts c;
    double Gx = 0, Gz = 0;
    for (int chain = 0; chain < 8; ++chain) {
      const double G[3] = {2 * rng.uniform() - 1, 2 * rng.uniform() - 1, 0.5 + rng.uniform()};
      Gx += G[0];
      Gz += G[2];
      const int n = 15;
      const double step = H / (n + 1);
      double px = lx * rng.uniform(), py = ly * rng.uniform();
      int prev = -1;
      double prev_pos[3] = {0, 0, 0};
      for (int k = 0; k < n; ++k) {
        const double pz =
            std::clamp(step * (k + 1) + 1.5 * step * (2 * rng.uniform() - 1), 0.02 * H, 0.98 * H);
        px += 0.3 * step * (2 * rng.uniform() - 1);
        py += 0.3 * step * (2 * rng.uniform() - 1);
        const int id = static_cast<int>(p.add(px, py, pz, 0.004));
        if (prev < 0) {
          c.add(id, -1, {G[0], G[1], G[2]}, {0.1 * step, 0, -pz}, 1e-4, 0);  // bottom plate
        } else {
          c.add(prev, id, {-G[0], -G[1], -G[2]},
                {px - prev_pos[0], py - prev_pos[1], pz - prev_pos[2]}, 1e-4);
        }
        prev = id;
        prev_pos[0] = px;
        prev_pos[1] = py;
        prev_pos[2] = pz;
      }
      c.add(prev, -1, {-G[0], -G[1], -G[2]}, {-0.1 * step, 0, H - prev_pos[2]}, 1e-4, 1);
    }
    for (int trial = 0; trial < 20; ++trial) {
      const double z_lo = H * rng.uniform();
      const double z_hi = z_lo + (H - z_lo) * std::max(1e-3, rng.uniform());
      CAPTURE(z_lo);
      CAPTURE(z_hi);
      const Observables o = measure_all(p.view(), c.view(), Slab{z_lo, z_hi, lx, ly}, 0.0, 3);
      CHECK(o.sigma_n == doctest::Approx(Gz / A).epsilon(1e-9));
      CHECK(o.sigma_contact[0][2] == doctest::Approx(Gx / A).epsilon(1e-9));
      CHECK(o.walls.sigma_n_top == doctest::Approx(o.sigma_n).epsilon(1e-12));
      CHECK(o.walls.sigma_n_bottom == doctest::Approx(o.sigma_n).epsilon(1e-9));
      CHECK(o.walls.tau_top == doctest::Approx(o.tau).epsilon(1e-9));
      CHECK(o.walls.tau_bottom == doctest::Approx(o.tau).epsilon(1e-9));
    }
  }

  TEST_CASE("contact statistics on a hand-built contact list") {
    Particles p;
    const double r[7] = {0.1, 0.2, 0.3, 0.15, 0.25, 0.05, 0.4};
    for (int k = 0; k < 6; ++k) p.add(0.1 * k, 0, 1.0, r[k]);
    p.add(0, 0, 5.0, r[6]);  // particle 6: outside the slab; its contact still counts for 2
    Contacts c;
    c.add(0, 1, {0, 0, 0}, {0, 0, 0}, 1e-3);
    c.add(0, 2, {0, 0, 0}, {0, 0, 0}, 1e-3);
    c.add(0, 3, {0, 0, 0}, {0, 0, 0}, 1e-3);
    c.add(1, 2, {0, 0, 0}, {0, 0, 0}, 1e-3);
    c.add(4, -1, {0, 0, 0}, {0, 0, 0}, 1e-3, 0);  // a wall contact counts for its grain
    c.add(2, 6, {0, 0, 0}, {0, 0, 0}, 1e-3);
    c.add(5, 4, {0, 0, 0}, {0, 0, 0}, 0.0);  // a neighbour pair not touching: not a contact
    c.add(5, -1, {0, 0, 0}, {0, 0, 0}, -1e-4, 1);
    const Slab s{0.0, 2.0, 1.0, 1.0};
    // N_c of the slab particles 0..5: 3 2 3 1 1 0
    const ContactStats st = contact_statistics(p.view(), c.view(), s);
    CHECK(st.n_particles == 6);
    CHECK(st.Z_c == doctest::Approx(10.0 / 6.0));
    CHECK(st.Z_c2 == doctest::Approx(8.0 / 3.0));
    REQUIRE(st.histogram.size() == 4);
    CHECK(st.histogram == std::vector<double>{1, 2, 1, 2});
    const double v01 = std::pow(0.15, 3) + std::pow(0.25, 3) + std::pow(0.05, 3);
    double vall = 0;
    for (int k = 0; k < 6; ++k) vall += std::pow(r[k], 3);
    CHECK(st.rattler_vol_frac == doctest::Approx(v01 / vall).epsilon(1e-14));
    // d_ac = sum d N / sum N = 2 (0.1*3 + 0.2*2 + 0.3*3 + 0.15 + 0.25) / 10
    CHECK(st.d_ac == doctest::Approx(0.4).epsilon(1e-14));
    // measure_all agrees
    const Observables o = measure_all(p.view(), c.view(), s, 0.0, 2);
    CHECK(o.contacts.Z_c == st.Z_c);
    CHECK(o.contacts.histogram == st.histogram);
    // No contacts at all: Z_c = 0, the histogram is all zeros, Z_c2 and d_ac undefined.
    const ContactStats none = contact_statistics(p.view(), Contacts{}.view(), s);
    CHECK(none.Z_c == 0.0);
    CHECK(none.histogram == std::vector<double>{6});
    CHECK(none.rattler_vol_frac == 1.0);
    CHECK(std::isnan(none.Z_c2));
    CHECK(std::isnan(none.d_ac));
  }

  TEST_CASE("velocity profile and T_g of an affine shear flow: exact slope, R^2 = 1, T_g = 0") {
    Rng rng(12345);
    Particles p;
    const double h = 0.05, g = 3.7, U = -0.11;
    for (int k = 0; k < 3000; ++k) {
      const std::size_t i =
          p.add(0.02 * rng.uniform(), 0.02 * rng.uniform(), h * rng.uniform(), 1e-3);
      p.vx[i] = U + g * p.z[i];
      p.vy[i] = 0.02;  // a uniform drift is part of the mean flow
    }
    const Slab s{0.0, h, 0.02, 0.02};
    for (double hint : {g, std::nan("")}) {
      const Observables o = measure_all(p.view(), Contacts{}.view(), s, hint, 10);
      CHECK(o.profile.slope == doctest::Approx(g).epsilon(1e-12));
      CHECK(o.profile.intercept == doctest::Approx(U).epsilon(1e-12));
      CHECK(o.profile.r2 == doctest::Approx(1.0).epsilon(1e-12));
      CHECK(o.T_g < 1e-24 * (g * h) * (g * h));
      CHECK(std::abs(o.sigma_kinetic[0][0]) < 1e-20);
      REQUIRE(o.profile.vx.size() == 10);
      for (std::size_t b = 0; b < 10; ++b) {
        CHECK(o.profile.vx[b] == doctest::Approx(U + g * o.profile.z_mean[b]).epsilon(1e-12));
        CHECK(o.profile.z_centre[b] == doctest::Approx((b + 0.5) * h / 10));
      }
    }
    // A coarser binning without the in-bin gradient would see the shear as temperature:
    // (g dz)^2/12 per particle. With the hint it does not.
    const Observables coarse = measure_all(p.view(), Contacts{}.view(), s, g, 1);
    CHECK(coarse.T_g < 1e-24 * (g * h) * (g * h));
    const Observables wrong = measure_all(p.view(), Contacts{}.view(), s, 0.0, 1);
    CHECK(wrong.T_g == doctest::Approx(g * g * h * h / 12).epsilon(0.05));
  }

  TEST_CASE("T_g equals the variance of velocity noise injected on top of the shear flow") {
    const double h = 0.05, g = 2.0, amp = 0.013, mass = 2e-3;
    SUBCASE("paired noise: exact") {
      // Particles come in pairs at the same height with opposite noise vectors of length amp, so
      // every bin mean is the affine flow and T_g = amp^2 exactly.
      Rng rng(7);
      Particles p;
      for (int k = 0; k < 500; ++k) {
        const double z = h * rng.uniform();
        const double ct = 2 * rng.uniform() - 1, ph = 2 * kPi * rng.uniform();
        const double st = std::sqrt(1 - ct * ct);
        const double e[3] = {amp * st * std::cos(ph), amp * st * std::sin(ph), amp * ct};
        for (int sgn : {1, -1}) {
          const std::size_t i = p.add(0.01, 0.01, z, 1e-3, mass);
          p.vx[i] = g * z + sgn * e[0];
          p.vy[i] = sgn * e[1];
          p.vz[i] = sgn * e[2];
        }
      }
      const Slab s{0.0, h, 0.02, 0.02};
      const Observables o = measure_all(p.view(), Contacts{}.view(), s, g, 8);
      CHECK(o.T_g == doctest::Approx(amp * amp).epsilon(1e-10));
      // Kinetic stress trace: (1/V) sum m |dv|^2 = N m amp^2 / V.
      const Tensor3& k = o.sigma_kinetic;
      CHECK(k[0][0] + k[1][1] + k[2][2] ==
            doctest::Approx(1000 * mass * amp * amp / s.volume()).epsilon(1e-10));
      CHECK(k[0][2] == k[2][0]);
    }
    SUBCASE("uniform noise: statistical") {
      // Noise uniform in [-w, w] per component (variance w^2/3): E[T_g] = w^2 (N - B)/N with B bins
      // (one mean removed per bin and component); std of T_g ~ sqrt(4/15) w^2 / sqrt(N).
      Rng rng(99);
      Particles p;
      const int N = 20000, B = 20;
      const double w = 0.02;
      for (int k = 0; k < N; ++k) {
        const std::size_t i = p.add(0.01, 0.01, h * rng.uniform(), 1e-3, mass);
        p.vx[i] = g * p.z[i] + w * (2 * rng.uniform() - 1);
        p.vy[i] = w * (2 * rng.uniform() - 1);
        p.vz[i] = w * (2 * rng.uniform() - 1);
      }
      const Slab s{0.0, h, 0.02, 0.02};
      const Observables o = measure_all(p.view(), Contacts{}.view(), s, g, B);
      const double expect = w * w * (N - B) / N;
      const double sd = std::sqrt(4.0 / 15.0) * w * w / std::sqrt(double(N));
      CHECK(std::abs(o.T_g - expect) < 4 * sd);
      // the profile still recovers the rate: slope error ~ w / (sqrt(N/3) h), R^2 close to 1
      CHECK(std::abs(o.profile.slope - g) < 4 * w / (std::sqrt(N / 3.0) * h));
      CHECK(o.profile.r2 > 0.99);
      CHECK(o.profile.r2 < 1.0);
    }
  }

  TEST_CASE("only particles with centres in the slab enter per-particle statistics") {
    Particles p;
    p.add(0, 0, -0.1, 0.2);  // centre below: contributes to phi_s, not to T_g or N_c statistics
    const std::size_t i = p.add(0, 0, 0.5, 0.1);
    p.vx[i] = 1.0;
    p.vx[0] = 50.0;
    const Slab s{0.0, 1.0, 1.0, 1.0};
    const Observables o = measure_all(p.view(), Contacts{}.view(), s, 0.0, 4);
    CHECK(o.contacts.n_particles == 1);
    CHECK(o.T_g == 0.0);
    CHECK(o.profile.count[2] == 1.0);
    CHECK(std::isnan(o.profile.vx[0]));
    CHECK(std::isnan(o.profile.slope));  // one non-empty bin: no line
    const double expect = sphere_slab_volume(-0.1, 0.2, 0, 1) + 4.0 / 3.0 * kPi * 1e-3;
    CHECK(o.phi_s == doctest::Approx(expect).epsilon(1e-14));
  }

  TEST_CASE("kinetic energy: translational plus rotational") {
    Particles p;
    const std::size_t a = p.add(0, 0, 0.5, 0.1, 2.0);
    p.vx[a] = 1;
    p.vy[a] = 2;
    p.vz[a] = 2;
    const std::size_t b = p.add(0, 0, 0.6, 0.2, 0.5);
    p.vz[b] = -4;
    double rot = -1;
    CHECK(kinetic_energy(p.view(), &rot) == doctest::Approx(9.0 + 4.0));
    CHECK(rot == 0.0);
    p.wx = {0, 1};
    p.wy = {0, 0};
    p.wz = {3, 0};
    // solid spheres: I = 2/5 m r^2
    const double erot = 0.5 * 0.4 * 2.0 * 0.01 * 9 + 0.5 * 0.4 * 0.5 * 0.04 * 1;
    CHECK(kinetic_energy(p.view(), &rot) == doctest::Approx(13.0 + erot).epsilon(1e-14));
    CHECK(rot == doctest::Approx(erot).epsilon(1e-14));
    p.inertia = {1.0, 2.0};
    CHECK(kinetic_energy(p.view(), &rot) == doctest::Approx(13.0 + 4.5 + 1.0).epsilon(1e-14));
  }

  TEST_CASE("measure_all refuses inconsistent views") {
    Particles p;
    p.add(0, 0, 0.5, 0.1);
    Contacts c;
    c.add(0, 3, {0, 0, 0}, {0, 0, 0}, 1e-3);
    const Slab s{0.0, 1.0, 1.0, 1.0};
    CHECK_THROWS_AS(measure_all(p.view(), c.view(), s, 0.0, 4), std::invalid_argument);
    // The message names the first bad contact (made only for a failing one).
    Contacts c2;
    c2.add(0, -1, {0, 0, 0}, {0, 0, 0}, 1e-3);
    c2.add(0, 3, {0, 0, 0}, {0, 0, 0}, 1e-3);
    CHECK_THROWS_WITH(measure_all(p.view(), c2.view(), s, 0.0, 4), "measure_all: contact 1: j out of range [-1, N)");
    Contacts c3;
    c3.add(-2, 0, {0, 0, 0}, {0, 0, 0}, 1e-3);
    CHECK_THROWS_WITH(measure_all(p.view(), c3.view(), s, 0.0, 4), "measure_all: contact 0: i out of range [0, N)");
    CHECK_THROWS_AS(measure_all(p.view(), Contacts{}.view(), Slab{1.0, 0.5, 1.0, 1.0}, 0.0, 4),
                    std::invalid_argument);
    CHECK_THROWS_AS(measure_all(p.view(), Contacts{}.view(), s, 0.0, 0), std::invalid_argument);
    p.vz.push_back(0);
    CHECK_THROWS_AS(measure_all(p.view(), Contacts{}.view(), s, 0.0, 4), std::invalid_argument);
  }

  TEST_CASE("ContactSums: a contact list in pieces of any size gives the bits of one view") {
    // The loaded lattice with random (non-round) forces, so that a change of summation order
    // would show in the last bits; separated pairs mixed in.
    Lattice L(3, 3, 4, 1.0, 0.52, 2.0, 0.3, 0.7, 0.4);
    Rng rng(7);
    for (std::size_t k = 0; k < L.c.i.size(); ++k) {
      L.c.fx[k] *= 1 + 0.3 * rng.uniform(), L.c.fy[k] += 0.1 * rng.uniform() - 0.05;
      L.c.fz[k] *= 1 + 0.3 * rng.uniform(), L.c.lz[k] *= 1 + 0.01 * rng.uniform();
      if (k % 7 == 3) L.c.ov[k] = -0.01;
    }
    const Slab s{0.7, 3.1, L.lx, L.ly};
    const ParticleView pv = L.p.view();
    for (bool walls : {true, false}) {
      CAPTURE(walls);
      const Observables one = measure_all(pv, L.c.view(walls), s, 0.0, 3);
      const std::size_t m = L.c.i.size();
      for (std::size_t piece : {std::size_t(1), std::size_t(2), std::size_t(5), m - 1, m}) {
        CAPTURE(piece);
        ContactSums sums(pv, s, walls);
        const ContactView all = L.c.view(walls);
        for (std::size_t a = 0; a < m; a += piece) {
          const std::size_t b = std::min(m, a + piece);
          ContactView v{all.i.subspan(a, b - a),  all.j.subspan(a, b - a),  all.fx.subspan(a, b - a),
                        all.fy.subspan(a, b - a), all.fz.subspan(a, b - a), all.lx.subspan(a, b - a),
                        all.ly.subspan(a, b - a), all.lz.subspan(a, b - a), all.overlap.subspan(a, b - a)};
          if (walls) v.wall_id = all.wall_id.subspan(a, b - a);
          sums.add(v);
        }
        CHECK(sums.size() == m);
        const Observables o = measure_all(sums, 0.0, 3);
        CHECK(o.sigma_contact == one.sigma_contact);
        CHECK(o.n_contacts_slab == one.n_contacts_slab);
        CHECK(o.max_overlap == one.max_overlap);
        CHECK(o.contacts.histogram == one.contacts.histogram);
        CHECK(o.contacts.Z_c == one.contacts.Z_c);
        CHECK(o.contacts.d_ac == one.contacts.d_ac);
        if (walls) {
          CHECK(o.walls.force_bottom == one.walls.force_bottom);
          CHECK(o.walls.force_top == one.walls.force_top);
          const WallLoads direct = wall_loads(L.c.view(true), L.lx, L.ly);
          CHECK(o.walls.force_top == direct.force_top);
          CHECK(o.walls.force_top[2] > 0);
        } else {
          CHECK(std::isnan(o.walls.sigma_n_top));
        }
      }
    }
    // The error names a contact by its place in the whole list.
    Contacts bad;
    bad.add(0, 1, {0, 0, 0}, {0, 0, 1}, 1e-3);
    bad.add(0, 999, {0, 0, 0}, {0, 0, 1}, 1e-3);
    ContactSums sums(pv, s, false);
    sums.add(L.c.view(false));
    CHECK_THROWS_WITH(sums.add(bad.view(false)),
                      ("measure_all: contact " + std::to_string(L.c.i.size() + 1) + ": j out of range [-1, N)").c_str());
    // With walls, a piece without wall ids is refused.
    ContactSums with_walls(pv, s, true);
    CHECK_THROWS_AS(with_walls.add(L.c.view(false)), std::invalid_argument);
  }

  TEST_CASE("scalar series names and values line up, contract names first") {
    const auto& names = scalar_names();
    const char* contract[] = {"phi_s",
                              "sigma_xx",
                              "sigma_yy",
                              "sigma_zz",
                              "sigma_xy",
                              "sigma_xz",
                              "sigma_yz",
                              "tau",
                              "sigma_n",
                              "mu_eff",
                              "Z_c",
                              "Z_c2",
                              "rattler_vol_frac",
                              "T_g",
                              "d_ac",
                              "kinetic_energy",
                              "max_overlap"};
    for (std::size_t k = 0; k < std::size(contract); ++k)
      CHECK(std::string(names[k]) == contract[k]);
    Lattice L(2, 2, 4, 0.01, 0.0051, 1.0, 0.3, 0.5, 0.5);
    const Observables o = measure_all(L.p.view(), L.c.view(), Slab{0.01, 0.03, L.lx, L.ly}, 0, 2);
    const auto v = scalar_values(o);
    REQUIRE(v.size() == names.size());
    CHECK(v[3] == o.sigma_contact[2][2]);
    CHECK(v[5] == o.sigma_contact[0][2]);
    CHECK(v[7] == o.tau);
    CHECK(v[14] == o.contacts.d_ac);
    CHECK(std::string(unit_of("sigma_zz")) == "Pa");
    CHECK(std::string(unit_of("T_g")) == "m^2/s^2");
    CHECK(std::string(unit_of("Z_c2")) == "1");
    for (const char* n : names) CHECK(std::string(unit_of(n)) != "");
  }

}  // TEST_SUITE

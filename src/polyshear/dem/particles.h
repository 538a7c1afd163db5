#pragma once
/// Particle store of the DEM: structure of arrays (one contiguous std::vector per quantity) so the
/// force and integration loops stream through memory and can be vectorised and split across threads
/// later (issue 4). SI units throughout. Knows nothing of measurements, files or scenes.
#include <cmath>
#include <cstddef>
#include <numbers>
#include <type_traits>
#include <vector>

namespace polyshear::dem {

/// Simulation box. x and y are always periodic with lengths lx, ly (m), positions wrapped into
/// [0, lx) x [0, ly). z is periodic with length lz only when periodic_z is set (used by the
/// wall-free test boxes and the Lees-Edwards scene); otherwise z is bounded by walls and unwrapped.
///
/// Lees-Edwards (lees_edwards, requires periodic_z): the periodic image above z = lz is shifted
/// in x by le_offset (m, in [0, lx)) and moves in x at le_velocity (m/s, = shear rate * lz);
/// the image below is shifted by -le_offset and moves at -le_velocity. Velocities are the full
/// ones (as LAMMPS's `fix deform ... remap v`): a grain leaving through z = lz re-enters at z - lz
/// with x shifted by -le_offset and vx by -le_velocity (wrap_le(); the reverse through z = 0).
struct Box {
  double lx = 1, ly = 1, lz = 1;
  bool periodic_z = false;
  bool lees_edwards = false;
  double le_offset = 0;    ///< x shift of the image above (m), in [0, lx)
  double le_velocity = 0;  ///< x velocity of the image above relative to the box (m/s)
  /// Distance (m) the periodic images have moved relative to the box since the last neighbour
  /// build, apart from the affine shear of the Lees-Edwards images (le_strain): box deformation,
  /// the barostat's change of lz, rounding. Reset by System at every full build; see
  /// System::step_impl for the list check it enters.
  double image_travel = 0;
  /// Shear strain of the Lees-Edwards images since the last full neighbour build (the sum of
  /// le_velocity dt / lz, advance_le). The list measures every grain's displacement relative to
  /// the affine flow this strain carries its reference along (x_ref + le_strain z_ref in x), so
  /// that the streaming motion of a tall box does not use up the skin (eleventh session).
  double le_strain = 0;

  /// Minimum-image convention for a separation vector (m). Lees-Edwards: z first; the image
  /// k lz away in z is also shifted by k le_offset in x.
  void minimum_image(double& dx, double& dy, double& dz) const {
    if (periodic_z) {
      const double k = std::floor(dz / lz + 0.5);
      dz -= lz * k;
      if (lees_edwards) dx -= k * le_offset;
    }
    dx -= lx * std::floor(dx / lx + 0.5);
    dy -= ly * std::floor(dy / ly + 0.5);
  }
  /// Wraps a position into the primary box (Lees-Edwards: see wrap_le; the velocity is not
  /// changed here).
  void wrap(double& x, double& y, double& z) const {
    if (lees_edwards) {
      (void)wrap_le(x, y, z);
      return;
    }
    wrap1(x, lx);
    wrap1(y, ly);
    if (periodic_z) wrap1(z, lz);
  }
  /// Lees-Edwards wrap: a grain at z outside [0, lz) is the image k = floor(z/lz) of the grain at
  /// (x - k le_offset, y, z - k lz); returns k. The caller changes its vx by -k le_velocity.
  int wrap_le(double& x, double& y, double& z) const {
    int k = 0;
    if (!(z >= 0 && z < lz)) {
      const double kf = std::floor(z / lz);
      z -= lz * kf;
      if (z >= lz) z = 0;
      x -= kf * le_offset;
      k = static_cast<int>(kf);
    }
    wrap1(x, lx);
    wrap1(y, ly);
    return k;
  }
  /// Advances the Lees-Edwards offset by le_velocity dt (kept in [0, lx)) and the strain by
  /// le_velocity dt / lz. The images move with the affine flow of that strain (le_offset -
  /// le_strain lz stays the offset of the last full build), so only a bound on the rounding of
  /// the two sums is booked as travel (a few ulp of lx per step).
  void advance_le(double dt) {
    if (!lees_edwards) return;
    le_offset += le_velocity * dt;
    le_offset -= lx * std::floor(le_offset / lx);
    if (le_offset >= lx) le_offset = 0;
    le_strain += le_velocity * dt / lz;
    image_travel += 0x1p-48 * (lx + std::abs(le_strain) * lz);
  }
  /// One coordinate. Fast path without a division for the common case well inside [0, L), where
  /// the general formula leaves v unchanged (floor(v/L) = 0), so the result is bitwise the same.
  static void wrap1(double& v, double L) {
    if (v >= 0 && v < 0.999999 * L) return;
    v -= L * std::floor(v / L);
    if (v >= L) v = 0;  // guards the rounding case v = -tiny -> L
  }
};

/// Spheres in structure-of-arrays layout.
struct Particles {
  std::vector<double> x, y, z;     ///< centre (m), wrapped in x, y (and z when periodic)
  std::vector<double> vx, vy, vz;  ///< velocity (m/s)
  std::vector<double> wx, wy, wz;  ///< angular velocity (rad/s)
  std::vector<double> fx, fy, fz;  ///< force of the last evaluation (N)
  std::vector<double> tx, ty, tz;  ///< torque of the last evaluation (N m)
  std::vector<double> radius;      ///< (m)
  std::vector<double> mass;        ///< (kg) = density * pi d^3 / 6
  std::vector<double> inv_mass;    ///< 1/mass (1/kg)
  std::vector<double> inv_inertia; ///< 1/I with I = 2/5 m r^2 (1/(kg m^2))

  std::size_t size() const { return radius.size(); }

  /// Appends a sphere of radius r (m) and density rho (kg/m^3) at rest at (px, py, pz).
  void add(double px, double py, double pz, double r, double rho) {
    x.push_back(px), y.push_back(py), z.push_back(pz);
    for (auto* v : {&vx, &vy, &vz, &wx, &wy, &wz, &fx, &fy, &fz, &tx, &ty, &tz}) v->push_back(0.0);
    radius.push_back(r);
    const double m = rho * 4.0 / 3.0 * std::numbers::pi * r * r * r;
    mass.push_back(m);
    inv_mass.push_back(1.0 / m);
    inv_inertia.push_back(1.0 / (0.4 * m * r * r));
  }

  /// All per-particle arrays, in a fixed order (for checkpoints: save reads the const list, load
  /// writes the other, so both come from the one list of arrays_of).
  std::vector<std::vector<double>*> arrays() { return arrays_of(*this); }
  std::vector<const std::vector<double>*> arrays() const { return arrays_of(*this); }

 private:
  template <class Self>
  using ArrayOf = std::conditional_t<std::is_const_v<Self>, const std::vector<double>, std::vector<double>>;
  template <class Self>
  static std::vector<ArrayOf<Self>*> arrays_of(Self& s) {
    return {&s.x,  &s.y,  &s.z,  &s.vx, &s.vy, &s.vz, &s.wx,     &s.wy,   &s.wz,       &s.fx,
            &s.fy, &s.fz, &s.tx, &s.ty, &s.tz, &s.radius, &s.mass, &s.inv_mass, &s.inv_inertia};
  }
};

}  // namespace polyshear::dem

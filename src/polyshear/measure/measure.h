#pragma once
/// Observables of a sheared granular packing measured in a bulk slab (docs/measurements.md):
/// solid fraction, contact and kinetic stress, contact statistics, granular temperature,
/// velocity profile, energies, overlaps and wall loads. Pure functions: they read views of the
/// particle store and of the contact list and never change them.
///
/// Conventions (binding for every function here):
/// - SI units (m, kg, s, N, Pa, J).
/// - Stresses are COMPRESSIVE-POSITIVE: a packing pushed together has sigma_zz > 0.
///   The contact stress is sigma_ij = -(1/V) sum_c w_c f_c^i l_c^j with f_c the force on
///   particle i and l_c the branch vector from i to j, i.e. the paper's Eq. (A.3) with the sign
///   that makes compression positive.
/// - The shear stress reported as `tau` is -sigma_xz, positive when the top of the cell moves in
///   +x relative to the bottom (dvx/dz > 0), so that tau/rate > 0 and mu_eff > 0 for any sign of
///   the rate.
/// - A particle is "in the slab" when its centre satisfies z_lo <= z < z_hi.
#include <array>
#include <cstddef>
#include <span>
#include <vector>

namespace polyshear::measure {

/// Structure-of-arrays views of the particles, all of length N, SI units. Positions are wrapped
/// into the periodic box in x and y; z is the wall-normal (non-periodic) direction.
struct ParticleView {
  std::span<const double> x, y, z;     ///< centre (m)
  std::span<const double> vx, vy, vz;  ///< translational velocity (m/s)
  std::span<const double> radius;      ///< radius (m)
  std::span<const double> mass;        ///< mass (kg)
  /// Optional angular velocity (rad/s); empty spans: no rotational kinetic energy.
  std::span<const double> wx{}, wy{}, wz{};
  /// Optional moment of inertia (kg m^2); empty with omega given: solid sphere 2/5 m r^2.
  std::span<const double> inertia{};

  std::size_t size() const { return x.size(); }
};

/// One entry per active contact (overlap > 0), all spans of length C. Each grain pair appears
/// ONCE (not once per direction). Entries with overlap <= 0 are ignored by every function.
struct ContactView {
  std::span<const int> i, j;           ///< particle indices; j = -1 for a wall/tooth contact
  std::span<const double> fx, fy, fz;  ///< total contact force on particle i (N)
  /// Branch vector (m): centre of i to centre of j (minimum image) for grain pairs; centre of i
  /// to the contact point for wall contacts.
  std::span<const double> lx, ly, lz;
  std::span<const double> overlap;  ///< delta > 0 (m)
  /// Optional: -1 grain-grain, 0 bottom plate, 1 top plate. Empty: wall loads are not computed
  /// (NaN), everything else is unaffected.
  std::span<const int> wall_id{};

  std::size_t size() const { return i.size(); }
};

/// Measuring region: the bulk slab z_lo <= z < z_hi spanning the full periodic box in x and y.
struct Slab {
  double z_lo, z_hi;  ///< (m)
  double lx, ly;      ///< box lengths (m)
  double volume() const { return (z_hi - z_lo) * lx * ly; }
};

/// A 3x3 tensor, t[a][b] with a, b in {0:x, 1:y, 2:z}.
using Tensor3 = std::array<std::array<double, 3>, 3>;

/// Loads the grains exert on the two plates (force on the plate = minus the sum of the contact
/// forces on the grains over the plate's contacts), per plate area lx*ly.
struct WallLoads {
  std::array<double, 3> force_bottom{}, force_top{};  ///< force on each plate (N)
  double sigma_n_bottom = 0, sigma_n_top = 0;         ///< normal stress, compressive-positive (Pa)
  /// Shear stress (Pa) with the sign of `tau`: tau_top = -F_top,x/A, tau_bottom = +F_bottom,x/A;
  /// both equal the bulk tau in steady state.
  double tau_bottom = 0, tau_top = 0;
};

/// The binned mean velocity profile over the slab (number averages over particle centres).
struct VelocityProfile {
  std::vector<double> z_centre;    ///< bin centres (m), n_bins
  std::vector<double> count;       ///< particles per bin
  std::vector<double> z_mean;      ///< mean centre height per bin (m); NaN if empty
  std::vector<double> vx, vy, vz;  ///< mean velocity per bin (m/s); NaN if empty
  double slope = 0;                ///< least-squares dvx/dz over non-empty bins (1/s)
  double intercept = 0;            ///< vx at z = 0 of the fit (m/s)
  double r2 = 0;                   ///< coefficient of determination of the fit
  /// Bin of height z, or -1 when z is outside [z_lo, z_hi).
  int bin_of(double z) const;
  double z_lo = 0, z_hi = 0, bin_width = 0;  ///< bin geometry (m)
};

/// Contact numbers of the particles in the slab (paper: Fig. 3, N_c, Z_c, Z_c>=2, V_p01/V_p).
/// N_c counts every contact of the particle: grain-grain contacts count for both grains, wall
/// contacts count for the grain.
struct ContactStats {
  double Z_c = 0;   ///< <N_c> over particles in the slab
  double Z_c2 = 0;  ///< <N_c> over particles in the slab with N_c >= 2 (NaN if none)
  /// Volume of the slab particles with N_c <= 1 / volume of all slab particles.
  double rattler_vol_frac = 0;
  double d_ac = 0;  ///< sum(d N_c)/sum(N_c) over slab particles (m), NaN if no contacts
  /// histogram[k] = number of slab particles with N_c = k, k = 0..max N_c.
  std::vector<double> histogram;
  std::size_t n_particles = 0;  ///< particles in the slab
};

/// Everything measure_all() computes at one output time.
struct Observables {
  double slab_volume = 0;               ///< V (m^3)
  double slab_z_lo = 0, slab_z_hi = 0;  ///< the slab measured (m)
  double phi_s = 0;  ///< solid fraction: exact sphere-slab intersection volume / V
  /// Contact stress (Pa), compressive-positive: [a][b] = -(1/V) sum_c w_c f_c^a l_c^b.
  Tensor3 sigma_contact{};
  Tensor3 sigma_kinetic{};  ///< kinetic stress (1/V) sum m dv^a dv^b over slab particles (Pa)
  double tau = 0;           ///< -sigma_contact[x][z] (Pa), positive for dvx/dz > 0
  double sigma_n = 0;       ///< sigma_contact[z][z] (Pa)
  double mu_eff = 0;        ///< tau / sigma_n
  ContactStats contacts;
  double T_g = 0;  ///< <|u - u_ref(z)|^2> over slab particles (m^2/s^2)
  VelocityProfile profile;
  double kinetic_energy = 0;      ///< all particles, translational + rotational (J)
  double kinetic_energy_rot = 0;  ///< rotational part alone (J)
  double max_overlap = 0;      ///< max over all contacts of delta / min(d_i, d_j) (wall: delta/d_i)
  WallLoads walls;             ///< NaN when ContactView::wall_id is empty
  double n_contacts_slab = 0;  ///< sum of the slab weights w_c of all contacts
};

// ---- building blocks (each documented in docs/measurements.md) --------------------------------

/// Exact volume (m^3) of the part of a sphere (centre height zc, radius r) with z_lo <= z <= z_hi:
/// V = pi [r^2 t - t^3/3] between t = clamp(z - zc, -r, r) at the two planes (spherical caps).
double sphere_slab_volume(double zc, double r, double z_lo, double z_hi);

/// Fraction of the segment from height z0 to z0 + dz inside [z_lo, z_hi). A horizontal segment
/// (dz == 0) counts fully when z_lo <= z0 < z_hi, else not at all.
double segment_fraction_in_slab(double z0, double dz, double z_lo, double z_hi);

/// phi_s: sum over all particles of sphere_slab_volume / slab volume.
double solid_fraction(const ParticleView& p, const Slab& s);

/// Contact stress tensor (Pa), compressive-positive: -(1/V) sum_c w_c f_c (x) l_c, with w_c the
/// fraction of contact c's branch segment (from the centre of i along l_c) inside the slab.
/// Also returns sum_c w_c through `weight_sum` when non-null.
Tensor3 contact_stress(const ParticleView& p, const ContactView& c, const Slab& s,
                       double* weight_sum = nullptr);

/// Mean velocity profile in n_bins equal bins over [z_lo, z_hi) and its least-squares line
/// vx = slope z + intercept fitted through (z_mean, vx) of the non-empty bins.
VelocityProfile velocity_profile(const ParticleView& p, const Slab& s, int n_bins);

/// Velocity fluctuation of particle k relative to the local mean flow:
/// dv = v_k - <v>_b - g (z_k - <z>_b) e_x, b the bin of particle k, g = gradient. Precondition:
/// particle k is in the slab.
std::array<double, 3> fluctuation(const ParticleView& p, const VelocityProfile& prof,
                                  double gradient, std::size_t k);

/// Granular temperature T_g = <|dv|^2> (m^2/s^2) and the kinetic stress (1/V) sum m dv dv (Pa)
/// over the particles in the slab. gradient: dvx/dz used inside each bin (see fluctuation()).
struct Fluctuations {
  double T_g = 0;
  Tensor3 sigma_kinetic{};
};
Fluctuations velocity_fluctuations(const ParticleView& p, const Slab& s,
                                   const VelocityProfile& prof, double gradient);

/// Contact numbers of the particles in the slab (see ContactStats).
ContactStats contact_statistics(const ParticleView& p, const ContactView& c, const Slab& s);

/// Total kinetic energy of all particles (J); rotational part through `rot` when non-null.
double kinetic_energy(const ParticleView& p, double* rot = nullptr);

/// Largest overlap relative to the smaller diameter of the pair (wall contact: delta / d_i), over
/// all contacts; 0 without contacts.
double max_relative_overlap(const ParticleView& p, const ContactView& c);

/// Loads on the plates from the contacts with wall_id 0 (bottom) and 1 (top), per area lx*ly.
/// Requires c.wall_id to be non-empty.
WallLoads wall_loads(const ContactView& c, double lx, double ly);

/// The contact parts of measure_all (the contact stress and its slab weights, the contact numbers
/// of the particles, the largest relative overlap, the wall loads) summed over a contact list
/// handed over in consecutive pieces, so that a caller need not hold the whole list at once (a
/// dense packing's whole list is ~68 bytes per contact, ~175 per grain: more than the
/// simulation's own per-pair memory; System::contact_pieces, twenty-fourth session). The same
/// sums in the same order as one ContactView of all the pieces: the same bits.
class ContactSums {
 public:
  /// (p's spans and s are copied; the arrays p views must outlive the sums.) walls: the pieces
  /// carry wall_id (each of length C) and the wall loads are summed; otherwise wall_id is ignored
  /// and walls() is NaN. Throws std::invalid_argument for inconsistent particle views or an
  /// empty or inverted slab, as measure_all does.
  ContactSums(const ParticleView& p, const Slab& s, bool walls);
  const ParticleView& particles() const { return p_; }
  const Slab& slab() const { return s_; }
  /// Adds the next piece. Throws std::invalid_argument for inconsistent lengths or an index out
  /// of range (numbered over all the pieces), as measure_all does.
  void add(const ContactView& piece);
  /// Contact stress tensor (Pa) of contact_stress() and the sum of the slab weights w_c.
  Tensor3 stress() const;
  double weight_sum() const { return wsum_; }
  ContactStats statistics() const;                   ///< contact_statistics()
  double max_overlap() const { return max_overlap_; }  ///< max_relative_overlap()
  WallLoads walls() const;                           ///< wall_loads(), NaN without walls
  std::size_t size() const { return seen_; }         ///< contacts added so far

 private:
  ParticleView p_;
  Slab s_;
  bool walls_;
  std::size_t seen_ = 0;
  Tensor3 t_{};
  double wsum_ = 0, max_overlap_ = 0;
  std::vector<int> nc_;
  std::array<double, 3> force_bottom_{}, force_top_{};
};

/// measure_all with the contacts already summed (ContactSums over the pieces of the list), on the
/// particles and the slab of the sums.
Observables measure_all(const ContactSums& c, double shear_rate_hint, int n_profile_bins);

/// Every observable at once. shear_rate_hint: the imposed dvx/dz (1/s), used as the gradient
/// inside each profile bin for T_g and the kinetic stress; pass NaN to use the measured slope
/// instead. n_profile_bins >= 1. Throws std::invalid_argument for inconsistent view lengths, an
/// empty or inverted slab, or n_profile_bins < 1.
Observables measure_all(const ParticleView& p, const ContactView& c, const Slab& s,
                        double shear_rate_hint, int n_profile_bins);

/// Names of the scalar series measure_all() provides, in the order of scalar_values(): first the
/// contract names of DESIGN.md (phi_s sigma_xx sigma_yy sigma_zz sigma_xy sigma_xz sigma_yz tau
/// sigma_n mu_eff Z_c Z_c2 rattler_vol_frac T_g d_ac kinetic_energy max_overlap), then extras
/// (kinetic stress, measured rate, R^2, wall loads, ...). time, strain, height are not included.
const std::vector<const char*>& scalar_names();
/// The values of scalar_names() for one Observables.
std::vector<double> scalar_values(const Observables& o);
/// SI unit of a series name ("1" for dimensionless, "" when unknown).
const char* unit_of(const char* series_name);

}  // namespace polyshear::measure

#pragma once
/// The Lees-Edwards scene of shear-sim (`--scene le`, docs/shear-sim.md "Lees-Edwards box"): a
/// wall-free, triply periodic cube of side L sheared at constant volume. The periodic image above
/// z = L is shifted in x by the accumulated offset rate L t (mod L) and moves at +rate L
/// (dem::Box::lees_edwards); grains crossing z change x by -/+ the offset and vx by -/+ rate L
/// (full velocities, as LAMMPS's `fix deform xz erate ... remap v`). The schedule follows the
/// LAMMPS cross-check (validation/lammps/in.le-shear): random sequential addition at phi_init,
/// isotropic affine compression to phi over compress_steps time steps with a drag
/// F = -m v / (20 t_c), then the drag is removed, the affine profile vx += rate z is added and the
/// box is sheared. Measurements cover the whole box (contact stress with every branch vector
/// through the Lees-Edwards minimum image; kinetic stress and T_g relative to the affine profile
/// vx = rate z). The mechanics are in dem/.
#include <cstdint>
#include <iosfwd>
#include <string>
#include <vector>

#include "polyshear/dem/system.h"
#include "polyshear/scene/measure_api.h"
#include "polyshear/scene/shear_cell.h"

namespace polyshear::scene {

/// Default time steps of the isotropic compression (as the LAMMPS cross-check).
inline constexpr std::int64_t kCompressionSteps = 20000;

/// Relaxation time of the optional pressure control, in units of 1/rate (docs/shear-sim.md).
inline constexpr double kBarostatStrain = 1.0;

/// Every input of a Lees-Edwards run (SI units). Unset (NaN) values take the documented defaults.
struct LeBoxConfig {
  std::vector<double> diameters;  ///< (m), one per grain
  double density = 2500;          ///< (kg/m^3)
  double en = 0.5;                ///< normal restitution coefficient, (0, 1]
  double kt_ratio = 2.0 / 7.0;    ///< kt/kn, (0, 10]
  double mu = 0.3;                ///< particle friction mu_p, 0 or [1e-4, 10]
  double kn = kUnset;             ///< normal stiffness (N/m), required
  double dt_frac = 0.02;          ///< time step / smallest-pair contact time
  double phi = kUnset;            ///< imposed solid fraction, required, (phi_init, 0.74)
  double rate = kUnset;           ///< shear rate gdot (1/s), required
  /// Optional (NaN: constant volume): normal stress sigma_zz (contact + kinetic, Pa) held during
  /// the shear by the box height, lz <- lz (1 + 10 dt (sigma_zz - P) / (P tau_p)) every 10 steps
  /// with tau_p = kBarostatStrain / rate (the grains' z scaled with it).
  double pressure = kUnset;
  double strain = kUnset;         ///< shear strain to run after compression
  std::int64_t steps = -1;        ///< or: number of shear steps
  double output_every = 0.05;     ///< strain between outputs
  std::uint64_t seed = 1;
  double skin = kUnset;           ///< neighbour skin (m); default 0.1 d_min
  double phi_init = 0.3;          ///< solid fraction of the random initial placement
  std::int64_t compress_steps = kCompressionSteps;  ///< time steps of the compression, [1, 1e9]
  /// Compression schedule (compression_side): 0 = one linear ramp of the side from the random
  /// placement to --phi (the default); N in [1, 1000] = the LAMMPS anchor's quasi-static way
  /// (its in.prep): a fast ramp to kCompressFastShare of the way in solid fraction, then N equal
  /// steps in solid fraction, each a ramp over half its time and a hold (drag on) over the other.
  int compress_stages = 0;
  // Provenance (attributes of run.h5).
  std::string dist = "unknown", run_id, command;
  double eta = kUnset, dmin = kUnset, dmax = kUnset;
};

/// Staged compression (LeBoxConfig::compress_stages > 0): the fast ramp ends at solid fraction
/// phi_init + kCompressFastShare (phi - phi_init), after kCompressFastTime of the steps.
inline constexpr double kCompressFastShare = 0.7;
inline constexpr double kCompressFastTime = 0.2;

/// Side (m) of the cube at compression progress s in (0, 1] (step / compress_steps) from side l0
/// (solid fraction phi_init) to l1 (phi): stages = 0: l0 + (l1 - l0) s; stages = N > 0: the
/// staged schedule of LeBoxConfig::compress_stages (linear in the side within each ramp; the
/// solid fraction at side L is phi (l1 / L)^3). l1 at s >= 1. Non-increasing in s.
double compression_side(double s, double l0, double l1, double phi, int stages);

/// Checks every parameter; throws UsageError naming the flag and the valid range. The contact
/// model, time step and collision-overlap bound are checked as for the cell (scene::validate).
void validate(const LeBoxConfig& c);
/// The cell configuration with the same grains, contact model, rate and stiffness (its pressure
/// nominal, at kappa = 1e3): what validate() and warnings() check against the cell's bounds.
ShearCellConfig as_cell_config(const LeBoxConfig& c);
/// Warnings for a valid configuration, for the tool to print on stderr: the collision number
/// omega_L above kWarnCollisionOmegaLargest (scene::collision_warnings). The cell's
/// near-monodisperse warning does not apply: the periodic box did not order equal spheres
/// (docs/validation.md).
std::vector<std::string> warnings(const LeBoxConfig& c);

/// Whole-box observables of a Lees-Edwards system at shear rate `rate` (the measure module's
/// building blocks on the slab [0, lz) plus the Lees-Edwards specifics): phi_s = sum V_p / V,
/// contact stress -(1/V) sum_c f_c l_c over every contact (weight 1), tau = -sigma_xz,
/// sigma_n = sigma_zz, kinetic stress and T_g from dv = v - (rate z, 0, 0). The vx profile uses
/// n_bins bins over [0, lz).
msr::Observables le_observables(const dem::System& sys, double rate, int n_bins);

class LeBox {
 public:
  enum class Phase : std::int32_t { kCompaction = 0, kShear = 1, kDone = 2 };

  /// Validates, builds the box and places the grains (no time step taken yet).
  explicit LeBox(LeBoxConfig cfg);
  /// Restores a box saved by save() (same version unless any_version).
  static LeBox restore(std::istream& is, bool any_version = false);
  void save(std::ostream& os) const;
  /// True when the stream starts with a Lees-Edwards checkpoint (the stream is rewound).
  static bool is_checkpoint(std::istream& is);

  /// As ShearCell::extend_strain: continue a restored run to a new total strain.
  void extend_strain(double strain);
  /// As ShearCell::set_dt_frac: a new time step, only at the start of the shear.
  void set_dt_frac(double dt_frac);

  /// Runs until the end (true) or until stop_requested (false, state intact). Throws
  /// RuntimeFailure on a blow-up.
  bool run(const RunHooks& hooks);

  void set_threads(int t) { sys_.set_threads(t); }
  const LeBoxConfig& config() const { return cfg_; }
  const dem::System& system() const { return sys_; }
  const rw::RunWriter& writer() const { return writer_; }
  Phase phase() const { return phase_; }
  /// Shear strain since the start of the shear phase.
  double strain() const;
  std::int64_t steps_total() const { return sys_.step_count; }
  double shear_fraction() const {
    return total_shear_steps_ > 0 ? double(shear_steps_) / double(total_shear_steps_) : 0.0;
  }
  double measure_seconds() const { return measure_seconds_; }

 private:
  LeBox() = default;
  void build();
  void place_grains();
  void set_schedule();
  void compress_step();
  void start_shear();
  void output_row();
  void control_pressure();

  LeBoxConfig cfg_;
  dem::System sys_;
  rw::RunWriter writer_;
  Phase phase_ = Phase::kCompaction;
  double d_min_ = 0, d_max_ = 0, d_aw_ = 0, tc_min_ = 0, l0_ = 0, l1_ = 0, drag_rate_ = 0;
  int n_bins_ = 4;
  std::int64_t compress_steps_ = 0, shear_steps_ = 0, steps_per_output_ = 1, total_shear_steps_ = 0;
  double t_shear0_ = 0;
  double measure_seconds_ = 0;  // not part of checkpoints
};

}  // namespace polyshear::scene

#pragma once
/// The sawtooth shear cell of the paper (methodology, appendix A; docs/shear-sim.md): grains
/// between two plates normal to z carrying teeth extruded along y, periodic in x (flow) and y
/// (vorticity). The grains are placed without overlap in a dilute column, compacted by the top
/// plate under the target pressure, then sheared: the top plate moves in x at rate * H(t) while a
/// servo on its z velocity holds the normal stress at the target. Measurements come from the
/// measure module in a bulk slab away from the teeth. The scene knows the schedule, the servo and
/// the output; the mechanics are in dem/.
#include <cstdint>
#include <functional>
#include <iosfwd>
#include <limits>
#include <string>
#include <vector>

#include "polyshear/dem/system.h"
#include "polyshear/scene/measure_api.h"

namespace polyshear::scene {

inline constexpr double kUnset = std::numeric_limits<double>::quiet_NaN();

/// Every input of a shear-cell run (SI units). Unset (NaN) values take the documented defaults.
struct ShearCellConfig {
  std::vector<double> diameters;  ///< (m), one per grain
  double density = 2500;          ///< (kg/m^3)
  double en = 0.5;                ///< normal restitution coefficient, (0, 1]
  double kt_ratio = 2.0 / 7.0;    ///< kt/kn, (0, 10]
  double mu = 0.3;                ///< particle friction mu_p, 0 or [1e-4, 10]
  double kn = kUnset;             ///< normal stiffness (N/m); or
  double kappa = kUnset;          ///< stiffness number kn / (pressure d_aw); default 1e4
  double dt_frac = 0.02;          ///< time step / smallest-pair contact time
  double pressure = kUnset;       ///< target normal stress (Pa), required
  double rate = kUnset;           ///< shear rate (1/s), required
  double lx = kUnset, ly = kUnset;            ///< box (m); default 5 d_max each
  double tooth_length = kUnset;   ///< (m); default d_max (rounded so lx holds whole teeth)
  double tooth_height = kUnset;   ///< (m); default d_max
  double tooth_apex = 0.5;        ///< apex position as a fraction of the tooth length, (0, 1]
  double strain = kUnset;         ///< shear strain to run after compaction
  std::int64_t steps = -1;        ///< or: number of shear steps (benchmarks)
  double output_every = 0.05;     ///< strain between outputs
  double margin = kUnset;         ///< slab margin from the tooth tips (m); default d_max
  std::uint64_t seed = 1;
  double skin = kUnset;           ///< neighbour skin (m); default 0.1 d_min
  double servo_tau = kUnset;      ///< plate time sqrt(M H/(E A)) (s); default: M = grains' mass
  double phi_init = 0.3;          ///< solid fraction of the dilute initial column
  /// Slip compensation (docs/shear-sim.md): plate speed s rate H with s adapted so that the bulk
  /// rate equals `rate`; false: the plate moves at exactly rate H(t) (s = 1).
  bool slip_compensation = true;
  // Provenance (attributes of run.h5).
  std::string dist = "unknown", run_id, command;
  double eta = kUnset, dmin = kUnset, dmax = kUnset;  ///< of the distribution, when known
};

/// Checks every physical parameter; throws UsageError naming the flag and the valid range:
/// validate_model() and validate_at_pressure().
void validate(const ShearCellConfig& c);
/// The contact model, time step, collision bounds (docs/shear-sim.md, "Collision overlap"),
/// geometry and run length: what the Lees-Edwards box shares with the cell.
void validate_model(const ShearCellConfig& c);
/// The bounds that need the imposed pressure (the cell's, or the box's optional --pressure):
/// a steady state exists (kinetic_bound.h, steady_shear_refusal; docs/extremes.md, bound 5) and
/// the static overlap estimate is at most kMaxStaticOverlapEstimate (bound 6).
void validate_at_pressure(const ShearCellConfig& c);

/// Estimated largest static overlap of the loaded packing, relative to the smallest diameter
/// (docs/extremes.md, bound 6): a chain of largest grains carries about P d_max^2 per contact and
/// can press it onto a smallest grain, delta = F / k_n, so
///   S = kStaticOverlapCoefficient (d_max/d_aw) (d_max/d_min) / kappa,   kappa = k_n/(P d_aw).
/// Measured largest overlaps at I <= 0.1: mono 6.7/kappa (kappa = 1e2, I = 1e-4), the widest D3
/// (10:1) 3.7 (d_max/d_aw)(d_max/d_min)/kappa (kappa = 1e3, I = 0.1, both pressures).
double static_overlap_estimate(const ShearCellConfig& c);
/// The largest measured coefficient, rounded up (mono): S is an upper estimate.
inline constexpr double kStaticOverlapCoefficient = 7.0;
/// Refusal above S = 0.25: the static overlaps would reach the blow-up check (half the smaller
/// radius). For equal spheres that is kappa < 28 (the former bound was kappa >= 10).
inline constexpr double kMaxStaticOverlapEstimate = 0.25;
/// Warning above S = 0.05, the extremes grid's accuracy bound on the largest overlap (mono:
/// kappa < 140).
inline constexpr double kWarnStaticOverlapEstimate = 0.05;

/// Estimated largest collision overlap of a sheared packing, relative to the smallest diameter
/// (docs/shear-sim.md): two largest grains on neighbouring layers approach at the shear velocity
/// difference v = rate d_max and squeeze a smallest grain between them; the two contacts in series
/// stop the pair (reduced mass m_max/2, stiffness k_n/2) at a total compression v sqrt(m_max/k_n),
/// half of it per contact (undamped, an upper bound for one collision):
///   E = (rate d_max / 2) sqrt(m_max / k_n) / d_min = (I_max/2) sqrt(pi / (6 kappa_max)) d_max/d_min,
/// with I_max = rate d_max sqrt(rho/P) and kappa_max = k_n/(P d_max). Dimensionless.
double collision_overlap_estimate(const ShearCellConfig& c);

/// Plate speed of the compaction's approach (m/s): sqrt(P/rho), lowered so that the collision
/// overlap estimate of the approach stays at most kMaxApproachOverlapEstimate. While the gap is
/// dilute the plate moves at twice this speed, and a grain it meets leaves at twice the plate's
/// speed, so grains meet at up to v = 4 u; the estimate is that of collision_overlap_estimate()
/// with rate d_max replaced by v: E_a = (v/2) sqrt(m_max/k_n)/d_min. Without the cap a 10:1 mix at
/// kappa = 1e3 (E_a = 0.55) blew up in one of three compactions at e_n = 0.99 (docs/validation.md).
double compaction_approach_speed(const ShearCellConfig& c);
/// The cap of compaction_approach_speed() on its collision overlap estimate (dimensionless).
inline constexpr double kMaxApproachOverlapEstimate = 0.1;

/// The refusal bound on collision_overlap_estimate(): the blow-up check of the DEM stops a run
/// whose overlap exceeds half the smaller radius, i.e. 1/4 of the smaller diameter.
inline constexpr double kMaxCollisionOverlapEstimate = 0.25;

/// Collision overlap number of docs/extremes.md (bound 2), dimensionless:
///   omega = I_cw kappa^(-1/2) (d_max/d_aw)^(3/2) (d_max/d_min),   I_cw = rate d_aw sqrt(rho/P),
/// = collision_overlap_estimate() / ((1/2) sqrt(pi/6)). Depends on rate, k_n, rho and the GSD only
/// (P cancels), so it applies to the Lees-Edwards box as well.
double collision_omega(const ShearCellConfig &c);

/// The same without the sandwich factor d_max/d_min: the collision number of the largest grains,
///   omega_L = omega d_min/d_max = I_max kappa_max^(-1/2) = rate d_max^(3/2) sqrt(rho/k_n),
/// with I_max = rate d_max sqrt(rho/P), kappa_max = k_n/(P d_max). Two largest grains meeting at
/// the shear velocity difference rate d_max overlap by sqrt(pi/12) omega_L d_max. The measured
/// largest overlap of every run at I >= 0.8 (mono, 3.16:1 and 10:1 GSDs, kappa 1e2 ... 1e4,
/// e_n 0.05 ... 0.99) was 1.2-3.7 omega_L of the smallest diameter, whatever d_max/d_min
/// (docs/extremes.md, bound 2): omega_L, not omega, predicts the overlap across GSDs.
double collision_omega_largest(const ShearCellConfig &c);

/// Refusal bound on omega_L (exit 2), i.e. omega <= 0.05 d_max/d_min: at omega_L = 0.05 the
/// largest overlaps expected (up to ~4 omega_L) reach 0.2 of the smallest diameter, close to the
/// blow-up check (0.25); runs blew up from omega_L = 0.058 (D3_e2_r3, e_n = 0.99, I = 1,
/// kappa = 1e3) and mono reached 0.21 at omega_L = 0.1 (docs/extremes.md, bound 2). The profiles'
/// largest omega_L is 0.047 (smoke, D3_e2_r3 at I = 0.8, kappa = 1e3).
inline constexpr double kMaxCollisionOmegaLargest = 0.05;

/// Above this omega_L (a quarter of the refusal bound), overlaps beyond 5 % of the smallest
/// diameter are likely: a warning, not a refusal (docs/extremes.md, bound 2).
inline constexpr double kWarnCollisionOmegaLargest = 0.0125;

/// d_max/d_min below which the cell warns that equal spheres crystallise under shear (measured:
/// 1.0 orders within a few strains at I = 0.03, 1.22 does not; docs/validation.md).
inline constexpr double kWarnNearMonodisperse = 1.2;

/// Solid fraction of the compacted column at which the cell warns that its measuring slab will
/// probably be empty: the grains at this fraction between the tooth tips, the tooth valleys
/// filled at it too (validate refuses only what is empty even at solid fraction 0.5 with empty
/// valleys). Measured: 1000 grains of the 10:1 mix (d in [1, 10] cm) in the default 50 x 50 cm
/// box passed that check and stood 0.112 m high between the tips after the compaction, against
/// 2 --margin = 0.2 m (twenty-fourth session); this estimate, 0.070 m, warns.
inline constexpr double kWarnSlabSolidFraction = 0.64;

/// Warnings for a valid configuration (one sentence each, naming the flags), for the tool to print
/// on stderr: the collision number omega_L above kWarnCollisionOmegaLargest; pressure_warnings();
/// a near-monodisperse GSD (d_max/d_min < kWarnNearMonodisperse), which crystallises in the cell;
/// a measuring slab that will probably be empty after the compaction (kWarnSlabSolidFraction).
std::vector<std::string> warnings(const ShearCellConfig &c);
/// The collision part of warnings() alone (omega_L above kWarnCollisionOmegaLargest; no
/// geometry): what applies to any scene with these grains, rate and stiffness.
std::vector<std::string> collision_warnings(const ShearCellConfig &c);
/// The part of warnings() that needs the imposed pressure: the static overlap estimate above
/// kWarnStaticOverlapEstimate, and I_cw above kWarnSteadyShearFraction of the steady-state bound.
std::vector<std::string> pressure_warnings(const ShearCellConfig &c);

/// What the run loop asks of its caller (the tool): all optional.
struct RunHooks {
  std::function<void(const rw::SeriesRow&)> on_row;       ///< a new output row
  std::function<bool()> stop_requested;                   ///< e.g. SIGINT/SIGTERM seen
  std::function<bool()> checkpoint_due;                   ///< e.g. wall-clock interval elapsed
  std::function<void()> write_checkpoint;                 ///< save() to a file, atomically
  std::function<void(const std::string&)> progress;       ///< a progress line (already throttled by the caller)
};

class ShearCell {
 public:
  enum class Phase : std::int32_t { kCompaction = 0, kShear = 1, kDone = 2 };

  /// Validates, builds the cell and places the grains (no time step taken yet).
  explicit ShearCell(ShearCellConfig cfg);
  /// A cell restored from a checkpoint written by save() of the same version (any_version: of
  /// any build with the same layout; a benchmark aid for comparing builds on one packing).
  static ShearCell restore(std::istream& is, bool any_version = false);
  void save(std::ostream& os) const;

  /// Continues a restored run to a new total `strain` (`--resume FILE --strain S`): the shear
  /// schedule ends at S instead, also for a finished run (its final checkpoint). Rows already
  /// written stay; when the old end was not an output step its row remains as an extra one.
  /// No-op when S equals the run's --strain. UsageError (exit 2) when S is not beyond the strain
  /// already run, outside (0, 1e6], or the run counts --steps.
  void extend_strain(double strain);
  /// Changes the time step of a restored run to dt_frac contact times (`--resume FILE --dt-frac
  /// F`), only at the start of the shear (a --save-compacted checkpoint): time-step twins then
  /// shear the same compacted packing (docs/tradeoff.md). The schedule is recomputed in steps; the
  /// plate keeps its mass unless the new step needs the numerical floor. No-op when F equals the
  /// run's. UsageError (exit 2) elsewhere in the run, or beyond the stability bounds.
  void set_dt_frac(double dt_frac);

  /// Runs until the end (returns true) or until stop_requested (returns false, state intact so
  /// that save() and a later run() continue exactly). Throws RuntimeFailure on a blow-up.
  bool run(const RunHooks& hooks);

  /// Threads of the DEM loops (results do not depend on it); not part of checkpoints.
  void set_threads(int t) { sys_.set_threads(t); }
  const ShearCellConfig& config() const { return cfg_; }
  const dem::System& system() const { return sys_; }
  const rw::RunWriter& writer() const { return writer_; }
  Phase phase() const { return phase_; }
  double strain() const;
  /// Gap H between the mid-planes of the two tooth rows (m).
  double gap() const;
  /// Normal stress on the top plate (Pa) of the last force evaluation.
  double top_wall_stress() const;
  /// Steps taken (all phases) and steps in this process.
  std::int64_t steps_total() const { return sys_.step_count; }
  double servo_tau() const { return servo_tau_; }
  /// Mass of the top plate during compaction (kg): the grains' total mass, floored so that the
  /// stiff mode of the plate on the packing has >= 20 steps per radian (docs/shear-sim.md,
  /// "Compaction"). The shear servo's plate_mass (~ 1/rate) takes over when the shear starts.
  double compaction_mass() const;
  /// Plate time of the compaction plate, sqrt(M_c H_dense / (E A)) (s).
  double compaction_tau() const;
  /// Fraction of the shear schedule done, in [0, 1] (0 during compaction).
  double shear_fraction() const {
    return total_shear_steps_ > 0 ? double(shear_steps_) / double(total_shear_steps_) : 0.0;
  }
  double compaction_end_time() const { return t_shear0_; }
  /// Wall-clock seconds this process spent in measurements and output rows (slip-factor
  /// updates, output_row), for the benchmark's time split.
  double measure_seconds() const { return measure_seconds_; }

 private:
  ShearCell() = default;
  void build();
  void place_grains();
  void set_plate_velocity();
  void set_schedule();
  double plate_mass_floor() const;
  /// The shear servo's plate: mass (floored by plate_mass_floor()), servo_tau_, servo_margin_.
  void set_plate_mass(double mass);
  void output_row();
  void update_slip_factor();
  msr::Slab slab() const;

  ShearCellConfig cfg_;
  dem::System sys_;
  rw::RunWriter writer_;
  Phase phase_ = Phase::kCompaction;
  // Derived parameters (recomputed by build(), also stored for the attributes).
  double d_min_ = 0, d_max_ = 0, d_aw_ = 0, tc_min_ = 0, servo_tau_ = 0, v_max_ = 0, modulus_ = 0;
  int n_teeth_ = 0, n_bins_ = 0;
  // Servo and schedule state.
  double plate_mass_ = 0, compaction_limit_ = 0, solid_volume_ = 0, v_approach_ = 0;
  bool approaching_ = true;
  double slip_factor_ = 1, servo_margin_ = 0, grains_mass_ = 0;
  std::int64_t slip_interval_ = 1;
  double sigma_ema_ = 0, t_shear0_ = 0;
  std::int64_t shear_steps_ = 0, steps_per_output_ = 1, total_shear_steps_ = 0;
  double measure_seconds_ = 0;  // not part of checkpoints
};

/// Parses gsd-gen's diameter table (column `d`, metres); "-" reads stdin. Fills diameters and,
/// from the table's provenance command line when present, dist/eta/dmin/dmax.
void read_diameters(const std::string& path, ShearCellConfig& cfg);

}  // namespace polyshear::scene

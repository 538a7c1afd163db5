#include "polyshear/scene/shear_cell.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstring>
#include <numbers>
#include <sstream>

#include "polyshear/core/errors.h"
#include "polyshear/core/rng.h"
#include "polyshear/core/version.h"
#include "polyshear/dem/serialize.h"
#include "polyshear/gsd/stats.h"
#include "polyshear/scene/checkpoint_io.h"
#include "polyshear/scene/grain_sizes.h"
#include "polyshear/scene/kinetic_bound.h"
#include "polyshear/scene/resume.h"
#include "polyshear/io/tsv.h"

namespace polyshear::scene {

namespace {

std::string num(double x) { return io::format_number(x); }

void require(bool ok, const std::string& msg) {
  if (!ok) throw UsageError(msg);
}

/// The normal stiffness of a configuration (N/m): --kn, or kappa P d_aw (kappa default 1e4).
double effective_kn(const ShearCellConfig &c) {
  if (std::isfinite(c.kn)) return c.kn;
  return (std::isfinite(c.kappa) ? c.kappa : 1e4) * c.pressure * volume_weighted_diameter(c.diameters);
}

/// The stiffness number kappa = k_n / (P d_aw) of a configuration (from --kn or --kappa).
double effective_kappa(const ShearCellConfig &c) {
  return effective_kn(c) / (c.pressure * volume_weighted_diameter(c.diameters));
}

/// The inertial number I_cw = rate d_aw sqrt(rho / P) of a configuration.
double inertial_number(const ShearCellConfig &c) {
  return c.rate * volume_weighted_diameter(c.diameters) * std::sqrt(c.density / c.pressure);
}

/// "raise --kappa to at least X" (or, with --kn, "raise --kn to at least X N/m or lower --pressure
/// to at most Y Pa"): what divides the static overlap estimate by `over`.
std::string stiffer(const ShearCellConfig &c, double over) {
  const double kn = effective_kn(c);
  if (std::isfinite(c.kn))
    return "raise --kn to at least " + num(kn * over) + " N/m or lower --pressure to at most " +
           num(c.pressure / over) + " Pa";
  return "raise --kappa to at least " + num(effective_kappa(c) * over);
}

/// "--kappa/--kn, --pressure: estimated static overlap ... = s of the smallest diameter exceeds
/// <bound>": the start of the warning and of the refusal on the static overlap (bound 6).
std::string static_exceeds(double s, double bound) {
  return "--kappa/--kn, --pressure: estimated static overlap " + num(kStaticOverlapCoefficient) +
         " (d_max/d_aw)(d_max/d_min)/kappa = " + num(s) + " of the smallest diameter exceeds " + num(bound);
}

/// d_max/d_min of the grains (1 when there are none).
double size_ratio(const ShearCellConfig &c) {
  if (c.diameters.empty()) return 1.0;
  const auto [mn, mx] = std::minmax_element(c.diameters.begin(), c.diameters.end());
  return *mx / *mn;
}

// Overlap, relative to d_min, of two largest grains approaching at v and squeezing a smallest
// one (docs/shear-sim.md, "Collision overlap"): (v/2) sqrt(m_max/k_n) / d_min.
double impact_overlap(const ShearCellConfig& c, double v) {
  const auto [mn, mx] = std::minmax_element(c.diameters.begin(), c.diameters.end());
  return 0.5 * v * std::sqrt(c.density * volume_of(*mx) / effective_kn(c)) / *mn;
}

// "--rate, --kappa/--kn: collision overlap number omega = ... exceeds <bound> d_max/d_min = ...
// (d_max/d_min = r": the start of the warning and of the refusal on omega_L (the caller ends it).
std::string omega_exceeds(double oml, double ratio, const std::string& bound_words, double bound) {
  return "--rate, --kappa/--kn: collision overlap number omega = I_cw kappa^(-1/2) (d_max/d_aw)^(3/2) "
         "(d_max/d_min) = " +
         num(oml * ratio) + " exceeds " + bound_words + num(bound) + " d_max/d_min = " + num(bound * ratio) +
         " (d_max/d_min = " + num(ratio);
}

/// The cell's geometry with the constructor's defaults (lx, ly: 5 d_max; tooth length and height,
/// --margin: d_max), for the cell and for the checks made before it is built.
struct CellGeometry {
  double lx, ly, tooth_length, tooth_height, margin;
};
CellGeometry cell_geometry(const ShearCellConfig& c, double d_max) {
  auto given_or = [](double v, double fallback) { return std::isnan(v) ? fallback : v; };
  return {given_or(c.lx, 5 * d_max), given_or(c.ly, 5 * d_max), given_or(c.tooth_length, d_max),
          given_or(c.tooth_height, d_max), given_or(c.margin, d_max)};
}

/// Height (m) of a column of grains of solid volume vs between the tooth tips at solid fraction
/// phi: vs over phi times the box area, less the tooth valleys' share (lx ly h over the two
/// plates) when they are filled at phi too. The measuring slab exists when it exceeds 2 --margin.
double column_between_tips(double vs, const CellGeometry& g, double phi, bool valleys_filled) {
  return vs / (phi * g.lx * g.ly) - (valleys_filled ? g.tooth_height : 0.0);
}

}  // namespace

double collision_overlap_estimate(const ShearCellConfig& c) {
  return impact_overlap(c, c.rate * *std::max_element(c.diameters.begin(), c.diameters.end()));
}

double compaction_approach_speed(const ShearCellConfig& c) {
  const double u = std::sqrt(c.pressure / c.density);
  const double e = impact_overlap(c, 4 * u);  // plate at 2u; a grain it meets leaves at 2 x 2u
  return e > kMaxApproachOverlapEstimate ? u * kMaxApproachOverlapEstimate / e : u;
}

double collision_omega(const ShearCellConfig &c) {
  return collision_overlap_estimate(c) / (0.5 * std::sqrt(std::numbers::pi / 6));
}

double collision_omega_largest(const ShearCellConfig &c) { return collision_omega(c) / size_ratio(c); }

std::vector<std::string> collision_warnings(const ShearCellConfig &c) {
  std::vector<std::string> w;
  const double oml = collision_omega_largest(c), ratio = size_ratio(c);
  if (oml > kWarnCollisionOmegaLargest)
    w.push_back(omega_exceeds(oml, ratio, "", kWarnCollisionOmegaLargest) +
                "): overlaps beyond 5 % of the smallest diameter are likely (docs/extremes.md, bound 2); "
                "lower --rate or raise --kappa for accurate results");
  return w;
}

double static_overlap_estimate(const ShearCellConfig& c) {
  const auto [mn, mx] = std::minmax_element(c.diameters.begin(), c.diameters.end());
  const double daw = volume_weighted_diameter(c.diameters);
  return kStaticOverlapCoefficient * (*mx / daw) * (*mx / *mn) / effective_kappa(c);
}

std::vector<std::string> pressure_warnings(const ShearCellConfig &c) {
  std::vector<std::string> w;
  if (c.diameters.empty()) return w;
  if (const double s = static_overlap_estimate(c); s > kWarnStaticOverlapEstimate)
    w.push_back(static_exceeds(s, kWarnStaticOverlapEstimate) + " (docs/extremes.md, bound 6); for overlaps within 5 %: " +
                stiffer(c, s / kWarnStaticOverlapEstimate));
  if (auto s = steady_shear_warning(inertial_number(c), c.en, c.mu); !s.empty()) w.push_back(s);
  return w;
}

std::vector<std::string> warnings(const ShearCellConfig &c) {
  std::vector<std::string> w = collision_warnings(c);
  for (auto& s : pressure_warnings(c)) w.push_back(std::move(s));
  if (!c.diameters.empty()) {
    const auto [mn, mx] = std::minmax_element(c.diameters.begin(), c.diameters.end());
    if (*mx / *mn < kWarnNearMonodisperse)
      w.push_back("--diameters: d_max/d_min = " + num(*mx / *mn) + " < " + num(kWarnNearMonodisperse) +
                  ": equal spheres crystallise in the sawtooth cell under shear (within a few strains at "
                  "I = 0.03: phi_s 0.593 -> 0.630, mu_eff ~10 % below the bulk rheology; docs/validation.md); "
                  "for monodisperse rheology use --scene le, or a size spread of >= 10 % (d_max/d_min >= 1.22 "
                  "did not order)");
    // The column between the tooth tips after the compaction.
    const CellGeometry g = cell_geometry(c, *mx);
    const double margin = g.margin;
    const double gap = column_between_tips(solid_volume(c.diameters), g, kWarnSlabSolidFraction, true);
    if (!(gap > 2 * margin))
      w.push_back("--diameters, --lx, --ly, --margin: at solid fraction " + num(kWarnSlabSolidFraction) +
                  " the grains would stand about " + num(gap) + " m high between the tooth tips after the "
                  "compaction, not more than 2 --margin = " + num(2 * margin) + " m: the measuring slab "
                  "will probably be empty and the run then stops when the compaction ends; use more "
                  "grains, a smaller box or a smaller --margin");
  }
  return w;
}

void validate_model(const ShearCellConfig& c) {
  require(c.diameters.size() >= 2, "--diameters: need at least 2 grains (got " +
                                       std::to_string(c.diameters.size()) + ")");
  for (std::size_t k = 0; k < c.diameters.size(); ++k)
    require(std::isfinite(c.diameters[k]) && c.diameters[k] > 0 && c.diameters[k] < 1e3,
            "--diameters: diameter " + std::to_string(k + 1) + " is " + num(c.diameters[k]) +
                " m; valid range (0, 1000) m");
  const auto [mn, mx] = std::minmax_element(c.diameters.begin(), c.diameters.end());
  require(*mx / *mn <= 100, "--diameters: size ratio d_max/d_min = " + num(*mx / *mn) + "; valid range [1, 100]");
  require(std::isfinite(c.density) && c.density > 0, "--density: must be in (0, inf) kg/m^3, got " + num(c.density));
  require(std::isfinite(c.en) && c.en > 0 && c.en <= 1, "--en: must be in (0, 1], got " + num(c.en));
  require(std::isfinite(c.kt_ratio) && c.kt_ratio > 0 && c.kt_ratio <= 10,
          "--kt-ratio: must be in (0, 10], got " + num(c.kt_ratio));
  require(std::isfinite(c.mu) && (c.mu == 0 || (c.mu >= 1e-4 && c.mu <= 10)),
          "--mu: must be 0 or in [1e-4, 10], got " + num(c.mu));
  require(std::isfinite(c.pressure) && c.pressure > 0 && c.pressure <= 1e12,
          "--pressure: required, in (0, 1e12] Pa, got " + num(c.pressure));
  require(std::isfinite(c.rate) && c.rate > 0 && c.rate <= 1e9, "--rate: required, in (0, 1e9] 1/s, got " + num(c.rate));
  require(!(std::isfinite(c.kn) && std::isfinite(c.kappa)), "--kn and --kappa: give one of them, not both");
  if (!std::isnan(c.kn)) require(std::isfinite(c.kn) && c.kn > 0, "--kn: must be in (0, inf) N/m, got " + num(c.kn));
  if (!std::isnan(c.kappa))
    require(std::isfinite(c.kappa) && c.kappa >= 10 && c.kappa <= 1e9, "--kappa: must be in [10, 1e9], got " + num(c.kappa));
  if (std::isfinite(c.kn) && c.kn > 0) {
    const double kappa = effective_kappa(c);
    require(kappa >= 10 && kappa <= 1e9, "--kn: implies kappa = kn/(pressure d_aw) = " + num(kappa) +
                                             "; valid range [10, 1e9] (and the static overlap bound below)");
  }
  {
    // Collision overlap (docs/extremes.md, bound 2): omega <= 0.05 d_max/d_min (the largest grains'
    // collision number omega_L <= 0.05), and the sandwich estimate E <= 0.25 (stricter only for
    // d_max/d_min > 13.8). Both scale as rate / sqrt(k_n): the message gives the largest rate and
    // the smallest stiffness that pass both.
    const double oml = collision_omega_largest(c), ratio = size_ratio(c);
    const double e = collision_overlap_estimate(c);
    const double over = std::max(oml / kMaxCollisionOmegaLargest, e / kMaxCollisionOverlapEstimate);
    const double kn = effective_kn(c), kappa = effective_kappa(c);
    require(oml <= kMaxCollisionOmegaLargest,
            omega_exceeds(oml, ratio, "the bound ", kMaxCollisionOmegaLargest) +
                " of the grains; docs/extremes.md, bound 2): the largest overlaps would reach the blow-up "
                "check (a quarter of the smallest diameter); lower --rate to at most " +
                num(c.rate / over) + " 1/s or raise --kappa to at least " + num(kappa * over * over) +
                " (--kn to at least " + num(kn * over * over) + " N/m)");
    require(e <= kMaxCollisionOverlapEstimate,
            "--rate, --kappa/--kn: estimated collision overlap (rate d_max/2) sqrt(m_max/kn) = " + num(e) +
                " of the smallest diameter exceeds the blow-up bound " + num(kMaxCollisionOverlapEstimate) +
                " (half the smaller radius; docs/shear-sim.md, \"Collision overlap\"); lower --rate or raise --kappa "
                "(the estimate scales as rate / sqrt(kappa))");
  }
  dem::ContactParams cp{1.0, c.en, c.kt_ratio, c.mu};
  const double fmax = dem::max_dt_fraction(cp);
  {
    // (the range given is the smaller of the two bounds: the dashpot's is the lower one for
    // every en below ~0.9)
    const double fd = dem::max_dt_fraction_dashpot(cp);
    require(std::isfinite(c.dt_frac) && c.dt_frac > 0 && c.dt_frac <= fmax,
            "--dt-frac: must be in (0, " + num(std::min(fmax, fd)) + "] (the smaller of the Verlet stability bound " +
                num(fmax) + " for en = " + num(c.en) + ", kt/kn = " + num(c.kt_ratio) +
                ", docs/shear-sim.md, and the dashpot bound " + num(fd) + ", docs/extremes.md, bound 1), got " +
                num(c.dt_frac));
    require(c.dt_frac <= fd,
            "--dt-frac, --en: dt-frac = " + num(c.dt_frac) +
                " exceeds the dashpot stability bound " + num(fd) + " for en = " + num(c.en) +
                " (a smallest grain damped by 12 contacts, 12-contact gamma dt = " +
                num(12 * std::numbers::pi * dem::damping_ratio(c.en) * c.dt_frac /
                    std::sqrt(1 - std::pow(dem::damping_ratio(c.en), 2))) +
                "; docs/extremes.md, bound 1); lower --dt-frac to at most " + num(fd) +
                " or raise --en");
  }
  const double dmax = *mx, dmin = *mn;
  const double skin = std::isnan(c.skin) ? 0.1 * dmin : c.skin;
  require(std::isfinite(skin) && skin > 0 && skin <= dmax, "--skin: must be in (0, d_max], got " + num(skin));
  const double lmin = 2 * (dmax + skin);
  for (auto [flag, v] : {std::pair{"--lx", c.lx}, std::pair{"--ly", c.ly}})
    if (!std::isnan(v))
      require(std::isfinite(v) && v >= lmin && v <= 1e6 * dmax,
              std::string(flag) + ": must be in [2 (d_max + skin) = " + num(lmin) + ", 1e6 d_max] m, got " + num(v));
  if (!std::isnan(c.tooth_length))
    require(std::isfinite(c.tooth_length) && c.tooth_length >= 0.1 * dmin && c.tooth_length <= cell_geometry(c, dmax).lx,
            "--tooth-length: must be in [0.1 d_min, lx] m, got " + num(c.tooth_length));
  if (!std::isnan(c.tooth_height))
    require(std::isfinite(c.tooth_height) && c.tooth_height >= 0.05 * dmin && c.tooth_height <= 10 * dmax,
            "--tooth-height: must be in [0.05 d_min, 10 d_max] m, got " + num(c.tooth_height));
  require(std::isfinite(c.tooth_apex) && c.tooth_apex > 0 && c.tooth_apex <= 1,
          "--tooth-apex: must be in (0, 1], got " + num(c.tooth_apex));
  const bool by_strain = !std::isnan(c.strain), by_steps = c.steps >= 0;
  require(by_strain != by_steps || (!by_strain && !by_steps), "--strain and --steps: give one of them, not both");
  require(by_strain || by_steps, "--strain or --steps: one is required");
  if (by_strain) require(std::isfinite(c.strain) && c.strain > 0 && c.strain <= 1e6, "--strain: must be in (0, 1e6], got " + num(c.strain));
  if (by_steps) require(c.steps >= 1 && c.steps <= 1000000000000LL, "--steps: must be in [1, 1e12], got " + std::to_string(c.steps));
  require(std::isfinite(c.output_every) && c.output_every > 0 && c.output_every <= 1e6,
          "--output-every: must be in (0, 1e6] (strain), got " + num(c.output_every));
  if (!std::isnan(c.margin))
    require(std::isfinite(c.margin) && c.margin >= 0 && c.margin <= 100 * dmax,
            "--margin: must be in [0, 100 d_max] m, got " + num(c.margin));
  if (!std::isnan(c.servo_tau))
    require(std::isfinite(c.servo_tau) && c.servo_tau > 0, "--servo-tau: must be in (0, inf) s, got " + num(c.servo_tau));
  require(std::isfinite(c.phi_init) && c.phi_init >= 0.01 && c.phi_init <= 0.35,
          "--phi-init: must be in [0.01, 0.35], got " + num(c.phi_init));
}

void validate_at_pressure(const ShearCellConfig& c) {
  const std::string refusal = steady_shear_refusal(inertial_number(c), c.rate, c.en, c.mu);
  require(refusal.empty(), refusal);
  const double s = static_overlap_estimate(c);
  if (s > kMaxStaticOverlapEstimate)
    throw UsageError(static_exceeds(s, kMaxStaticOverlapEstimate) +
                     " (the blow-up check, half the smaller radius; docs/extremes.md, bound 6): the grains are too "
                     "soft for the pressure; " + stiffer(c, s / kMaxStaticOverlapEstimate));
}

void validate(const ShearCellConfig& c) {
  validate_model(c);
  validate_at_pressure(c);
}

ShearCell::ShearCell(ShearCellConfig cfg) : cfg_(std::move(cfg)) {
  validate(cfg_);
  build();
  place_grains();
  sys_.initialise();
  // Output definition and attributes.
  std::vector<std::string> extra{"servo_stress", "plate_vz",         "plate_vx",  "slip_factor",
                                 "elastic_energy", "energy_dissipated", "plate_work"};
  writer_ = rw::RunWriter(rw::standard_series_names(extra));
  const auto st = gsd::sample_stats(cfg_.diameters);
  auto& w = writer_;
  w.set_attribute("dist", cfg_.dist);
  w.set_attribute("run_id", cfg_.run_id);
  w.set_attribute("version", std::string(version_string));
  w.set_attribute("command", cfg_.command);
  const dem::ContactParams& p = sys_.params;
  const std::pair<const char*, double> nums[] = {
      {"eta", cfg_.eta}, {"dmin", std::isnan(cfg_.dmin) ? d_min_ : cfg_.dmin},
      {"dmax", std::isnan(cfg_.dmax) ? d_max_ : cfg_.dmax}, {"mu_p", p.mu}, {"en", p.en},
      {"kt_ratio", p.kt_ratio}, {"density", cfg_.density}, {"pressure", cfg_.pressure},
      {"rate", cfg_.rate}, {"kn", p.kn}, {"kappa", p.kn / (cfg_.pressure * d_aw_)}, {"dt", sys_.dt},
      {"n_particles", double(cfg_.diameters.size())}, {"seed", double(cfg_.seed)},
      {"d_mean", st.d_mean}, {"d_aw", st.d_aw}, {"S_v", st.S_v}, {"delta_v", st.delta_v},
      {"I_GVD", st.I_GVD}, {"lx", sys_.box.lx}, {"ly", sys_.box.ly},
      // extras
      {"dt_frac", cfg_.dt_frac}, {"contact_time_min", tc_min_}, {"skin", sys_.skin},
      {"tooth_length", sys_.walls[0].period}, {"tooth_height", sys_.walls[0].h_max},
      {"tooth_apex", cfg_.tooth_apex}, {"n_teeth", double(n_teeth_)}, {"margin", cfg_.margin},
      {"servo_time", servo_tau_}, {"servo_modulus", modulus_}, {"servo_v_max", v_max_},
      {"plate_mass", plate_mass_}, {"approach_speed", v_approach_},
      {"servo_margin", servo_margin_},
      {"output_every", cfg_.output_every}, {"phi_init", cfg_.phi_init},
      {"slip_compensation", cfg_.slip_compensation ? 1.0 : 0.0},
      {"collision_overlap_estimate", collision_overlap_estimate(cfg_)}};
  for (const auto& [k, v] : nums) w.set_attribute(k, v);
  w.set_attribute("measuring_region",
                  "bulk slab from margin above the bottom tooth tips to margin below the top tooth "
                  "tips, full box in x and y; height = gap between the tooth mid-planes");
  w.set_attribute("servo", "top plate of mass M under the load P A: M dvz/dt = (sigma_top - P) A; "
                           "servo_time = sqrt(M H / (E A)), E = kn/d_aw; vx = rate H");
  w.set_attribute("units", "SI (m, kg, s, N, Pa)");
  w.set_diameters(cfg_.diameters);
}

void ShearCell::build() {
  const auto& d = cfg_.diameters;
  const auto [mn, mx] = std::minmax_element(d.begin(), d.end());
  d_min_ = *mn, d_max_ = *mx;
  d_aw_ = volume_weighted_diameter(d);
  if (std::isnan(cfg_.kappa) && std::isnan(cfg_.kn)) cfg_.kappa = 1e4;
  const double kn = effective_kn(cfg_);
  sys_.params = dem::ContactParams{kn, cfg_.en, cfg_.kt_ratio, cfg_.mu};
  const double m_min = cfg_.density * volume_of(d_min_);
  tc_min_ = dem::contact_time(kn, 0.5 * m_min, cfg_.en);
  sys_.dt = cfg_.dt_frac * tc_min_;
  sys_.skin = std::isnan(cfg_.skin) ? 0.1 * d_min_ : cfg_.skin;
  const CellGeometry geo = cell_geometry(cfg_, d_max_);
  cfg_.lx = geo.lx, cfg_.ly = geo.ly, cfg_.tooth_length = geo.tooth_length;
  cfg_.tooth_height = geo.tooth_height, cfg_.margin = geo.margin;
  n_teeth_ = std::max(1, static_cast<int>(std::lround(cfg_.lx / cfg_.tooth_length)));
  const double tl = cfg_.lx / n_teeth_;
  sys_.box = dem::Box{cfg_.lx, cfg_.ly, 1.0, false};
  // Column height for the dilute start.
  const double vs = solid_volume(d);
  const double h = cfg_.tooth_height;
  const double col = vs / (cfg_.phi_init * cfg_.lx * cfg_.ly) + d_max_;
  // The measuring slab (slab(), first needed when the compaction ends) must exist: even at solid
  // fraction 0.5, looser than any packing compacted under a pressure (random loose packing of
  // very frictional spheres is ~0.55; shear only dilates it later, which widens the slab), the
  // grains must stand higher than 2 --margin between the tooth tips (the grains in the tooth
  // valleys only lower them). Refused now rather than after the compaction.
  constexpr double kLoosest = 0.5, kTypical = 0.64;  // (kTypical: the advice's solid fraction)
  const double loose_gap = column_between_tips(vs, geo, kLoosest, false);
  if (!(loose_gap > 2 * cfg_.margin))
    throw UsageError("--diameters, --lx, --ly, --margin: " + std::to_string(d.size()) + " grains of solid volume " +
                     num(vs) + " m^3 stand at most " + num(loose_gap) + " m high over the " + num(cfg_.lx) + " x " +
                     num(cfg_.ly) + " m^2 box (at solid fraction " + num(kLoosest) + "), not more than 2 --margin = " +
                     num(2 * cfg_.margin) + " m: the measuring slab would be empty; use more grains (about " +
                     std::to_string(static_cast<long long>(std::ceil(static_cast<double>(d.size()) * (2 * cfg_.margin + 2 * d_max_) /
                                                                      (loose_gap * kLoosest / kTypical)))) +
                     " for a slab of 2 d_max at solid fraction " + num(kTypical) + "), a smaller box or a smaller --margin");
  sys_.walls.clear();
  sys_.walls.push_back(dem::Wall::sawtooth(0.0, +1, tl, h, n_teeth_, cfg_.tooth_apex));
  sys_.walls.push_back(dem::Wall::sawtooth(h + col + h, -1, tl, h, n_teeth_, cfg_.tooth_apex));
  // Servo (docs/shear-sim.md): a plate of mass M under the load P A. Two modes matter: against a
  // jammed packing (stiffness E A/H, E = kn/d_aw) the plate time is t_s = sqrt(M H/(E A)), which
  // must be long against the contact time t_c; against a flowing packing (stiffness ~ P A/H) it is
  // t_g = sqrt(M H/(P A)) = sqrt(kappa_E) t_s, which must be short against 1/rate. M balances the
  // two margins, t_s/t_c = (1/rate)/t_g:  M = (A/H) sqrt(E P) t_c / rate, with t_c of two d_aw
  // grains and H the dense height; the common margin is (sqrt(E/P) rate t_c)^(-1/2).
  modulus_ = kn / d_aw_;
  solid_volume_ = vs;
  grains_mass_ = 0;
  for (double x : d) grains_mass_ += cfg_.density * volume_of(x);
  const double area = cfg_.lx * cfg_.ly;
  const double h_dense = vs / (0.6 * area);
  const double m_aw = cfg_.density * volume_of(d_aw_);
  const double tc_aw = dem::contact_time(kn, 0.5 * m_aw, cfg_.en);
  if (std::isnan(cfg_.servo_tau)) {
    plate_mass_ = area / h_dense * std::sqrt(modulus_ * cfg_.pressure) * tc_aw / cfg_.rate;
  } else {  // M from the requested stiff-mode time t_s
    plate_mass_ = cfg_.servo_tau * cfg_.servo_tau * modulus_ * area / h_dense;
  }
  set_plate_mass(plate_mass_);
  v_approach_ = compaction_approach_speed(cfg_);
  v_max_ = 4 * std::sqrt(cfg_.pressure / cfg_.density);
  // Compaction time limit: 100 inertial traversals of the initial column.
  compaction_limit_ = 100 * col / v_approach_ + 1000 * compaction_tau();
  set_schedule();
}

void ShearCell::set_schedule() {
  // Shear schedule in steps.
  const double dgamma = cfg_.rate * sys_.dt;
  steps_per_output_ = std::max<std::int64_t>(1, std::llround(cfg_.output_every / dgamma));
  slip_interval_ = std::max<std::int64_t>(1, std::llround(0.01 / dgamma));
  total_shear_steps_ = cfg_.steps >= 0 ? cfg_.steps : strain_steps(cfg_.strain, dgamma);
}

void ShearCell::extend_strain(double strain) {
  if (strain == cfg_.strain) return;
  total_shear_steps_ = extended_total_steps(cfg_, strain, cfg_.rate * sys_.dt, phase_ != Phase::kCompaction,
                                            this->strain(), shear_steps_, [](const ShearCellConfig& c) { validate_model(c); });
  cfg_.strain = strain;
  if (phase_ == Phase::kDone) phase_ = Phase::kShear;
  note_resume_change(writer_, "--strain " + num(strain));
}

void ShearCell::set_dt_frac(double dt_frac) {
  if (dt_frac == cfg_.dt_frac) return;
  check_dt_change(phase_ == Phase::kShear && shear_steps_ == 0, phase_ == Phase::kCompaction, this->strain());
  ShearCellConfig c = cfg_;
  c.dt_frac = dt_frac;
  validate_model(c);  // the stability bounds of the new step
  cfg_.dt_frac = dt_frac;
  sys_.dt = dt_frac * tc_min_;
  set_schedule();
  set_plate_mass(plate_mass_);  // kept, unless the new step needs a heavier plate (the floor)
  const std::pair<const char*, double> nums[] = {{"dt", sys_.dt}, {"dt_frac", dt_frac}, {"plate_mass", plate_mass_},
                                                 {"servo_time", servo_tau_}, {"servo_margin", servo_margin_}};
  for (const auto& [k, v] : nums) writer_.set_attribute(k, v);
  note_resume_change(writer_, "--dt-frac " + num(dt_frac));
}

void ShearCell::place_grains() {
  // Random sequential addition, largest first, into the column between the tooth tips.
  std::vector<std::size_t> order(cfg_.diameters.size());
  for (std::size_t k = 0; k < order.size(); ++k) order[k] = k;
  std::stable_sort(order.begin(), order.end(),
                   [&](std::size_t a, std::size_t b) { return cfg_.diameters[a] > cfg_.diameters[b]; });
  const double h = cfg_.tooth_height;
  const double z_lo = h, z_hi = sys_.walls[1].z_base - h;
  const double lx = cfg_.lx, ly = cfg_.ly;
  // Grid of cells; each grain is registered in every cell its bounding box touches.
  double cs = d_min_;
  int nx, ny, nz;
  for (;;) {
    nx = std::max(1, int(lx / cs)), ny = std::max(1, int(ly / cs)), nz = std::max(1, int((z_hi - z_lo) / cs) + 1);
    if (double(nx) * ny * nz <= 8.0 * double(order.size()) + 4096) break;
    cs *= 1.25;
  }
  const double wx = lx / nx, wy = ly / ny;
  std::vector<std::vector<int>> cells(static_cast<std::size_t>(nx) * ny * nz);
  std::vector<double> px(order.size()), py(order.size()), pz(order.size());
  auto cell_index = [&](int ix, int iy, int iz) {
    ix = ((ix % nx) + nx) % nx, iy = ((iy % ny) + ny) % ny, iz = std::clamp(iz, 0, nz - 1);
    return (static_cast<std::size_t>(iz) * ny + iy) * nx + ix;
  };
  Rng rng(cfg_.seed);
  for (std::size_t q = 0; q < order.size(); ++q) {
    const std::size_t k = order[q];
    const double r = 0.5 * cfg_.diameters[k];
    bool placed = false;
    for (int attempt = 0; attempt < 200000 && !placed; ++attempt) {
      const double x = rng.uniform() * lx, y = rng.uniform() * ly;
      const double z = z_lo + r + rng.uniform() * std::max(0.0, z_hi - z_lo - 2 * r);
      bool ok = true;
      const int ax = int(std::floor((x - r) / wx)), bx = int(std::floor((x + r) / wx));
      const int ay = int(std::floor((y - r) / wy)), by = int(std::floor((y + r) / wy));
      const int az = int(std::floor((z - r - z_lo) / cs)), bz = int(std::floor((z + r - z_lo) / cs));
      for (int iz = az; iz <= bz && ok; ++iz)
        for (int iy = ay; iy <= std::min(by, ay + ny - 1) && ok; ++iy)
          for (int ix = ax; ix <= std::min(bx, ax + nx - 1) && ok; ++ix)
            for (int o : cells[cell_index(ix, iy, iz)]) {
              double dx = px[std::size_t(o)] - x, dy = py[std::size_t(o)] - y, dz = pz[std::size_t(o)] - z;
              sys_.box.minimum_image(dx, dy, dz);
              const double c = r + 0.5 * cfg_.diameters[order[std::size_t(o)]];
              if (dx * dx + dy * dy + dz * dz < c * c) {
                ok = false;
                break;
              }
            }
      if (!ok) continue;
      px[q] = x, py[q] = y, pz[q] = z;
      for (int iz = az; iz <= bz; ++iz)
        for (int iy = ay; iy <= std::min(by, ay + ny - 1); ++iy)
          for (int ix = ax; ix <= std::min(bx, ax + nx - 1); ++ix)
            cells[cell_index(ix, iy, iz)].push_back(int(q));
      placed = true;
    }
    if (!placed)
      throw RuntimeFailure("could not place grain " + std::to_string(k) + " (d = " + num(2 * r) +
                           " m) without overlap in the initial column; lower --phi-init");
  }
  // Particle index = index in the diameter table.
  std::vector<double> X(order.size()), Y(order.size()), Zp(order.size());
  for (std::size_t q = 0; q < order.size(); ++q) X[order[q]] = px[q], Y[order[q]] = py[q], Zp[order[q]] = pz[q];
  sys_.p = dem::Particles{};
  for (std::size_t k = 0; k < order.size(); ++k) sys_.p.add(X[k], Y[k], Zp[k], 0.5 * cfg_.diameters[k], cfg_.density);
}

double ShearCell::plate_mass_floor() const {
  // Numerical floor: the stiff mode of the plate on the dense packing (stiffness E A / H_dense)
  // resolved by >= 20 steps per radian.
  const double area = sys_.box.lx * sys_.box.ly, h_dense = solid_volume_ / (0.6 * area);
  return modulus_ * area / h_dense * std::pow(20 * sys_.dt, 2);
}

void ShearCell::set_plate_mass(double mass) {
  plate_mass_ = std::max(mass, plate_mass_floor());
  const double area = sys_.box.lx * sys_.box.ly, h_dense = solid_volume_ / (0.6 * area);
  servo_tau_ = std::sqrt(plate_mass_ * h_dense / (modulus_ * area));
  const double tc_aw = dem::contact_time(sys_.params.kn, 0.5 * cfg_.density * volume_of(d_aw_), cfg_.en);
  servo_margin_ = servo_tau_ / tc_aw;
}

double ShearCell::compaction_mass() const { return std::max(grains_mass_, plate_mass_floor()); }

double ShearCell::compaction_tau() const {
  const double area = sys_.box.lx * sys_.box.ly, h_dense = solid_volume_ / (0.6 * area);
  return std::sqrt(compaction_mass() * h_dense / (modulus_ * area));
}

double ShearCell::gap() const {
  const double h = sys_.walls[0].h_max;
  return (sys_.walls[1].z_base - 0.5 * h) - (sys_.walls[0].z_base + 0.5 * h);
}

double ShearCell::top_wall_stress() const { return sys_.walls[1].fz / (sys_.box.lx * sys_.box.ly); }

double ShearCell::strain() const {
  return phase_ == Phase::kCompaction ? 0.0 : cfg_.rate * sys_.dt * static_cast<double>(shear_steps_);
}

msr::Slab ShearCell::slab() const {
  const double h = sys_.walls[0].h_max;
  const double lo = sys_.walls[0].z_base + h + cfg_.margin, hi = sys_.walls[1].z_base - h - cfg_.margin;
  if (!(hi > lo))
    throw RuntimeFailure("measuring slab is empty: the gap between the tooth tips (" +
                         num(sys_.walls[1].z_base - sys_.walls[0].z_base - 2 * h) +
                         " m) is not larger than 2 --margin (" + num(2 * cfg_.margin) +
                         " m); use more grains or a smaller --margin");
  return {lo, hi, sys_.box.lx, sys_.box.ly};
}

void ShearCell::set_plate_velocity() {
  dem::Wall& top = sys_.walls[1];
  const double P = cfg_.pressure, A = sys_.box.lx * sys_.box.ly;
  const double sigma = top_wall_stress();
  const double H = gap();
  // Moving average of the plate stress over 10 plate times (compaction criterion; a series).
  const double a = std::min(
      1.0, sys_.dt / (10 * (phase_ == Phase::kCompaction ? compaction_tau() : servo_tau_)));
  sigma_ema_ += a * (sigma - sigma_ema_);
  // Approach (docs/shear-sim.md): while the gap is dilute (solid fraction of the gap below 0.45)
  // the plate sweeps the column down at the inertial speed sqrt(P/rho) (twice that below 0.35),
  // lowered for soft wide mixes by compaction_approach_speed().
  const double phi_gap = solid_volume_ / (A * H);
  // The approach also ends when the plate already carries the target stress (a column that
  // jams below 0.45). The servo then starts from rest: entering it at the approach speed, a plate
  // of mass M (large at small rates, M ~ 1/rate) brings M v^2/2 into the packing, which crushed
  // a 200-grain column of mu_p = 0.9 at I = 1e-3 (M = 143 kg; overlap beyond half a radius).
  if (phase_ == Phase::kCompaction && approaching_) {
    if (phi_gap < 0.45 && sigma < P) {
      top.vz = phi_gap < 0.35 ? -2 * v_approach_ : -v_approach_;
      top.vx = 0;
      return;
    }
    approaching_ = false;
    top.vz = 0;
  }
  // Pressure servo: the plate is a rigid body of mass M under the constant load P A,
  //   M dvz/dt = (sigma_top - P) A,
  // integrated with the force of the last evaluation (symplectic Euler). Its time constant
  // sqrt(M H / (E A)) (E = kn/d_aw) is the "servo time" of the attributes.
  // Compaction uses the light plate of compaction_mass() (the shear's M ~ 1/rate crushed the
  // packing at small I); the shear servo's mass takes over, from rest, when the shear starts.
  const double M = phase_ == Phase::kCompaction ? compaction_mass() : plate_mass_;
  top.vz += sys_.dt * (sigma - P) * A / M;
  if (phase_ == Phase::kShear) {
    // Shear: a dashpot critical against the "soft" stiffness P A / H of a flowing packing,
    // c = 2 sqrt(P A M / H), damps the slow plate oscillation of collisional flows (high I); it
    // is weak (damping ratio 1/sqrt(kappa)) against the stiff mode of a jammed packing, and
    // biases <sigma_top> only by c <vz> / A = c Delta H / (A T), which vanishes in steady state.
    const double c = 2 * std::sqrt(P * A * M / H);
    top.vz /= 1 + sys_.dt * c / M;
  }
  if (phase_ == Phase::kCompaction && top.vz > 0) {
    // Compaction only: a one-sided dashpot (critical against the column stiffness K = E A / H)
    // removes the rebound energy of the plate; semi-implicit.
    const double c = 2 * std::sqrt(modulus_ * A / H * M);
    top.vz /= 1 + sys_.dt * c / M;
  }
  top.vz = std::clamp(top.vz, -v_max_, v_max_);
  top.vx = phase_ == Phase::kShear ? cfg_.rate * H * slip_factor_ : 0.0;
}

void ShearCell::update_slip_factor() {
  if (!cfg_.slip_compensation) return;  // plate at exactly rate H(t)
  // Slip compensation (docs/shear-sim.md): grains trapped between the teeth and slip at the
  // plates make the bulk shear rate differ from V/H. Every 0.01 of strain the bulk gradient
  // g = cov(z, vx)/var(z) over the grains in the measuring slab is measured and the plate speed
  // factor s (V = s rate H) is nudged towards rate/g: s <- s (rate/g)^0.02, s in [0.5, 3].
  // Its time constant is 0.5 strain, long against the decorrelation of g.
  const msr::Slab sl = slab();
  double n = 0, mz = 0, mv = 0, szz = 0, szv = 0;
  for (std::size_t i = 0; i < sys_.p.size(); ++i) {
    const double z = sys_.p.z[i];
    if (z < sl.z_lo || z >= sl.z_hi) continue;
    n += 1;
    const double dz = z - mz, dv = sys_.p.vx[i] - mv;
    mz += dz / n, mv += dv / n;
    szz += dz * (z - mz), szv += dz * (sys_.p.vx[i] - mv);
  }
  if (n < 3 || szz <= 0) return;
  const double g = szv / szz;
  if (!(g > 0)) return;
  slip_factor_ = std::clamp(slip_factor_ * std::pow(cfg_.rate / g, 0.02), 0.5, 3.0);
}

void ShearCell::output_row() {
  const auto& p = sys_.p;
  msr::ParticleView pv;
  pv.x = p.x, pv.y = p.y, pv.z = p.z, pv.vx = p.vx, pv.vy = p.vy, pv.vz = p.vz;
  pv.radius = p.radius, pv.mass = p.mass, pv.wx = p.wx, pv.wy = p.wy, pv.wz = p.wz;
  const msr::Slab s = slab();
  // The contacts piece by piece (System::contact_pieces), with their walls as wall_id.
  msr::ContactSums sums(pv, s, true);
  dem::ContactSet piece;
  sys_.contact_pieces(piece, dem::System::kContactPiece,
                      [&](const dem::ContactSet& cs) { sums.add(contact_view(cs, true)); });
  const msr::Observables o = msr::measure_all(sums, cfg_.rate, n_bins_);
  if (writer_.n_rows() == 0) {
    writer_.set_vx_profile_z(o.profile.z_centre, "bin centre height z (m) at the first output");
  }
  const double extra[] = {sigma_ema_,  sys_.walls[1].vz,     sys_.walls[1].vx, slip_factor_,
                          sys_.elastic_energy(), sys_.dissipated, sys_.wall_work};
  writer_.append(rw::make_row(sys_.time - t_shear0_, strain(), gap(), o, extra));
}

bool ShearCell::run(const RunHooks& hooks) {
  const double P = cfg_.pressure;
  const double v_quiet2 = std::pow(0.02 * std::sqrt(P / cfg_.density), 2);
  auto emit_last = [&] {
    if (hooks.on_row) hooks.on_row(writer_.state().rows.back());
  };
  while (phase_ != Phase::kDone) {
    if (hooks.stop_requested && hooks.stop_requested()) return false;
    if (hooks.checkpoint_due && hooks.write_checkpoint && hooks.checkpoint_due()) hooks.write_checkpoint();
    set_plate_velocity();
    sys_.step();
    if (phase_ == Phase::kCompaction) {
      if (hooks.progress && sys_.step_count % 4096 == 0)
        hooks.progress("compaction: t = " + num(sys_.time) + " s, gap " + num(gap()) +
                       " m, gap solid fraction " + num(solid_volume_ / (sys_.box.lx * sys_.box.ly * gap())) +
                       ", plate stress " + num(sigma_ema_) + " Pa");
      // End of compaction: the plate stress within 5% of the target on average, the plate and
      // the grains quiet (rms velocities below 2% of sqrt(P/rho)); or a time limit.
      if (!approaching_ && sys_.step_count % 64 == 0 && sys_.time >= 10 * compaction_tau()) {
        double m = 0, e = 0;
        for (std::size_t i = 0; i < sys_.p.size(); ++i) {
          m += sys_.p.mass[i];
          e += sys_.p.mass[i] * (sys_.p.vx[i] * sys_.p.vx[i] + sys_.p.vy[i] * sys_.p.vy[i] + sys_.p.vz[i] * sys_.p.vz[i]);
        }
        const double vz = sys_.walls[1].vz;
        const bool settled = std::abs(sigma_ema_ / P - 1) < 0.05 && e / m < v_quiet2 && vz * vz < v_quiet2;
        if (settled || sys_.time > compaction_limit_) {
          phase_ = Phase::kShear;
          t_shear0_ = sys_.time;
          shear_steps_ = 0;
          const msr::Slab s = slab();
          n_bins_ = std::clamp(static_cast<int>(std::lround((s.z_hi - s.z_lo) / d_aw_)), 4, 50);
          // Affine start: vx = rate (z - z_bottom mid-plane), between the two plate speeds.
          const double zb = sys_.walls[0].z_base + 0.5 * sys_.walls[0].h_max, H = gap();
          for (std::size_t i = 0; i < sys_.p.size(); ++i)
            sys_.p.vx[i] += cfg_.rate * std::clamp(sys_.p.z[i] - zb, 0.0, H);
          output_row();
          emit_last();
          if (hooks.progress)
            hooks.progress("compaction done at t = " + num(sys_.time) + " s (" +
                           std::to_string(sys_.step_count) + " steps), gap " + num(H) + " m" +
                           (settled ? "" : " (time limit reached before the packing settled)"));
        }
      }
      continue;
    }
    ++shear_steps_;
    const bool slip_due = shear_steps_ % slip_interval_ == 0;
    const bool row_due = shear_steps_ % steps_per_output_ == 0 || shear_steps_ == total_shear_steps_;
    if (slip_due || row_due) {
      const auto tm0 = std::chrono::steady_clock::now();
      if (slip_due) update_slip_factor();
      if (row_due) {
        output_row();
        emit_last();
      }
      measure_seconds_ += std::chrono::duration<double>(std::chrono::steady_clock::now() - tm0).count();
    }
    if (shear_steps_ >= total_shear_steps_) phase_ = Phase::kDone;
    if (hooks.progress && shear_steps_ % 4096 == 0) {
      hooks.progress("strain " + num(strain()) + " / " + num(cfg_.rate * sys_.dt * double(total_shear_steps_)));
    }
  }
  return true;
}

// ---- checkpoints ------------------------------------------------------------------------------

namespace {
constexpr char kMagic[9] = "PSHCKPT2";  // 2: Box::le_strain
}

void ShearCell::save(std::ostream& os) const {
  using dem::put, dem::put_vec, dem::put_str;
  write_checkpoint_header(os, kMagic);
  put_vec(os, cfg_.diameters);
  const double nums[] = {cfg_.density, cfg_.en, cfg_.kt_ratio, cfg_.mu, cfg_.kn, cfg_.kappa,
                         cfg_.dt_frac, cfg_.pressure, cfg_.rate, cfg_.lx, cfg_.ly, cfg_.tooth_length,
                         cfg_.tooth_height, cfg_.tooth_apex, cfg_.strain, cfg_.output_every,
                         cfg_.margin, cfg_.skin, cfg_.servo_tau, cfg_.phi_init, cfg_.eta, cfg_.dmin,
                         cfg_.dmax, cfg_.slip_compensation ? 1.0 : 0.0};
  for (double v : nums) put(os, v);
  put(os, cfg_.steps), put(os, cfg_.seed);
  put_str(os, cfg_.dist), put_str(os, cfg_.run_id), put_str(os, cfg_.command);
  sys_.save(os);
  put_str(os, rw::serialize(writer_.state()));
  put(os, phase_);
  const double d[] = {d_min_, d_max_, d_aw_, tc_min_, servo_tau_, v_max_, modulus_, plate_mass_,
                      compaction_limit_, sigma_ema_, t_shear0_, solid_volume_, v_approach_, slip_factor_, grains_mass_};
  for (double v : d) put(os, v);
  put(os, n_teeth_), put(os, n_bins_), put(os, approaching_);
  put(os, shear_steps_), put(os, steps_per_output_), put(os, total_shear_steps_), put(os, slip_interval_);
  os.write(kMagic, 8);
}

ShearCell ShearCell::restore(std::istream& is, bool any_version) {
  using dem::get, dem::get_vec, dem::get_str;
  read_checkpoint_header(is, kMagic, any_version, "shear-sim");
  ShearCell c;
  auto& g = c.cfg_;
  get_vec(is, g.diameters);
  double* nums[] = {&g.density, &g.en, &g.kt_ratio, &g.mu, &g.kn, &g.kappa, &g.dt_frac, &g.pressure,
                    &g.rate, &g.lx, &g.ly, &g.tooth_length, &g.tooth_height, &g.tooth_apex,
                    &g.strain, &g.output_every, &g.margin, &g.skin, &g.servo_tau, &g.phi_init,
                    &g.eta, &g.dmin, &g.dmax};
  for (double* v : nums) *v = get<double>(is);
  g.slip_compensation = get<double>(is) != 0;
  g.steps = get<std::int64_t>(is), g.seed = get<std::uint64_t>(is);
  g.dist = get_str(is), g.run_id = get_str(is), g.command = get_str(is);
  c.sys_.load(is);
  read_checkpoint_writer(is, c.writer_);
  c.phase_ = get<Phase>(is);
  double* d[] = {&c.d_min_, &c.d_max_, &c.d_aw_, &c.tc_min_, &c.servo_tau_, &c.v_max_, &c.modulus_,
                 &c.plate_mass_, &c.compaction_limit_, &c.sigma_ema_, &c.t_shear0_,
                 &c.solid_volume_, &c.v_approach_, &c.slip_factor_, &c.grains_mass_};
  for (double* v : d) *v = get<double>(is);
  c.n_teeth_ = get<int>(is), c.n_bins_ = get<int>(is), c.approaching_ = get<bool>(is);
  c.shear_steps_ = get<std::int64_t>(is), c.steps_per_output_ = get<std::int64_t>(is);
  c.total_shear_steps_ = get<std::int64_t>(is), c.slip_interval_ = get<std::int64_t>(is);
  read_checkpoint_footer(is, kMagic);
  return c;
}

// ---- input ------------------------------------------------------------------------------------

void read_diameters(const std::string& path, ShearCellConfig& cfg) {
  const io::Table t = io::read_tsv_file(path);
  cfg.diameters = t.numeric_column("d");
  for (std::size_t r = 0; r < cfg.diameters.size(); ++r) {
    const double d = cfg.diameters[r];
    if (!(std::isfinite(d) && d > 0))
      throw UsageError("--diameters: " + t.source + ":" + std::to_string(t.line_of_row[r]) +
                       ": column d: diameter must be > 0 m, got " + num(d));
  }
  // Provenance of gsd-gen: take --dist/--eta/--dmin/--dmax from its command line when present.
  const std::string cmd = t.meta_value("command");
  std::istringstream ss(cmd);
  std::vector<std::string> tok;
  for (std::string w; ss >> w;) tok.push_back(w);
  for (std::size_t k = 0; k + 1 < tok.size(); ++k) {
    double v;
    if (tok[k] == "--dist") cfg.dist = tok[k + 1];
    else if (tok[k] == "--eta" && io::parse_double(tok[k + 1], v)) cfg.eta = v;
    else if (tok[k] == "--dmin" && io::parse_double(tok[k + 1], v)) cfg.dmin = v;
    else if (tok[k] == "--dmax" && io::parse_double(tok[k + 1], v)) cfg.dmax = v;
    else if (tok[k] == "--diameter" && io::parse_double(tok[k + 1], v)) cfg.dmin = cfg.dmax = v;
  }
}

}  // namespace polyshear::scene

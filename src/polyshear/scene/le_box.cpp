#include "polyshear/scene/le_box.h"
#include "polyshear/scene/resume.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstring>
#include <numbers>

#include "polyshear/core/errors.h"
#include "polyshear/core/rng.h"
#include "polyshear/core/version.h"
#include "polyshear/dem/serialize.h"
#include "polyshear/gsd/stats.h"
#include "polyshear/scene/checkpoint_io.h"
#include "polyshear/scene/grain_sizes.h"
#include "polyshear/io/tsv.h"

namespace polyshear::scene {

namespace {

std::string num(double x) { return io::format_number(x); }

void require(bool ok, const std::string& msg) {
  if (!ok) throw UsageError(msg);
}

/// Cube side (m) holding the grains at solid fraction phi.
double side_at(const std::vector<double>& d, double phi) { return std::cbrt(solid_volume(d) / phi); }

}  // namespace

ShearCellConfig as_cell_config(const LeBoxConfig& c) {
  ShearCellConfig s;
  s.diameters = c.diameters;
  s.density = c.density, s.en = c.en, s.kt_ratio = c.kt_ratio, s.mu = c.mu, s.kn = c.kn;
  s.dt_frac = c.dt_frac, s.rate = c.rate, s.strain = c.strain, s.steps = c.steps;
  s.output_every = c.output_every, s.skin = c.skin, s.phi_init = c.phi_init;
  if (!c.diameters.empty() && std::isfinite(c.kn) && c.kn > 0) {
    s.pressure = c.kn / (1e3 * volume_weighted_diameter(c.diameters));
  }
  return s;
}

namespace {
/// The cell configuration at the box's own --pressure (for the bounds that need it).
ShearCellConfig at_pressure(const LeBoxConfig& c) {
  ShearCellConfig s = as_cell_config(c);
  s.pressure = c.pressure;
  return s;
}
}  // namespace

std::vector<std::string> warnings(const LeBoxConfig& c) {
  std::vector<std::string> w = collision_warnings(as_cell_config(c));
  if (!std::isnan(c.pressure) && !c.diameters.empty())  // constant sigma_zz only
    for (auto& s : pressure_warnings(at_pressure(c))) w.push_back(std::move(s));
  return w;
}

void validate(const LeBoxConfig& c) {
  require(std::isfinite(c.kn) && c.kn > 0, "--kn: required with --scene le, in (0, inf) N/m, got " + num(c.kn));
  require(std::isfinite(c.phi_init) && c.phi_init >= 0.01 && c.phi_init <= 0.35,
          "--phi-init: must be in [0.01, 0.35], got " + num(c.phi_init));
  require(std::isfinite(c.phi) && c.phi > c.phi_init && c.phi < 0.74,
          "--phi: required with --scene le, in (--phi-init = " + num(c.phi_init) + ", 0.74), got " + num(c.phi));
  if (!std::isnan(c.pressure))
    require(std::isfinite(c.pressure) && c.pressure > 0 && c.pressure <= 1e12,
            "--pressure: with --scene le optional (constant sigma_zz via the box height), in (0, 1e12] Pa, got " +
                num(c.pressure));
  require(c.compress_steps >= 1 && c.compress_steps <= 1000000000LL,
          "--compress-steps: must be in [1, 1e9], got " + std::to_string(c.compress_steps));
  require(c.compress_stages >= 0 && c.compress_stages <= 1000,
          "--compress-stages: must be in [0, 1000], got " + std::to_string(c.compress_stages));
  // The contact model, time step, skin, strain/steps and the collision-overlap bound exactly as
  // for the cell: a cell configuration with the same values and a nominal pressure at kappa = 1e3
  // (the cell's pressure only sets kappa; the collision bound depends on rate and kn alone).
  validate_model(as_cell_config(c));
  if (!std::isnan(c.pressure)) validate_at_pressure(at_pressure(c));  // constant sigma_zz only
  const auto [mn, mx] = std::minmax_element(c.diameters.begin(), c.diameters.end());
  const double skin = std::isnan(c.skin) ? 0.1 * *mn : c.skin;
  const double l = side_at(c.diameters, c.phi), lmin = 2 * (*mx + skin);
  require(l >= lmin, "--diameters, --phi: the cube side (sum V_p / phi)^(1/3) = " + num(l) +
                         " m is below 2 (d_max + skin) = " + num(lmin) + " m; use more grains");
}

double compression_side(double s, double l0, double l1, double phi, int stages) {
  if (s >= 1) return l1;
  if (stages <= 0) return l0 + (l1 - l0) * s;
  // Side at solid fraction f: l1 (phi / f)^(1/3); the placement's fraction from l0.
  const double phi0 = phi * std::pow(l1 / l0, 3.0);
  auto side = [&](double f) { return l1 * std::cbrt(phi / f); };
  const double f_fast = phi0 + kCompressFastShare * (phi - phi0);
  const double l_fast = side(f_fast);
  if (s < kCompressFastTime) return l0 + (l_fast - l0) * (s / kCompressFastTime);
  const double u = (s - kCompressFastTime) / (1 - kCompressFastTime) * stages;  // cycles done
  const int k = std::min(stages - 1, static_cast<int>(u));
  const double v = u - k;  // progress within cycle k: ramp on [0, 1/2), hold on [1/2, 1)
  const double la = side(f_fast + (phi - f_fast) * k / stages);
  const double lb = k + 1 == stages ? l1 : side(f_fast + (phi - f_fast) * (k + 1) / stages);
  return v < 0.5 ? la + (lb - la) * (2 * v) : lb;
}

// ---- observables ------------------------------------------------------------------------------

msr::Observables le_observables(const dem::System& sys, double rate, int n_bins) {
  const auto& p = sys.p;
  msr::ParticleView pv;
  pv.x = p.x, pv.y = p.y, pv.z = p.z, pv.vx = p.vx, pv.vy = p.vy, pv.vz = p.vz;
  pv.radius = p.radius, pv.mass = p.mass, pv.wx = p.wx, pv.wy = p.wy, pv.wz = p.wz;
  const msr::Slab s{0.0, sys.box.lz, sys.box.lx, sys.box.ly};
  // The contacts piece by piece (System::contact_pieces): the slab's sums and, whole periodic
  // box, every contact counting fully, the box's contact stress.
  const double V = s.volume();
  msr::ContactSums sums(pv, s, false);
  msr::Tensor3 sc{};
  double nc = 0;
  dem::ContactSet piece;
  sys.contact_pieces(piece, dem::System::kContactPiece, [&](const dem::ContactSet& cs) {
    sums.add(contact_view(cs, false));
    for (std::size_t k = 0; k < cs.size(); ++k) {
      if (!(cs.overlap[k] > 0)) continue;
      const double f[3] = {cs.fx[k], cs.fy[k], cs.fz[k]}, l[3] = {cs.lx[k], cs.ly[k], cs.lz[k]};
      for (int a = 0; a < 3; ++a)
        for (int b = 0; b < 3; ++b) sc[a][b] -= f[a] * l[b] / V;
      nc += 1;
    }
  });
  msr::Observables o = msr::measure_all(sums, rate, n_bins);
  // Whole periodic box: every grain is inside.
  double vs = 0;
  for (std::size_t i = 0; i < p.size(); ++i) vs += 4.0 / 3.0 * std::numbers::pi * std::pow(p.radius[i], 3);
  o.phi_s = vs / V;
  o.sigma_contact = sc;
  o.n_contacts_slab = nc;
  o.tau = -sc[0][2];
  o.sigma_n = sc[2][2];
  o.mu_eff = o.tau / o.sigma_n;
  // Fluctuations relative to the affine profile vx = rate z (LAMMPS's temp/deform).
  msr::Tensor3 sk{};
  double tg = 0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    const double dv[3] = {p.vx[i] - rate * p.z[i], p.vy[i], p.vz[i]};
    tg += dv[0] * dv[0] + dv[1] * dv[1] + dv[2] * dv[2];
    for (int a = 0; a < 3; ++a)
      for (int b = 0; b < 3; ++b) sk[a][b] += p.mass[i] * dv[a] * dv[b] / V;
  }
  o.sigma_kinetic = sk;
  o.T_g = p.size() > 0 ? tg / double(p.size()) : 0.0;
  return o;
}

// ---- the scene --------------------------------------------------------------------------------

LeBox::LeBox(LeBoxConfig cfg) : cfg_(std::move(cfg)) {
  validate(cfg_);
  build();
  place_grains();
  sys_.initialise();
  std::vector<std::string> extra{"le_offset",       "sigma_zz_total", "mu_total", "inertial_number",
                                 "elastic_energy", "energy_dissipated"};
  writer_ = rw::RunWriter(rw::standard_series_names(extra));
  writer_.set_series_unit("le_offset", "m");
  writer_.set_series_unit("sigma_zz_total", "Pa");
  writer_.set_series_unit("mu_total", "1");
  writer_.set_series_unit("inertial_number", "1");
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
      {"kt_ratio", p.kt_ratio}, {"density", cfg_.density},
      // Constant volume: no imposed pressure (NaN); sigma_n is measured.
      {"pressure", cfg_.pressure}, {"rate", cfg_.rate}, {"kn", p.kn}, {"kappa", std::nan("")},
      {"dt", sys_.dt}, {"n_particles", double(cfg_.diameters.size())}, {"seed", double(cfg_.seed)},
      {"d_mean", st.d_mean}, {"d_aw", st.d_aw}, {"S_v", st.S_v}, {"delta_v", st.delta_v},
      {"I_GVD", st.I_GVD}, {"lx", l1_}, {"ly", l1_},
      // extras
      {"lz", l1_}, {"phi", cfg_.phi}, {"phi_init", cfg_.phi_init}, {"dt_frac", cfg_.dt_frac},
      {"contact_time_min", tc_min_}, {"skin", sys_.skin}, {"output_every", cfg_.output_every},
      {"compression_steps", double(compress_steps_)}, {"compression_drag_rate", drag_rate_}};
  for (const auto& [k, v] : nums) w.set_attribute(k, v);
  // Only a staged compression names its stages (default runs keep their attributes).
  if (cfg_.compress_stages > 0) w.set_attribute("compression_stages", double(cfg_.compress_stages));
  w.set_attribute("scene", "le");
  w.set_attribute("measuring_region",
                  "whole triply periodic Lees-Edwards box (constant volume); height = lz; sigma_n = "
                  "sigma_zz of the box, tau = -sigma_xz; kinetic stress and T_g relative to the "
                  "affine profile vx = rate z");
  w.set_attribute("units", "SI (m, kg, s, N, Pa)");
  w.set_diameters(cfg_.diameters);
}

void LeBox::build() {
  const auto& d = cfg_.diameters;
  const auto [mn, mx] = std::minmax_element(d.begin(), d.end());
  d_min_ = *mn, d_max_ = *mx;
  d_aw_ = volume_weighted_diameter(d);
  sys_.params = dem::ContactParams{cfg_.kn, cfg_.en, cfg_.kt_ratio, cfg_.mu};
  const double m_min = cfg_.density * volume_of(d_min_);
  tc_min_ = dem::contact_time(cfg_.kn, 0.5 * m_min, cfg_.en);
  sys_.dt = cfg_.dt_frac * tc_min_;
  sys_.skin = std::isnan(cfg_.skin) ? 0.1 * d_min_ : cfg_.skin;
  l0_ = side_at(d, cfg_.phi_init);
  l1_ = side_at(d, cfg_.phi);
  sys_.box = dem::Box{l0_, l0_, l0_, true};
  // LAMMPS's fix viscous gamma = m/(20 t_c): the velocity decays at the rate 1/(20 t_c).
  drag_rate_ = 1.0 / (20 * tc_min_);
  compress_steps_ = cfg_.compress_steps;
  set_schedule();
  n_bins_ = std::clamp(static_cast<int>(std::lround(l1_ / d_aw_)), 4, 50);
}

void LeBox::set_schedule() {
  const double dgamma = cfg_.rate * sys_.dt;
  steps_per_output_ = std::max<std::int64_t>(1, std::llround(cfg_.output_every / dgamma));
  total_shear_steps_ = cfg_.steps >= 0 ? cfg_.steps : strain_steps(cfg_.strain, dgamma);
}

void LeBox::extend_strain(double strain) {
  if (strain == cfg_.strain) return;
  total_shear_steps_ = extended_total_steps(cfg_, strain, cfg_.rate * sys_.dt, phase_ != Phase::kCompaction,
                                            this->strain(), shear_steps_, [](const LeBoxConfig& c) { validate(c); });
  cfg_.strain = strain;
  if (phase_ == Phase::kDone) phase_ = Phase::kShear;
  note_resume_change(writer_, "--strain " + num(strain));
}

void LeBox::set_dt_frac(double dt_frac) {
  if (dt_frac == cfg_.dt_frac) return;
  check_dt_change(phase_ == Phase::kShear && shear_steps_ == 0, phase_ == Phase::kCompaction, this->strain());
  LeBoxConfig c = cfg_;
  c.dt_frac = dt_frac;
  validate(c);  // the stability bounds of the new step
  cfg_.dt_frac = dt_frac;
  sys_.dt = dt_frac * tc_min_;
  set_schedule();
  writer_.set_attribute("dt", sys_.dt);
  writer_.set_attribute("dt_frac", dt_frac);
  note_resume_change(writer_, "--dt-frac " + num(dt_frac));
}

void LeBox::place_grains() {
  // Random sequential addition, largest first, into the periodic cube of side l0 (a grid of
  // cells of width >= d_max; every grain is registered in the cell of its centre).
  std::vector<std::size_t> order(cfg_.diameters.size());
  for (std::size_t k = 0; k < order.size(); ++k) order[k] = k;
  std::stable_sort(order.begin(), order.end(),
                   [&](std::size_t a, std::size_t b) { return cfg_.diameters[a] > cfg_.diameters[b]; });
  const double L = l0_;
  const int nc = std::max(1, static_cast<int>(L / d_max_));
  const double w = L / nc;
  std::vector<std::vector<int>> cells(static_cast<std::size_t>(nc) * nc * nc);
  auto cell = [&](int ix, int iy, int iz) {
    ix = ((ix % nc) + nc) % nc, iy = ((iy % nc) + nc) % nc, iz = ((iz % nc) + nc) % nc;
    return (static_cast<std::size_t>(iz) * nc + iy) * nc + ix;
  };
  std::vector<double> px(order.size()), py(order.size()), pz(order.size());
  const int reach = nc >= 3 ? 1 : 0;  // nc < 3: one cell holds everything
  Rng rng(cfg_.seed);
  for (std::size_t q = 0; q < order.size(); ++q) {
    const double r = 0.5 * cfg_.diameters[order[q]];
    bool placed = false;
    for (int attempt = 0; attempt < 200000 && !placed; ++attempt) {
      const double x = rng.uniform() * L, y = rng.uniform() * L, z = rng.uniform() * L;
      const int cx = std::min(nc - 1, int(x / w)), cy = std::min(nc - 1, int(y / w)), cz = std::min(nc - 1, int(z / w));
      bool ok = true;
      for (int a = -reach; a <= reach && ok; ++a)
        for (int b = -reach; b <= reach && ok; ++b)
          for (int c = -reach; c <= reach && ok; ++c)
            for (int o : cells[cell(cx + a, cy + b, cz + c)]) {
              double dx = px[std::size_t(o)] - x, dy = py[std::size_t(o)] - y, dz = pz[std::size_t(o)] - z;
              sys_.box.minimum_image(dx, dy, dz);
              const double s = r + 0.5 * cfg_.diameters[order[std::size_t(o)]];
              if (dx * dx + dy * dy + dz * dz < s * s) {
                ok = false;
                break;
              }
            }
      if (!ok) continue;
      px[q] = x, py[q] = y, pz[q] = z;
      cells[cell(cx, cy, cz)].push_back(int(q));
      placed = true;
    }
    if (!placed)
      throw RuntimeFailure("could not place grain " + std::to_string(order[q]) + " without overlap at --phi-init " +
                           num(cfg_.phi_init) + "; lower --phi-init");
  }
  std::vector<double> X(order.size()), Y(order.size()), Z(order.size());
  for (std::size_t q = 0; q < order.size(); ++q) X[order[q]] = px[q], Y[order[q]] = py[q], Z[order[q]] = pz[q];
  sys_.p = dem::Particles{};
  for (std::size_t k = 0; k < order.size(); ++k) sys_.p.add(X[k], Y[k], Z[k], 0.5 * cfg_.diameters[k], cfg_.density);
}

double LeBox::strain() const {
  return phase_ == Phase::kCompaction ? 0.0 : cfg_.rate * sys_.dt * static_cast<double>(shear_steps_);
}

void LeBox::compress_step() {
  // Affine isotropic compression (LAMMPS fix deform ... final, remap x): the side goes linearly
  // from l0 to l1 over compress_steps_ steps; the image displacement counts as travel for the
  // Verlet list (each image vector k L changes by at most sqrt(3) |dL|).
  const double s = double(sys_.step_count + 1) / double(compress_steps_);
  const double L = sys_.step_count + 1 >= compress_steps_ ? l1_ : compression_side(s, l0_, l1_, cfg_.phi, cfg_.compress_stages);
  const double f = L / sys_.box.lx;
  auto& p = sys_.p;
  for (std::size_t i = 0; i < p.size(); ++i) {
    p.x[i] *= f, p.y[i] *= f, p.z[i] *= f;
    p.x[i] = std::min(p.x[i], std::nextafter(L, 0.0));
    p.y[i] = std::min(p.y[i], std::nextafter(L, 0.0));
    p.z[i] = std::min(p.z[i], std::nextafter(L, 0.0));
  }
  sys_.box.image_travel += std::sqrt(3.0) * std::abs(L - sys_.box.lx);
  sys_.box.lx = sys_.box.ly = sys_.box.lz = L;
  sys_.step();
  // Drag F = -m v drag_rate, semi-implicit.
  const double a = 1.0 / (1.0 + sys_.dt * drag_rate_);
  for (std::size_t i = 0; i < p.size(); ++i) p.vx[i] *= a, p.vy[i] *= a, p.vz[i] *= a;
}

void LeBox::start_shear() {
  // The drag is removed, the affine profile added (vx += rate z, z in [0, L)) and the
  // Lees-Edwards images switched on (offset 0: the pair list stays valid).
  auto& b = sys_.box;
  b.lx = b.ly = b.lz = l1_;
  b.lees_edwards = true;
  b.le_offset = 0;
  b.le_velocity = cfg_.rate * l1_;
  for (std::size_t i = 0; i < sys_.p.size(); ++i) sys_.p.vx[i] += cfg_.rate * sys_.p.z[i];
  phase_ = Phase::kShear;
  t_shear0_ = sys_.time;
  shear_steps_ = 0;
}

void LeBox::control_pressure() {
  // sigma_zz of the box (contact + kinetic relative to the affine profile), then a first-order
  // relaxation of lz towards the target (relative step capped at 1e-3).
  const auto& p = sys_.p;
  const double V = sys_.box.lx * sys_.box.ly * sys_.box.lz;
  double s = 0;
  dem::ContactSet piece;
  sys_.contact_pieces(piece, dem::System::kContactPiece, [&](const dem::ContactSet& cs) {
    for (std::size_t k = 0; k < cs.size(); ++k) s -= cs.fz[k] * cs.lz[k];
  });
  for (std::size_t i = 0; i < p.size(); ++i) s += p.mass[i] * p.vz[i] * p.vz[i];
  s /= V;
  const double tau_p = kBarostatStrain / cfg_.rate;
  const double e = std::clamp(10 * sys_.dt / tau_p * (s - cfg_.pressure) / cfg_.pressure, -1e-3, 1e-3);
  const double f = 1 + e, lz = sys_.box.lz * f;
  for (std::size_t i = 0; i < p.size(); ++i) sys_.p.z[i] = std::min(p.z[i] * f, std::nextafter(lz, 0.0));
  // The images move by |dlz| in z and, relative to the affine flow of le_strain, by le_strain dlz
  // in x (Box::le_strain).
  sys_.box.image_travel += (1 + std::abs(sys_.box.le_strain)) * std::abs(lz - sys_.box.lz);
  sys_.box.lz = lz;
  sys_.box.le_velocity = cfg_.rate * lz;
}

void LeBox::output_row() {
  const msr::Observables o = le_observables(sys_, cfg_.rate, n_bins_);
  if (writer_.n_rows() == 0) writer_.set_vx_profile_z(o.profile.z_centre, "bin centre height z (m) in [0, lz)");
  const double szz = o.sigma_n + o.sigma_kinetic[2][2];
  const double mu_tot = (o.tau - o.sigma_kinetic[0][2]) / szz;
  const double inertial = szz > 0 ? cfg_.rate * d_aw_ * std::sqrt(cfg_.density / szz) : std::nan("");
  const double extra[] = {sys_.box.le_offset, szz, mu_tot, inertial, sys_.elastic_energy(), sys_.dissipated};
  writer_.append(rw::make_row(sys_.time - t_shear0_, strain(), sys_.box.lz, o, extra));
}

bool LeBox::run(const RunHooks& hooks) {
  auto emit_last = [&] {
    if (hooks.on_row) hooks.on_row(writer_.state().rows.back());
  };
  while (phase_ != Phase::kDone) {
    if (hooks.stop_requested && hooks.stop_requested()) return false;
    if (hooks.checkpoint_due && hooks.write_checkpoint && hooks.checkpoint_due()) hooks.write_checkpoint();
    if (phase_ == Phase::kCompaction) {
      compress_step();
      if (hooks.progress && sys_.step_count % 4096 == 0)
        hooks.progress("compression: step " + std::to_string(sys_.step_count) + " / " +
                       std::to_string(compress_steps_) + ", side " + num(sys_.box.lx) + " m");
      if (sys_.step_count >= compress_steps_) {
        start_shear();
        output_row();
        emit_last();
        if (hooks.progress)
          hooks.progress("compaction done at t = " + num(sys_.time) + " s (" + std::to_string(sys_.step_count) +
                         " steps), side " + num(l1_) + " m, phi " + num(cfg_.phi));
      }
      continue;
    }
    // The steps up to the next event (barostat, output row, progress line, end) in one run(),
    // which fuses each step's second half kick with the next one's drift (the same bits as
    // single steps; the stop and checkpoint hooks are then asked every run, at most 64 steps).
    std::int64_t m = std::min<std::int64_t>({64, total_shear_steps_ - shear_steps_,
                                             steps_per_output_ - shear_steps_ % steps_per_output_,
                                             4096 - shear_steps_ % 4096});
    if (!std::isnan(cfg_.pressure)) m = std::min<std::int64_t>(m, 10 - shear_steps_ % 10);
    m = std::max<std::int64_t>(m, 1);
    sys_.run(m);
    shear_steps_ += m;
    if (!std::isnan(cfg_.pressure) && shear_steps_ % 10 == 0) control_pressure();
    if (shear_steps_ % steps_per_output_ == 0 || shear_steps_ == total_shear_steps_) {
      const auto tm0 = std::chrono::steady_clock::now();
      output_row();
      emit_last();
      measure_seconds_ += std::chrono::duration<double>(std::chrono::steady_clock::now() - tm0).count();
    }
    if (shear_steps_ >= total_shear_steps_) phase_ = Phase::kDone;
    if (hooks.progress && shear_steps_ % 4096 == 0)
      hooks.progress("strain " + num(strain()) + " / " + num(cfg_.rate * sys_.dt * double(total_shear_steps_)));
  }
  return true;
}

// ---- checkpoints ------------------------------------------------------------------------------

namespace {
constexpr char kMagic[9] = "PSHLECK2";  // 2: Box::le_strain
}

bool LeBox::is_checkpoint(std::istream& is) {
  char m[8];
  is.read(m, 8);
  const bool ok = is && std::memcmp(m, kMagic, 7) == 0;  // (any layout: restore names a wrong one)
  is.clear();
  is.seekg(0);
  return ok;
}

void LeBox::save(std::ostream& os) const {
  using dem::put, dem::put_vec, dem::put_str;
  write_checkpoint_header(os, kMagic);
  put_vec(os, cfg_.diameters);
  const double nums[] = {cfg_.density, cfg_.en,     cfg_.kt_ratio, cfg_.mu,       cfg_.kn,
                         cfg_.dt_frac, cfg_.phi,    cfg_.rate,     cfg_.strain,   cfg_.output_every,
                         cfg_.skin,    cfg_.phi_init, cfg_.eta,    cfg_.dmin,     cfg_.dmax, cfg_.pressure};
  for (double v : nums) put(os, v);
  put(os, cfg_.steps), put(os, cfg_.seed);
  put_str(os, cfg_.dist), put_str(os, cfg_.run_id), put_str(os, cfg_.command);
  sys_.save(os);
  put_str(os, rw::serialize(writer_.state()));
  put(os, phase_);
  const double d[] = {d_min_, d_max_, d_aw_, tc_min_, l0_, l1_, drag_rate_, t_shear0_};
  for (double v : d) put(os, v);
  put(os, n_bins_);
  put(os, compress_steps_), put(os, shear_steps_), put(os, steps_per_output_), put(os, total_shear_steps_);
  os.write(kMagic, 8);
}

LeBox LeBox::restore(std::istream& is, bool any_version) {
  using dem::get, dem::get_vec, dem::get_str;
  read_checkpoint_header(is, kMagic, any_version, "Lees-Edwards");
  LeBox c;
  auto& g = c.cfg_;
  get_vec(is, g.diameters);
  double* nums[] = {&g.density, &g.en,   &g.kt_ratio, &g.mu,   &g.kn,   &g.dt_frac, &g.phi, &g.rate,
                    &g.strain,  &g.output_every, &g.skin, &g.phi_init, &g.eta, &g.dmin, &g.dmax, &g.pressure};
  for (double* v : nums) *v = get<double>(is);
  g.steps = get<std::int64_t>(is), g.seed = get<std::uint64_t>(is);
  g.dist = get_str(is), g.run_id = get_str(is), g.command = get_str(is);
  c.sys_.load(is);
  read_checkpoint_writer(is, c.writer_);
  c.phase_ = get<Phase>(is);
  double* d[] = {&c.d_min_, &c.d_max_, &c.d_aw_, &c.tc_min_, &c.l0_, &c.l1_, &c.drag_rate_, &c.t_shear0_};
  for (double* v : d) *v = get<double>(is);
  c.n_bins_ = get<int>(is);
  c.compress_steps_ = g.compress_steps = get<std::int64_t>(is);
  // The staged schedule is kept as a run attribute (the checkpoint layout is unchanged).
  for (const auto& a : c.writer_.state().attributes)
    if (a.name == "compression_stages" && !a.is_string) g.compress_stages = static_cast<int>(a.number);
  c.shear_steps_ = get<std::int64_t>(is);
  c.steps_per_output_ = get<std::int64_t>(is), c.total_shear_steps_ = get<std::int64_t>(is);
  read_checkpoint_footer(is, kMagic);
  return c;
}

}  // namespace polyshear::scene

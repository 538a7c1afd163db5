// Bulk-slab observables of a sheared packing; formulas and conventions in docs/measurements.md.
#include "polyshear/measure/measure.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <numbers>
#include <stdexcept>
#include <string>

namespace polyshear::measure {

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kPi = std::numbers::pi;

bool in_slab(double z, const Slab& s) { return z >= s.z_lo && z < s.z_hi; }

// Entries with overlap <= 0 (e.g. neighbour pairs not touching) are not contacts.
bool active(const ContactView& c, std::size_t k) { return c.overlap[k] > 0; }

double sphere_volume(double r) { return 4.0 / 3.0 * kPi * r * r * r; }

auto need(bool ok, const std::string& what) {
  if (!ok) throw std::invalid_argument("measure_all: " + what);
}

void check_particles(const ParticleView& p, const Slab& s) {
  const std::size_t n = p.size();
  need(p.y.size() == n && p.z.size() == n && p.vx.size() == n && p.vy.size() == n &&
           p.vz.size() == n && p.radius.size() == n && p.mass.size() == n,
       "particle views must all have length N = " + std::to_string(n));
  const bool no_omega = p.wx.empty() && p.wy.empty() && p.wz.empty();
  need(no_omega || (p.wx.size() == n && p.wy.size() == n && p.wz.size() == n),
       "omega views must be empty or all of length N");
  need(p.inertia.empty() || p.inertia.size() == n, "inertia must be empty or of length N");
  need(std::isfinite(s.z_lo) && std::isfinite(s.z_hi) && s.z_hi > s.z_lo,
       "slab needs finite z_lo < z_hi");
  need(s.lx > 0 && s.ly > 0, "slab needs lx > 0 and ly > 0");
}

// The contacts of one piece, numbered from `first` in the messages.
void check_contacts(std::size_t n, const ContactView& c, bool walls, std::size_t first) {
  const std::size_t m = c.size();
  need(c.j.size() == m && c.fx.size() == m && c.fy.size() == m && c.fz.size() == m &&
           c.lx.size() == m && c.ly.size() == m && c.lz.size() == m && c.overlap.size() == m,
       "contact views must all have length C = " + std::to_string(m));
  need(walls ? c.wall_id.size() == m : (c.wall_id.empty() || c.wall_id.size() == m),
       walls ? "wall_id must be of length C" : "wall_id must be empty or of length C");
  // (The messages are made only for a failing contact: made for every contact, they were most of
  // an output row's measurement, ~1 ms per row at 13000 contacts; seventeenth session.)
  for (std::size_t k = 0; k < m; ++k) {
    if (!(c.i[k] >= 0 && static_cast<std::size_t>(c.i[k]) < n))
      need(false, "contact " + std::to_string(first + k) + ": i out of range [0, N)");
    if (!(c.j[k] >= -1 && (c.j[k] < 0 || static_cast<std::size_t>(c.j[k]) < n)))
      need(false, "contact " + std::to_string(first + k) + ": j out of range [-1, N)");
  }
}

// One wall contact's force on the plates (wall_loads, ContactSums).
void add_wall_term(const ContactView& c, std::size_t k, std::array<double, 3>& bottom,
                   std::array<double, 3>& top) {
  auto* F = c.wall_id[k] == 0 ? &bottom : c.wall_id[k] == 1 ? &top : nullptr;
  if (!F) return;
  (*F)[0] -= c.fx[k];
  (*F)[1] -= c.fy[k];
  (*F)[2] -= c.fz[k];
}

WallLoads finish_wall_loads(const std::array<double, 3>& bottom, const std::array<double, 3>& top,
                            double lx, double ly) {
  WallLoads w;
  w.force_bottom = bottom, w.force_top = top;
  const double A = lx * ly;
  w.sigma_n_bottom = -w.force_bottom[2] / A;
  w.sigma_n_top = w.force_top[2] / A;
  w.tau_bottom = w.force_bottom[0] / A;
  w.tau_top = -w.force_top[0] / A;
  return w;
}

}  // namespace

// ---- geometry ---------------------------------------------------------------------------------

double sphere_slab_volume(double zc, double r, double z_lo, double z_hi) {
  if (!(z_hi > z_lo) || r <= 0) return 0.0;
  const double a = std::clamp(z_lo - zc, -r, r);
  const double b = std::clamp(z_hi - zc, -r, r);
  // Volume of the sphere between the planes z - zc = a and z - zc = b: the integral of the
  // disc area pi (r^2 - t^2) over t (difference of two spherical caps).
  auto F = [r](double t) { return kPi * (r * r * t - t * t * t / 3.0); };
  return F(b) - F(a);
}

double segment_fraction_in_slab(double z0, double dz, double z_lo, double z_hi) {
  if (dz == 0.0) return (z0 >= z_lo && z0 < z_hi) ? 1.0 : 0.0;
  const double a = std::min(z0, z0 + dz), b = std::max(z0, z0 + dz);
  const double inside = std::min(b, z_hi) - std::max(a, z_lo);
  if (inside <= 0) return 0.0;
  return std::min(1.0, inside / (b - a));
}

double solid_fraction(const ParticleView& p, const Slab& s) {
  double v = 0;
  for (std::size_t k = 0; k < p.size(); ++k)
    v += sphere_slab_volume(p.z[k], p.radius[k], s.z_lo, s.z_hi);
  return v / s.volume();
}

// ---- stress -----------------------------------------------------------------------------------

Tensor3 contact_stress(const ParticleView& p, const ContactView& c, const Slab& s,
                       double* weight_sum) {
  ContactSums sums(p, s, false);
  sums.add(c);
  if (weight_sum) *weight_sum = sums.weight_sum();
  return sums.stress();
}

// ---- velocity profile and fluctuations -------------------------------------------------------

int VelocityProfile::bin_of(double z) const {
  const int n = static_cast<int>(z_centre.size());
  if (n == 0 || !(z >= z_lo) || !(z < z_hi)) return -1;
  const int b = static_cast<int>((z - z_lo) / bin_width);
  return std::clamp(b, 0, n - 1);
}

VelocityProfile velocity_profile(const ParticleView& p, const Slab& s, int n_bins) {
  VelocityProfile pr;
  const auto n = static_cast<std::size_t>(std::max(n_bins, 1));
  pr.z_lo = s.z_lo;
  pr.z_hi = s.z_hi;
  pr.bin_width = (s.z_hi - s.z_lo) / static_cast<double>(n);
  pr.z_centre.resize(n);
  for (std::size_t b = 0; b < n; ++b)
    pr.z_centre[b] = s.z_lo + (static_cast<double>(b) + 0.5) * pr.bin_width;
  pr.count.assign(n, 0.0);
  pr.z_mean.assign(n, 0.0);
  pr.vx.assign(n, 0.0);
  pr.vy.assign(n, 0.0);
  pr.vz.assign(n, 0.0);
  for (std::size_t k = 0; k < p.size(); ++k) {
    if (!in_slab(p.z[k], s)) continue;
    const int b = pr.bin_of(p.z[k]);
    if (b < 0) continue;
    const auto u = static_cast<std::size_t>(b);
    pr.count[u] += 1;
    pr.z_mean[u] += p.z[k];
    pr.vx[u] += p.vx[k];
    pr.vy[u] += p.vy[k];
    pr.vz[u] += p.vz[k];
  }
  // Count-weighted least squares of vx against the mean height of each bin.
  double W = 0, Sz = 0, Sv = 0;
  for (std::size_t b = 0; b < n; ++b) {
    if (pr.count[b] == 0) {
      pr.z_mean[b] = pr.vx[b] = pr.vy[b] = pr.vz[b] = kNaN;
      continue;
    }
    const double c = pr.count[b];
    pr.z_mean[b] /= c;
    pr.vx[b] /= c;
    pr.vy[b] /= c;
    pr.vz[b] /= c;
    W += c;
    Sz += c * pr.z_mean[b];
    Sv += c * pr.vx[b];
  }
  pr.slope = pr.intercept = pr.r2 = kNaN;
  if (W > 0) {
    const double zm = Sz / W, vm = Sv / W;
    double Szz = 0, Szv = 0, Svv = 0;
    for (std::size_t b = 0; b < n; ++b) {
      if (pr.count[b] == 0) continue;
      const double dz = pr.z_mean[b] - zm, dv = pr.vx[b] - vm;
      Szz += pr.count[b] * dz * dz;
      Szv += pr.count[b] * dz * dv;
      Svv += pr.count[b] * dv * dv;
    }
    if (Szz > 0) {
      pr.slope = Szv / Szz;
      pr.intercept = vm - pr.slope * zm;
      double ssr = 0;
      for (std::size_t b = 0; b < n; ++b) {
        if (pr.count[b] == 0) continue;
        const double r = pr.vx[b] - (pr.intercept + pr.slope * pr.z_mean[b]);
        ssr += pr.count[b] * r * r;
      }
      if (Svv > 0) pr.r2 = 1.0 - ssr / Svv;
    }
  }
  return pr;
}

std::array<double, 3> fluctuation(const ParticleView& p, const VelocityProfile& prof,
                                  double gradient, std::size_t k) {
  const int b = prof.bin_of(p.z[k]);
  if (b < 0) return {kNaN, kNaN, kNaN};
  const auto u = static_cast<std::size_t>(b);
  return {p.vx[k] - prof.vx[u] - gradient * (p.z[k] - prof.z_mean[u]), p.vy[k] - prof.vy[u],
          p.vz[k] - prof.vz[u]};
}

Fluctuations velocity_fluctuations(const ParticleView& p, const Slab& s,
                                   const VelocityProfile& prof, double gradient) {
  Fluctuations out;
  double sum = 0;
  std::size_t n = 0;
  for (std::size_t k = 0; k < p.size(); ++k) {
    if (!in_slab(p.z[k], s)) continue;
    const auto dv = fluctuation(p, prof, gradient, k);
    if (!std::isfinite(dv[0])) continue;
    sum += dv[0] * dv[0] + dv[1] * dv[1] + dv[2] * dv[2];
    for (int a = 0; a < 3; ++a)
      for (int b = 0; b < 3; ++b) out.sigma_kinetic[a][b] += p.mass[k] * dv[a] * dv[b];
    ++n;
  }
  out.T_g = n > 0 ? sum / static_cast<double>(n) : kNaN;
  const double V = s.volume();
  for (auto& row : out.sigma_kinetic)
    for (double& x : row) x /= V;
  return out;
}

// ---- contacts, energies, walls ----------------------------------------------------------------

ContactStats contact_statistics(const ParticleView& p, const ContactView& c, const Slab& s) {
  ContactSums sums(p, s, false);
  sums.add(c);
  return sums.statistics();
}

double kinetic_energy(const ParticleView& p, double* rot) {
  double trans = 0, r = 0;
  const bool omega = !p.wx.empty();
  for (std::size_t k = 0; k < p.size(); ++k) {
    trans += 0.5 * p.mass[k] * (p.vx[k] * p.vx[k] + p.vy[k] * p.vy[k] + p.vz[k] * p.vz[k]);
    if (omega) {
      const double I =
          p.inertia.empty() ? 0.4 * p.mass[k] * p.radius[k] * p.radius[k] : p.inertia[k];
      r += 0.5 * I * (p.wx[k] * p.wx[k] + p.wy[k] * p.wy[k] + p.wz[k] * p.wz[k]);
    }
  }
  if (rot) *rot = r;
  return trans + r;
}

double max_relative_overlap(const ParticleView& p, const ContactView& c) {
  // (Any slab: the overlaps do not depend on it.)
  const Slab s{0.0, 1.0, 1.0, 1.0};
  ContactSums sums(p, s, false);
  sums.add(c);
  return sums.max_overlap();
}

WallLoads wall_loads(const ContactView& c, double lx, double ly) {
  std::array<double, 3> bottom{}, top{};
  for (std::size_t k = 0; k < c.size() && k < c.wall_id.size(); ++k)
    if (active(c, k)) add_wall_term(c, k, bottom, top);
  return finish_wall_loads(bottom, top, lx, ly);
}

// ---- contact sums -----------------------------------------------------------------------------

ContactSums::ContactSums(const ParticleView& p, const Slab& s, bool walls) : p_(p), s_(s), walls_(walls) {
  check_particles(p, s);  // (add() indexes the particles' radii and heights)
  nc_.assign(p.size(), 0);
}

void ContactSums::add(const ContactView& c) {
  check_contacts(p_.size(), c, walls_, seen_);
  for (std::size_t k = 0; k < c.size(); ++k) {
    const auto i = static_cast<std::size_t>(c.i[k]);
    double d = 2.0 * p_.radius[i];
    if (c.j[k] >= 0) d = std::min(d, 2.0 * p_.radius[static_cast<std::size_t>(c.j[k])]);
    max_overlap_ = std::max(max_overlap_, c.overlap[k] / d);
    if (!active(c, k)) continue;
    ++nc_[i];
    if (c.j[k] >= 0) ++nc_[static_cast<std::size_t>(c.j[k])];
    if (walls_) add_wall_term(c, k, force_bottom_, force_top_);
    const double w = segment_fraction_in_slab(p_.z[i], c.lz[k], s_.z_lo, s_.z_hi);
    if (w == 0.0) continue;
    wsum_ += w;
    const double f[3] = {c.fx[k], c.fy[k], c.fz[k]};
    const double l[3] = {c.lx[k], c.ly[k], c.lz[k]};
    for (int a = 0; a < 3; ++a)
      for (int b = 0; b < 3; ++b) t_[a][b] -= w * f[a] * l[b];
  }
  seen_ += c.size();
}

Tensor3 ContactSums::stress() const {
  Tensor3 t = t_;
  const double V = s_.volume();
  for (auto& row : t)
    for (double& x : row) x /= V;
  return t;
}

WallLoads ContactSums::walls() const {
  if (walls_) return finish_wall_loads(force_bottom_, force_top_, s_.lx, s_.ly);
  WallLoads w;
  w.force_bottom = w.force_top = {kNaN, kNaN, kNaN};
  w.sigma_n_bottom = w.sigma_n_top = w.tau_bottom = w.tau_top = kNaN;
  return w;
}

ContactStats ContactSums::statistics() const {
  const ParticleView& p = p_;
  const Slab& s = s_;
  const std::vector<int>& nc = nc_;
  ContactStats st;
  double sum_nc = 0, sum_dnc = 0, vol = 0, vol01 = 0, sum_nc2 = 0, n2 = 0;
  int max_nc = 0;
  for (std::size_t k = 0; k < p.size(); ++k)
    if (in_slab(p.z[k], s)) max_nc = std::max(max_nc, nc[k]);
  st.histogram.assign(static_cast<std::size_t>(max_nc) + 1, 0.0);
  for (std::size_t k = 0; k < p.size(); ++k) {
    if (!in_slab(p.z[k], s)) continue;
    const double n = nc[k];
    const double v = sphere_volume(p.radius[k]);
    ++st.n_particles;
    st.histogram[static_cast<std::size_t>(nc[k])] += 1;
    sum_nc += n;
    sum_dnc += 2.0 * p.radius[k] * n;
    vol += v;
    if (nc[k] <= 1) vol01 += v;
    if (nc[k] >= 2) {
      sum_nc2 += n;
      n2 += 1;
    }
  }
  const double np = static_cast<double>(st.n_particles);
  st.Z_c = np > 0 ? sum_nc / np : kNaN;
  st.Z_c2 = n2 > 0 ? sum_nc2 / n2 : kNaN;
  st.rattler_vol_frac = vol > 0 ? vol01 / vol : kNaN;
  st.d_ac = sum_nc > 0 ? sum_dnc / sum_nc : kNaN;
  return st;
}

// ---- everything -------------------------------------------------------------------------------

Observables measure_all(const ParticleView& p, const ContactView& c, const Slab& s,
                        double shear_rate_hint, int n_profile_bins) {
  ContactSums sums(p, s, !c.wall_id.empty());
  sums.add(c);
  return measure_all(sums, shear_rate_hint, n_profile_bins);
}

Observables measure_all(const ContactSums& c, double shear_rate_hint, int n_profile_bins) {
  need(n_profile_bins >= 1, "n_profile_bins must be >= 1");
  const ParticleView& p = c.particles();
  const Slab& s = c.slab();
  Observables o;
  o.slab_volume = s.volume();
  o.slab_z_lo = s.z_lo;
  o.slab_z_hi = s.z_hi;
  o.phi_s = solid_fraction(p, s);
  o.sigma_contact = c.stress();
  o.n_contacts_slab = c.weight_sum();
  o.tau = -o.sigma_contact[0][2];
  o.sigma_n = o.sigma_contact[2][2];
  o.mu_eff = o.tau / o.sigma_n;
  o.contacts = c.statistics();
  o.profile = velocity_profile(p, s, n_profile_bins);
  double g = shear_rate_hint;
  if (!std::isfinite(g)) g = std::isfinite(o.profile.slope) ? o.profile.slope : 0.0;
  const Fluctuations fl = velocity_fluctuations(p, s, o.profile, g);
  o.T_g = fl.T_g;
  o.sigma_kinetic = fl.sigma_kinetic;
  o.kinetic_energy = kinetic_energy(p, &o.kinetic_energy_rot);
  o.max_overlap = c.max_overlap();
  o.walls = c.walls();
  return o;
}

// ---- named series -----------------------------------------------------------------------------

const std::vector<const char*>& scalar_names() {
  static const std::vector<const char*> names = {
      "phi_s", "sigma_xx", "sigma_yy", "sigma_zz", "sigma_xy", "sigma_xz", "sigma_yz", "tau",
      "sigma_n", "mu_eff", "Z_c", "Z_c2", "rattler_vol_frac", "T_g", "d_ac", "kinetic_energy",
      "max_overlap",
      // extras
      "sigma_kin_xx", "sigma_kin_yy", "sigma_kin_zz", "sigma_kin_xy", "sigma_kin_xz",
      "sigma_kin_yz", "shear_rate_measured", "profile_r2", "kinetic_energy_rot",
      "wall_sigma_n_bottom", "wall_sigma_n_top", "wall_tau_bottom", "wall_tau_top",
      "n_slab_particles", "n_slab_contacts", "slab_z_lo", "slab_z_hi"};
  return names;
}

std::vector<double> scalar_values(const Observables& o) {
  const auto& sc = o.sigma_contact;
  const auto& sk = o.sigma_kinetic;
  return {o.phi_s,
          sc[0][0],
          sc[1][1],
          sc[2][2],
          sc[0][1],
          sc[0][2],
          sc[1][2],
          o.tau,
          o.sigma_n,
          o.mu_eff,
          o.contacts.Z_c,
          o.contacts.Z_c2,
          o.contacts.rattler_vol_frac,
          o.T_g,
          o.contacts.d_ac,
          o.kinetic_energy,
          o.max_overlap,
          sk[0][0],
          sk[1][1],
          sk[2][2],
          sk[0][1],
          sk[0][2],
          sk[1][2],
          o.profile.slope,
          o.profile.r2,
          o.kinetic_energy_rot,
          o.walls.sigma_n_bottom,
          o.walls.sigma_n_top,
          o.walls.tau_bottom,
          o.walls.tau_top,
          static_cast<double>(o.contacts.n_particles),
          o.n_contacts_slab,
          o.slab_z_lo,
          o.slab_z_hi};
}

const char* unit_of(const char* name) {
  struct U {
    const char* prefix;
    const char* unit;
    bool exact;
  };
  static const U table[] = {{"time", "s", true},
                            {"strain", "1", true},
                            {"height", "m", true},
                            {"phi_s", "1", true},
                            {"sigma_", "Pa", false},
                            {"tau", "Pa", true},
                            {"wall_", "Pa", false},
                            {"mu_eff", "1", true},
                            {"Z_c", "1", true},
                            {"Z_c2", "1", true},
                            {"rattler_vol_frac", "1", true},
                            {"T_g", "m^2/s^2", true},
                            {"d_ac", "m", true},
                            {"kinetic_energy", "J", true},
                            {"kinetic_energy_rot", "J", true},
                            {"max_overlap", "1", true},
                            {"shear_rate_measured", "1/s", true},
                            {"profile_r2", "1", true},
                            {"n_slab_particles", "1", true},
                            {"n_slab_contacts", "1", true},
                            {"contact_histogram", "1", true},
                            {"vx_profile", "m/s", true},
                            {"vx_profile_z", "m", true},
                            {"slab_z_lo", "m", true},
                            {"slab_z_hi", "m", true}};
  for (const U& u : table) {
    if (u.exact ? std::strcmp(name, u.prefix) == 0
                : std::strncmp(name, u.prefix, std::strlen(u.prefix)) == 0)
      return u.unit;
  }
  return "";
}

}  // namespace polyshear::measure

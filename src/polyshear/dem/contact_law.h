#pragma once
/// Contact laws of the DEM as small "evaluator" structs (HOOMD style): each law is a value type
/// with a constexpr flag telling the generic pair loop whether it needs tangential history, and an
/// inline `evaluate` that the compiler inlines into the loop. The law is a template argument of
/// the loop, so a frictionless run does not allocate, read or rotate any history.
///
/// The paper's law (methodology, appendix A):
///   normal      F_n = -k_n delta - c_n delta_dot,   c_n = 2 xi sqrt(m_eff k_n),
///               xi = -ln(e_n) / sqrt(pi^2 + ln(e_n)^2),  m_eff = (1/m_i + 1/m_j)^-1 (wall: m_eff = m_i)
///   tangential  F_t = -k_t delta_t, |F_t| <= mu_p |F_n| (spring rescaled to the cap when sliding),
///               delta_t kept per contact and rotated into the current tangent plane.
/// Decision (docs/shear-sim.md): the normal force is NOT clamped at zero. At the end of a
/// contact the dashpot may make F_n slightly attractive; the contact ends when the overlap returns
/// to zero. This is the model whose restitution coefficient equals e_n exactly and whose contact
/// time is the analytic t_c below (REFERENCES.md). The Coulomb cap uses |F_n|.
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <numbers>

namespace polyshear::dem {

/// Damping ratio xi(e_n) = -ln(e_n)/sqrt(pi^2 + ln(e_n)^2); e_n in (0, 1].
inline double damping_ratio(double en) {
  const double l = std::log(en);
  return -l / std::sqrt(std::numbers::pi * std::numbers::pi + l * l);
}

/// Contact duration of the linear spring-dashpot (s): t_c = pi / sqrt(kn/m_eff - (c_n/2m_eff)^2)
/// = pi sqrt(m_eff/kn) / sqrt(1 - xi^2).
inline double contact_time(double kn, double m_eff, double en) {
  const double xi = damping_ratio(en);
  return std::numbers::pi * std::sqrt(m_eff / kn) / std::sqrt(1.0 - xi * xi);
}

/// Material parameters shared by every contact law.
struct ContactParams {
  double kn = 0;                ///< normal stiffness (N/m)
  double en = 0.5;              ///< normal restitution coefficient, (0, 1]
  double kt_ratio = 2.0 / 7.0;  ///< kt / kn
  double mu = 0.3;              ///< Coulomb friction coefficient mu_p (0: frictionless)
};

/// Geometry and kinematics of one contact, as the pair loop hands it to a law.
/// n points from the centre of i towards j (or towards the wall); v is the velocity of i's
/// material relative to j's at the contact point.
struct ContactKinematics {
  double delta;       ///< overlap (m), > 0
  double nx, ny, nz;  ///< unit normal from i to j
  double vx, vy, vz;  ///< relative velocity of i with respect to j at the contact point (m/s),
                      ///< at mid-step (its tangential part times dt is the tangential
                      ///< displacement of the step)
  double cn;          ///< normal damping coefficient of this pair (kg/s)
  double vn_damp;     ///< normal relative speed for the dashpot, at the force's time (m/s)
  double weight = 1;  ///< sub-step weight of the dashpot at the contact boundary (see below)
};

/// Lanes of ContactBatch (the pair loop's batch of kept pairs, System::pair_block).
inline constexpr std::size_t kContactBatch = 128;

/// A batch of pairs in structure-of-arrays layout, for the element-wise (vectorised) contact law
/// (evaluate_batch): per lane the fields of ContactKinematics, the tangential history h (laws
/// with history; updated in place), the kind of the pair (2 = contact: the law's lanes; the pair
/// loop's PairEval kinds) and the results: force on i, n x f (laws with history) and the energy
/// dissipated in the step.
struct ContactBatch {
  alignas(64) double delta[kContactBatch];
  alignas(64) double nx[kContactBatch], ny[kContactBatch], nz[kContactBatch];
  alignas(64) double vx[kContactBatch], vy[kContactBatch], vz[kContactBatch];
  alignas(64) double cn[kContactBatch], vn_damp[kContactBatch], weight[kContactBatch];
  alignas(64) double hx[kContactBatch], hy[kContactBatch], hz[kContactBatch];
  alignas(64) double fx[kContactBatch], fy[kContactBatch], fz[kContactBatch];
  alignas(64) double cx[kContactBatch], cy[kContactBatch], cz[kContactBatch];
  alignas(64) double diss[kContactBatch];
  alignas(64) int kind[kContactBatch];
  /// Stores the kinematics c of lane l.
  void set(std::size_t l, const ContactKinematics& c) {
    delta[l] = c.delta, nx[l] = c.nx, ny[l] = c.ny, nz[l] = c.nz;
    vx[l] = c.vx, vy[l] = c.vy, vz[l] = c.vz;
    cn[l] = c.cn, vn_damp[l] = c.vn_damp, weight[l] = c.weight;
  }
  /// The kinematics of lane l (the inverse of set).
  ContactKinematics get(std::size_t l) const {
    ContactKinematics c;
    c.delta = delta[l], c.nx = nx[l], c.ny = ny[l], c.nz = nz[l];
    c.vx = vx[l], c.vy = vy[l], c.vz = vz[l];
    c.cn = cn[l], c.vn_damp = vn_damp[l], c.weight = weight[l];
    return c;
  }
};

/// Velocity of the dashpot. Velocity Verlet knows, when it evaluates the force at t + dt, only
/// the mid-step velocity v(t + dt/2); a dashpot fed with it lags by dt/2, an O(dt) error in the
/// dissipated energy (0.5% of e_n at e_n = 0.5, 8% at e_n = 0.1, at dt = t_c/50). The dashpot
/// therefore uses the predicted velocity
///   v_pred = v(t + dt/2) + (dt/2) [(1 + beta) F(t) - beta F(t - dt)] / m,   beta = kDashpotBeta,
/// second order. beta = 1 (the force extrapolated linearly to t + dt, this code before issue 9)
/// is the most accurate but unstable for gamma dt > 0.5 (gamma = sum of a grain's c_n / m);
/// beta = 0 is stable to gamma dt = 1 but misses test 1 of issue 3 (e_n = 0.1 off by 0.61 % at
/// t_c/50). beta = 1/4 is the smallest round value that keeps e_n within 0.4 % (e_n 0.1 ... 0.99,
/// equal and 10:1) and is stable to gamma dt = 0.80 (docs/extremes.md, bound 1).
inline constexpr double kDashpotBeta = 0.25;

/// Sub-step treatment of the dashpot's jump at contact onset and release. The linear
/// spring-dashpot force jumps from 0 to c_n delta_dot when the overlap crosses zero; velocity
/// Verlet samples the force once per step, so a full-step sample of that jump makes an O(dt)
/// error in the impulse (several per cent of e_n at e_n = 0.1 and dt = t_c/50). The kick of a
/// step carries the impulse of the interval [t - dt/2, t + dt/2]; the weight is the fraction of
/// that interval during which the pair overlaps, from delta(t) and delta_dot(t) to first order:
/// w = clamp(1/2 + delta / (|delta_dot| dt), 0, 1). It is applied to the dashpot term only (the
/// spring term is continuous). Pairs with -|delta_dot| dt/2 < delta <= 0 thus receive the
/// dashpot share of the interval in which they touch; they are not contacts for measurements.
/// The continuous-time model is unchanged; only its quadrature is.
inline double boundary_weight(double delta, double vn, double dt) {
  const double a = std::abs(vn) * dt;
  // Division-free shortcuts where the clamp below is certain to give 1 or 0 (same result).
  if (delta > 0.75 * a) return 1.0;
  if (delta < -0.75 * a) return 0.0;
  if (a == 0) return delta > 0 ? 1.0 : 0.0;
  return std::clamp(0.5 + delta / a, 0.0, 1.0);
}

/// Paper's law with Coulomb friction and tangential history (gran/hooke/history-like, but
/// without tangential damping, as in the paper).
struct FrictionalLaw {
  static constexpr bool kHistory = true;
  double kn = 0, kt = 0, mu = 0;

  explicit FrictionalLaw(const ContactParams& p) : kn(p.kn), kt(p.kt_ratio * p.kn), mu(p.mu) {}

  /// Force on i (N) and the updated tangential displacement h (m) of this contact.
  /// f_normal_out receives the signed normal force magnitude (positive = repulsive).
  /// `diss` receives the energy dissipated during the step (J): dashpot w c_n vn^2 dt plus, when
  /// sliding rescales the spring to the Coulomb cap, the friction work of the slip (below).
  ///
  /// Sliding bookkeeping (issue 9, second order). Velocity Verlet's kinetic energy changes over a
  /// step by the trapezoidal work (F_old + F_new)/2 . (v dt) of the forces at both ends of the
  /// step (up to a telescoping O(dt^2) term), so the energy a contact dissipates in the step is
  /// that work done against it minus the change of its spring energy. With the stored (rotated)
  /// spring h_o, the trial spring h_* = h_o + v_t dt and the capped spring h = s h_*, s < 1:
  ///   D = (kt/2) (h_o + h) . (h_* - h) = (kt/2) (1 - s) (h_o . h_* + s |h_*|^2),
  /// the midpoint tangential force times the slip increment (1 - s) h_*. For a step that sticks
  /// D = 0 exactly (the trapezoidal work of a linear spring is its energy change). The former
  /// booking, kt h . (v_t dt) - Delta E_spring, used the end-of-step force only and differed from
  /// D by (kt/2) (h - h_o) . v_t dt per step: first order in dt, a few per cent of the energy
  /// balance where sliding carries the dissipation (e_n = 0.99, docs/extremes.md). Only the
  /// booked energy changed, not the forces.
  inline void evaluate(const ContactKinematics& c, double dt, double* h, double& fx, double& fy,
                       double& fz, double& fn_out, double& diss) const {
    const double vn = c.vx * c.nx + c.vy * c.ny + c.vz * c.nz;  // = d(delta)/dt
    const double fn = kn * c.delta + c.weight * c.cn * c.vn_damp;  // repulsive magnitude
    // Tangential relative velocity.
    const double tvx = c.vx - vn * c.nx, tvy = c.vy - vn * c.ny, tvz = c.vz - vn * c.nz;
    // Rotate the stored spring into the current tangent plane, keeping its length.
    double hx = h[0], hy = h[1], hz = h[2];
    const double h2 = hx * hx + hy * hy + hz * hz;
    if (h2 > 0) {
      const double hn = hx * c.nx + hy * c.ny + hz * c.nz;
      hx -= hn * c.nx, hy -= hn * c.ny, hz -= hn * c.nz;
      const double p2 = hx * hx + hy * hy + hz * hz;
      if (p2 > 0) {
        const double s = std::sqrt(h2 / p2);
        hx *= s, hy *= s, hz *= s;
      }
    }
    const double hox = hx, hoy = hy, hoz = hz;  // the stored spring in the current tangent plane
    hx += tvx * dt, hy += tvy * dt, hz += tvz * dt;
    double ftx = -kt * hx, fty = -kt * hy, ftz = -kt * hz;
    const double ft2 = ftx * ftx + fty * fty + ftz * ftz;
    const double cap = mu * std::abs(fn);
    diss = c.weight * c.cn * c.vn_damp * c.vn_damp * dt;
    if (ft2 > cap * cap) {  // sliding: rescale the spring to the Coulomb cap
      const double s = ft2 > 0 ? cap / std::sqrt(ft2) : 0.0;
      // midpoint friction force times the slip increment (see above), with h_* = (hx, hy, hz)
      const double ho_dot = hox * hx + hoy * hy + hoz * hz, hs2 = hx * hx + hy * hy + hz * hz;
      diss += 0.5 * kt * (1 - s) * (ho_dot + s * hs2);
      ftx *= s, fty *= s, ftz *= s;
      hx = -ftx / kt, hy = -fty / kt, hz = -ftz / kt;
    }
    h[0] = hx, h[1] = hy, h[2] = hz;
    fx = -fn * c.nx + ftx;
    fy = -fn * c.ny + fty;
    fz = -fn * c.nz + ftz;
    fn_out = fn;
  }

  /// evaluate() on the lanes [0, n) of b whose kind is 2, element-wise so that it vectorises:
  /// every branch of evaluate() is a select between the values both sides compute with the same
  /// operations, so every lane gets evaluate()'s bits (tests/dem_contact_test.cpp). Also sets
  /// n x f (cx, cy, cz). Lanes of other kinds keep their results and history.
  ///
  /// Built for a CPU with 256- or 512-bit vectors (POLYSHEAR_NATIVE, the default) this is 1.3x
  /// faster for the whole step than the scalar law (docs/performance.md, ninth session); with
  /// SSE2 only (two lanes, both sides of every select computed) it was 7-9 % slower, so that
  /// build evaluates lane by lane.
  void evaluate_batch(ContactBatch& b, std::size_t n, double dt) const {
#if !defined(__AVX2__)
    for (std::size_t l = 0; l < n; ++l) {
      if (b.kind[l] != 2) continue;
      const ContactKinematics c = b.get(l);
      double h[3] = {b.hx[l], b.hy[l], b.hz[l]}, fx, fy, fz, fn;
      evaluate(c, dt, h, fx, fy, fz, fn, b.diss[l]);
      b.hx[l] = h[0], b.hy[l] = h[1], b.hz[l] = h[2];
      b.fx[l] = fx, b.fy[l] = fy, b.fz[l] = fz;
      b.cx[l] = c.ny * fz - c.nz * fy, b.cy[l] = c.nz * fx - c.nx * fz, b.cz[l] = c.nx * fy - c.ny * fx;
    }
#else
    const double kn_ = kn, kt_ = kt, mu_ = mu;
#pragma omp simd
    for (std::size_t l = 0; l < n; ++l) {
      const double nx = b.nx[l], ny = b.ny[l], nz = b.nz[l], vx = b.vx[l], vy = b.vy[l], vz = b.vz[l];
      const double wc = b.weight[l] * b.cn[l], vd = b.vn_damp[l];
      const double vn = vx * nx + vy * ny + vz * nz;
      const double fn = kn_ * b.delta[l] + wc * vd;
      const double tvx = vx - vn * nx, tvy = vy - vn * ny, tvz = vz - vn * nz;
      const double h0x = b.hx[l], h0y = b.hy[l], h0z = b.hz[l];
      const double h2 = h0x * h0x + h0y * h0y + h0z * h0z;
      const double hn = h0x * nx + h0y * ny + h0z * nz;
      const double rx = h0x - hn * nx, ry = h0y - hn * ny, rz = h0z - hn * nz;
      const double p2 = rx * rx + ry * ry + rz * rz;
      const bool rot = h2 > 0, scale = rot && p2 > 0;
      const double sr = std::sqrt(h2 / p2);
      const double hox = rot ? (scale ? rx * sr : rx) : h0x;
      const double hoy = rot ? (scale ? ry * sr : ry) : h0y;
      const double hoz = rot ? (scale ? rz * sr : rz) : h0z;
      const double hsx = hox + tvx * dt, hsy = hoy + tvy * dt, hsz = hoz + tvz * dt;
      const double ftx = -kt_ * hsx, fty = -kt_ * hsy, ftz = -kt_ * hsz;
      const double ft2 = ftx * ftx + fty * fty + ftz * ftz;
      const double cap = mu_ * std::abs(fn);
      const double d0 = wc * vd * vd * dt;
      const bool slide = ft2 > cap * cap;
      const double ss = ft2 > 0 ? cap / std::sqrt(ft2) : 0.0;
      const double ho_dot = hox * hsx + hoy * hsy + hoz * hsz, hs2 = hsx * hsx + hsy * hsy + hsz * hsz;
      const double ds = d0 + 0.5 * kt_ * (1 - ss) * (ho_dot + ss * hs2);
      const double gx = slide ? ftx * ss : ftx, gy = slide ? fty * ss : fty, gz = slide ? ftz * ss : ftz;
      const double hx = slide ? -gx / kt_ : hsx, hy = slide ? -gy / kt_ : hsy, hz = slide ? -gz / kt_ : hsz;
      const double fx = -fn * nx + gx, fy = -fn * ny + gy, fz = -fn * nz + gz;
      const bool on = b.kind[l] == 2;
      b.hx[l] = on ? hx : h0x, b.hy[l] = on ? hy : h0y, b.hz[l] = on ? hz : h0z;
      b.fx[l] = on ? fx : b.fx[l], b.fy[l] = on ? fy : b.fy[l], b.fz[l] = on ? fz : b.fz[l];
      b.cx[l] = on ? ny * fz - nz * fy : b.cx[l];
      b.cy[l] = on ? nz * fx - nx * fz : b.cy[l];
      b.cz[l] = on ? nx * fy - ny * fx : b.cz[l];
      b.diss[l] = on ? (slide ? ds : d0) : b.diss[l];
    }
#endif
  }
};

/// Frictionless variant (mu_p = 0): normal spring-dashpot only, no history.
struct FrictionlessLaw {
  static constexpr bool kHistory = false;
  double kn = 0;

  explicit FrictionlessLaw(const ContactParams& p) : kn(p.kn) {}

  inline void evaluate(const ContactKinematics& c, double dt, double* /*h*/, double& fx,
                       double& fy, double& fz, double& fn_out, double& diss) const {
    const double fn = kn * c.delta + c.weight * c.cn * c.vn_damp;
    diss = c.weight * c.cn * c.vn_damp * c.vn_damp * dt;
    fx = -fn * c.nx, fy = -fn * c.ny, fz = -fn * c.nz;
    fn_out = fn;
  }

  /// evaluate() on the lanes [0, n) of b whose kind is 2, element-wise (as FrictionalLaw's).
  void evaluate_batch(ContactBatch& b, std::size_t n, double dt) const {
    const double kn_ = kn;
#pragma omp simd
    for (std::size_t l = 0; l < n; ++l) {
      const double wc = b.weight[l] * b.cn[l], vd = b.vn_damp[l];
      const double fn = kn_ * b.delta[l] + wc * vd;
      const double d = wc * vd * vd * dt;
      const bool on = b.kind[l] == 2;
      b.fx[l] = on ? -fn * b.nx[l] : b.fx[l], b.fy[l] = on ? -fn * b.ny[l] : b.fy[l];
      b.fz[l] = on ? -fn * b.nz[l] : b.fz[l];
      b.diss[l] = on ? d : b.diss[l];
    }
  }
};

/// Normal damping coefficient c_n = 2 xi sqrt(m_eff kn) (kg/s).
inline double damping_coefficient(const ContactParams& p, double m_eff) {
  return 2.0 * damping_ratio(p.en) * std::sqrt(m_eff * p.kn);
}

/// Largest stable time step as a fraction of the smallest-pair contact time (docs/shear-sim.md).
/// Velocity Verlet is stable for omega dt < 2 on an undamped oscillator. The stiffest mode of the
/// packing is bounded by a smallest grain (mass m) caged by 12 contacts: omega^2 <= 12 kn / m =
/// 6 omega0^2, with omega0^2 = kn/m_eff = 2 kn/m the pair frequency; the tangential spring acting
/// on a sphere's contact point (effective mass 2m/7) scales this by max(1, sqrt(3.5 kt/kn)).
/// With t_c = pi / (omega0 sqrt(1 - xi^2)) the bound is
///   dt / t_c <= 2 sqrt(1 - xi^2) / (pi sqrt(6) max(1, sqrt(3.5 kt/kn)))   (0.25 at the defaults).
inline double max_dt_fraction(const ContactParams& p) {
  const double xi = damping_ratio(p.en);
  const double omega_ratio = std::sqrt(6.0) * std::max(1.0, std::sqrt(3.5 * p.kt_ratio));
  return 2.0 * std::sqrt(1.0 - xi * xi) / (std::numbers::pi * omega_ratio);
}

/// Stability of the dashpot's quadrature with the spring: velocity Verlet with the dashpot
/// velocity above on the scalar oscillator x'' = -w^2 x - gamma v_pred, at w dt and gamma dt
/// (dimensionless). State (x, v, a(t), a(t - dt)); returns the spectral radius of one step
/// (< 1 stable, 1 marginal). For pure damping (w = 0) and beta = 1/4 the bound is gamma dt = 0.80
/// (beta = 1: 0.50; beta = 0: 1.0).
inline double dashpot_recursion_radius(double w_dt, double gamma_dt) {
  const double W = w_dt * w_dt, G = gamma_dt, h = 0.5, b = kDashpotBeta;
  // One step in units of dt: x' = x + v + h a; v_pred = v + (2 + b) h a - b h a_old;
  // a' = -W x' - G v_pred; v' = v + h a + h a'; a_old' = a.
  const double ax = -W, av = -W - G, aa = -W * h - G * (2 + b) * h, ao = G * b * h;
  double M[4][4] = {
      {1, 1, h, 0}, {h * ax, 1 + h * av, h + h * aa, h * ao}, {ax, av, aa, ao}, {0, 0, 1, 0}};
  // Spectral radius from the growth of M^(2^k) (repeated squaring, renormalised).
  double log_norm = 0;
  int k = 0;
  for (; k < 30; ++k) {
    double S[4][4] = {}, mx = 0;
    for (int r = 0; r < 4; ++r)
      for (int c = 0; c < 4; ++c) {
        for (int q = 0; q < 4; ++q)
          S[r][c] += M[r][q] * M[q][c];
        mx = std::max(mx, std::abs(S[r][c]));
      }
    if (!(mx > 0))
      return 0.0;
    log_norm = 2 * log_norm + std::log(mx);
    for (auto &row : S)
      for (double &v : row)
        v /= mx;
    std::copy(&S[0][0], &S[0][0] + 16, &M[0][0]);
  }
  return std::exp(log_norm / std::ldexp(1.0, k));
}

/// The same in the convention of max_dt_fraction(): a smallest grain (mass m) caged by 12
/// contacts acting along one line, stiffness 12 kn and damping 12 c_n (pair mass m/2,
/// c_n = xi omega0 m each): w^2 = 6 omega0^2, gamma = 12 xi omega0, at dt = frac t_c.
inline double dashpot_cage_radius(double en, double frac) {
  const double xi = damping_ratio(en);
  const double w0dt = std::numbers::pi * frac / std::sqrt(1.0 - xi * xi);
  return dashpot_recursion_radius(std::sqrt(6.0) * w0dt, 12.0 * xi * w0dt);
}

/// Largest time step (fraction of the smallest-pair contact time) for which the recursion of
/// dashpot_cage_radius() is stable (docs/extremes.md, bound 1): 0.0220 at e_n = 0.05,
/// 0.0284 at 0.1, 0.0853 at 0.5, 0.212 at 0.9, 0.260 at 1 (the 12-contact gamma dt =
/// 12 pi xi (dt/t_c) / sqrt(1 - xi^2) is then 0.79, 0.79, 0.71, 0.27, 0). Never above the
/// undamped bound w dt = 2 of the same grain.
inline double max_dt_fraction_dashpot(const ContactParams &p) {
  double lo = 0, hi = 0.7; // w dt = 2 (the undamped bound) is at frac = 2 / (sqrt(6) pi) < 0.26
  for (int it = 0; it < 50; ++it) {
    const double mid = 0.5 * (lo + hi);
    (dashpot_cage_radius(p.en, mid) <= 1.0 + 1e-7 ? lo : hi) = mid; // 1: marginal (e_n = 1)
  }
  return lo;
}

}  // namespace polyshear::dem

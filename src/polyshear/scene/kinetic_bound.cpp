#include "polyshear/scene/kinetic_bound.h"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "polyshear/io/tsv.h"

namespace polyshear::scene {

double effective_restitution(double en, double mu) { return std::max(0.0, en - 1.5 * mu * std::exp(-3 * mu)); }

double kinetic_inertial_number(double phi, double e) {
  const double pi = std::numbers::pi, sp = std::sqrt(pi);
  const double g = (2 - phi) / (2 * std::pow(1 - phi, 3)), et = 0.5 * (1 + e), pg = phi * g;
  const double f1 = phi * (1 + 2 * (1 + e) * pg);
  const double f2 = 5 * sp / 96 *
                    ((1 + 1.6 * et * pg) * (1 + 1.6 * et * (3 * et - 2) * pg) / (et * (2 - et) * g) +
                     768 / (25 * pi) * et * phi * pg);
  const double f5 = 12 / sp * (1 - e * e) * phi * pg;
  return std::sqrt(f5 / (f1 * f2));
}

double kinetic_max_inertial_number(double e, double* phi_at) {
  // I(phi) is unimodal on (0, 0.64]: a coarse scan, then golden-section refinement.
  double best = -1, at = 0;
  for (int k = 1; k <= 64; ++k) {
    const double phi = 0.01 * k, v = kinetic_inertial_number(phi, e);
    if (v > best) best = v, at = phi;
  }
  double a = std::max(1e-6, at - 0.01), b = std::min(0.64, at + 0.01);
  const double r = 0.5 * (std::sqrt(5.0) - 1);
  for (int it = 0; it < 60; ++it) {
    const double c = b - r * (b - a), d = a + r * (b - a);
    if (kinetic_inertial_number(c, e) > kinetic_inertial_number(d, e)) b = d;
    else a = c;
  }
  at = 0.5 * (a + b);
  if (phi_at) *phi_at = at;
  return std::max(best, kinetic_inertial_number(at, e));
}

std::string steady_shear_refusal(double inertial_number, double rate, double en, double mu) {
  const double ee = effective_restitution(en, mu);
  double phi_at = 0;
  const double imax = kinetic_max_inertial_number(ee, &phi_at);
  if (!(inertial_number > imax)) return {};
  // The largest e_n that passes at this I (I_max decreases with e_n): bisection on (0, en).
  double lo = 0, hi = en;
  const bool any = kinetic_max_inertial_number(effective_restitution(1e-6, mu)) >= inertial_number;
  for (int it = 0; any && it < 60; ++it) {
    const double mid = 0.5 * (lo + hi);
    (kinetic_max_inertial_number(effective_restitution(mid, mu)) >= inertial_number ? lo : hi) = mid;
  }
  const auto num = [](double x) { return io::format_number(x); };
  return "--rate, --en, --mu: inertial number I_cw = rate d_aw sqrt(rho/P) = " + num(inertial_number) +
         " exceeds I_max = " + num(imax) +
         ", the largest at which steady shear exists at constant pressure (kinetic theory of Lun et al. 1984 "
         "at the effective restitution e_eff = e_n - 1.5 mu_p exp(-3 mu_p) = " + num(ee) +
         " of Chialvo & Sundaresan 2013, reached at phi = " + num(phi_at) +
         "; docs/extremes.md, bound 5): the grains would dilate without end; lower --rate to at most " +
         num(rate * imax / inertial_number) + " 1/s" +
         (any ? " or --en to at most " + num(lo) : std::string(" (no e_n passes at this I)")) +
         " (at constant volume, --scene le without --pressure, a steady state exists at any I)";
}

std::string steady_shear_warning(double inertial_number, double en, double mu) {
  const double imax = kinetic_max_inertial_number(effective_restitution(en, mu));
  if (!(inertial_number > kWarnSteadyShearFraction * imax)) return {};
  const auto num = [](double x) { return io::format_number(x); };
  return "--rate, --en, --mu: inertial number I_cw = " + num(inertial_number) + " is " +
         num(inertial_number / imax) + " of I_max = " + num(imax) +
         " (docs/extremes.md, bound 5): near the bound the flow overshoots to a dilute gas and needs 15-20 strain "
         "or more to settle, and the cell may keep the pressure by slipping at the plates (compare "
         "shear_rate_measured with --rate)";
}

}  // namespace polyshear::scene

#pragma once
/// Existence of a steady simple shear flow at constant pressure (issue 9, "stability at the
/// extremes"; docs/extremes.md, bound 4).
///
/// At a fixed shear rate and pressure the grains settle where the viscous heating of the shear,
/// eta gdot^2, balances the collisional dissipation Gamma. In the kinetic theory of Lun, Savage,
/// Jeffrey & Chepurniy (J. Fluid Mech. 140, 223, 1984), homogeneous simple shear of smooth
/// inelastic spheres (restitution e, no heat flux) then has
///     T = (f2 / f5) d^2 gdot^2,   p = rho_p T f1,   so   I^2 = gdot^2 d^2 rho_p / p = f5 / (f1 f2),
/// with, at solid fraction phi and the Carnahan-Starling g0 = (2 - phi) / (2 (1 - phi)^3) and
/// eta' = (1 + e)/2:
///     f1 = phi (1 + 2 (1 + e) phi g0)                                  (pressure)
///     f2 = 5 sqrt(pi)/96 [ (1 + 8/5 eta' phi g0)(1 + 8/5 eta' (3 eta' - 2) phi g0) / (eta' (2 - eta') g0)
///                          + 768/(25 pi) eta' phi^2 g0 ]                (shear viscosity)
///     f5 = 12/sqrt(pi) (1 - e^2) phi^2 g0                               (dissipation)
/// I(phi) vanishes in the dilute limit (the viscosity stays finite while the dissipation vanishes
/// with phi^2) and falls again towards close packing (to a third of its maximum at phi = 0.64 with
/// this g0, which does not diverge there; the maximum lies at phi = 0.15-0.24, where g0 is
/// accurate), so it has a maximum I_max(e): above it no
/// solid fraction balances heating and dissipation, and a pressure-controlled cell dilates without
/// end (measured: docs/validation.md, I = 1 at e_n = 0.99). I_max is 3.5 at e = 0.1, 2.5 at 0.5,
/// 1.07 at 0.9, 0.33 at 0.99, 0 at 1 (I_max ~ 2.4 sqrt(1 - e^2) as e -> 1), reached at
/// phi = 0.15-0.24.
///
/// Friction dissipates too: frictional spheres behave like smooth ones of an effective
/// restitution e_eff = e_n - (3/2) mu_p exp(-3 mu_p) (Chialvo & Sundaresan, Phys. Fluids 25,
/// 070603, 2013), clamped at 0.
#include <string>

namespace polyshear::scene {

/// Effective restitution of frictional spheres, max(0, e_n - 1.5 mu_p exp(-3 mu_p)).
double effective_restitution(double en, double mu);

/// Inertial number I = gdot d sqrt(rho_p / p) of homogeneous steady shear at solid fraction phi
/// in (0, 0.64] for restitution e in [0, 1] (Lun et al. 1984, above).
double kinetic_inertial_number(double phi, double e);

/// Largest kinetic_inertial_number over phi in (0, 0.64] (and the phi where it is reached, when
/// phi_at is given). 0 for e = 1.
double kinetic_max_inertial_number(double e, double* phi_at = nullptr);

/// Empty when a steady state exists at inertial number I_cw for (e_n, mu_p), i.e.
/// I_cw <= kinetic_max_inertial_number(effective_restitution(e_n, mu_p)); otherwise the refusal
/// message (naming --rate, --en, --mu, the bound, the largest rate that passes and the largest
/// e_n that passes at this I). rate is the shear rate (1/s) the caller's I_cw belongs to.
std::string steady_shear_refusal(double inertial_number, double rate, double en, double mu);

/// Above this fraction of I_max a warning (docs/extremes.md, bound 5): in the sawtooth cell the
/// measured runs between 0.6 and 0.93 I_max overshot to phi ~0.2, recompacted over 15-22 strain,
/// and from 0.9 I_max on kept the pressure partly by slipping at the plates (bulk shear rate
/// 0.69-0.82 of the imposed one); one at 0.93 I_max (mu_p = 0.9, e_n = 0.99) never settled.
inline constexpr double kWarnSteadyShearFraction = 0.5;

/// Empty below kWarnSteadyShearFraction I_max; otherwise the warning (one sentence, naming the
/// flags and the measured consequences).
std::string steady_shear_warning(double inertial_number, double en, double mu);

}  // namespace polyshear::scene

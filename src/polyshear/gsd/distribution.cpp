#include "polyshear/gsd/distribution.h"

#include <gsl/gsl_cdf.h>
#include <gsl/gsl_errno.h>
#include <gsl/gsl_integration.h>
#include <gsl/gsl_randist.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <limits>
#include <memory>

#include "polyshear/core/errors.h"
#include "polyshear/io/tsv.h"

namespace polyshear::gsd {

namespace {

bool given(double x) { return !std::isnan(x); }
std::string num(double x) { return io::format_number(x); }

// Ranges (documented in docs/ARCHITECTURE.md, section gsd-gen).
constexpr double kEtaMax = 100.0;
constexpr double kCvMax = 3.0;
constexpr double kMinMass = 1e-9;  // least probability mass a truncation may leave

void require_range(const char* flag, double v, double lo, double hi, bool lo_open, bool hi_open,
                   const std::string& why = "") {
  const bool ok = given(v) && std::isfinite(v) && (lo_open ? v > lo : v >= lo) &&
                  (hi_open ? v < hi : v <= hi);
  if (!ok) {
    std::string range = std::string(lo_open ? "(" : "[") + num(lo) + ", " + num(hi) +
                        (hi_open ? ")" : "]");
    throw UsageError(std::string(flag) + " = " + (given(v) ? num(v) : std::string("(not given)")) +
                     " is outside the valid range " + range + (why.empty() ? "" : " (" + why + ")"));
  }
}

void forbid(const char* flag, double v, Family f) {
  if (given(v))
    throw UsageError(std::string(flag) + " does not belong to --dist " + family_name(f));
}

}  // namespace

std::string family_name(Family f) {
  switch (f) {
    case Family::D1: return "D1";
    case Family::D2: return "D2";
    case Family::D3: return "D3";
    case Family::Mono: return "mono";
    case Family::Bidisperse: return "bidisperse";
    case Family::Lognormal: return "lognormal";
    case Family::Gamma: return "gamma";
  }
  return "?";
}

Family parse_family(const std::string& name) {
  std::string s = name;
  std::transform(s.begin(), s.end(), s.begin(), [](unsigned char c) { return std::tolower(c); });
  if (s == "d1" || s == "fuller") return Family::D1;
  if (s == "d2") return Family::D2;
  if (s == "d3") return Family::D3;
  if (s == "mono" || s == "monodisperse") return Family::Mono;
  if (s == "bidisperse" || s == "bi") return Family::Bidisperse;
  if (s == "lognormal") return Family::Lognormal;
  if (s == "gamma") return Family::Gamma;
  throw UsageError("--dist '" + name +
                   "' is not a known distribution (D1|fuller, D2, D3, mono, bidisperse, "
                   "lognormal, gamma)");
}

bool Distribution::discrete() const {
  return spec_.family == Family::Mono || spec_.family == Family::Bidisperse;
}

Distribution Distribution::make(const GsdSpec& s) {
  Distribution d;
  d.spec_ = s;
  const Family f = s.family;
  switch (f) {
    case Family::D1:
    case Family::D2:
    case Family::D3: {
      for (auto [flag, v] : {std::pair{"--diameter", s.diameter}, {"--d-small", s.d_small},
                             {"--d-large", s.d_large}, {"--number-frac-large", s.number_frac_large},
                             {"--volume-frac-large", s.volume_frac_large}, {"--mean", s.mean},
                             {"--cv", s.cv}})
        forbid(flag, v, f);
      require_range("--eta", s.eta, 0.0, kEtaMax, true, false);
      require_range("--dmin", s.dmin, 0.0, HUGE_VAL, true, true);
      require_range("--dmax", s.dmax, s.dmin, HUGE_VAL, true, true, "must exceed --dmin");
      // (beyond this the volume moments d^3 .. d^6 of the statistics overflow or lose all digits)
      if (!(s.dmax / s.dmin <= 1e6))
        throw UsageError("--dmin, --dmax: the size ratio dmax/dmin = " + num(s.dmax / s.dmin) +
                         " is outside the valid range (1, 1e6]");
      d.lo_ = s.dmin;
      d.hi_ = s.dmax;
      // D2 and D3 are truncated by rejection: the accepted mass of the parent law is the same,
      // 1 - (dmin/dmax)^eta, for both.
      d.norm_ = (f == Family::D1) ? 1.0 : -std::expm1(s.eta * std::log(s.dmin / s.dmax));
      if (d.norm_ < kMinMass)
        throw UsageError("--eta = " + num(s.eta) + " with the size ratio dmin/dmax = " + num(s.dmin / s.dmax) +
                         " leaves a probability mass " + num(d.norm_) +
                         " inside [dmin, dmax] (at least " + num(kMinMass) + " needed)");
      break;
    }
    case Family::Mono:
      for (auto [flag, v] : {std::pair{"--eta", s.eta}, {"--dmin", s.dmin}, {"--dmax", s.dmax},
                             {"--d-small", s.d_small}, {"--d-large", s.d_large},
                             {"--number-frac-large", s.number_frac_large},
                             {"--volume-frac-large", s.volume_frac_large}, {"--mean", s.mean},
                             {"--cv", s.cv}})
        forbid(flag, v, f);
      require_range("--diameter", s.diameter, 0.0, HUGE_VAL, true, true);
      d.lo_ = d.hi_ = s.diameter;
      break;
    case Family::Bidisperse: {
      for (auto [flag, v] : {std::pair{"--eta", s.eta}, {"--dmin", s.dmin}, {"--dmax", s.dmax},
                             {"--diameter", s.diameter}, {"--mean", s.mean}, {"--cv", s.cv}})
        forbid(flag, v, f);
      require_range("--d-small", s.d_small, 0.0, HUGE_VAL, true, true);
      require_range("--d-large", s.d_large, s.d_small, HUGE_VAL, true, true,
                    "must exceed --d-small");
      if (given(s.number_frac_large) == given(s.volume_frac_large))
        throw UsageError("bidisperse needs exactly one of --number-frac-large and "
                         "--volume-frac-large, each in (0, 1)");
      if (given(s.number_frac_large)) {
        require_range("--number-frac-large", s.number_frac_large, 0.0, 1.0, true, true);
        d.p_large_ = s.number_frac_large;
      } else {
        require_range("--volume-frac-large", s.volume_frac_large, 0.0, 1.0, true, true);
        const double r3 = std::pow(s.d_small / s.d_large, 3);
        const double nl = s.volume_frac_large * r3, ns = 1.0 - s.volume_frac_large;
        d.p_large_ = nl / (nl + ns);
      }
      d.lo_ = s.d_small;
      d.hi_ = s.d_large;
      break;
    }
    case Family::Lognormal:
    case Family::Gamma: {
      for (auto [flag, v] : {std::pair{"--eta", s.eta}, {"--diameter", s.diameter},
                             {"--d-small", s.d_small}, {"--d-large", s.d_large},
                             {"--number-frac-large", s.number_frac_large},
                             {"--volume-frac-large", s.volume_frac_large}})
        forbid(flag, v, f);
      require_range("--mean", s.mean, 0.0, HUGE_VAL, true, true);
      require_range("--cv", s.cv, 0.0, kCvMax, true, false);
      d.lo_ = given(s.dmin) ? s.dmin : 0.0;
      d.hi_ = given(s.dmax) ? s.dmax : HUGE_VAL;
      if (given(s.dmin)) require_range("--dmin", s.dmin, 0.0, HUGE_VAL, false, true);
      if (given(s.dmax)) require_range("--dmax", s.dmax, d.lo_, HUGE_VAL, true, true,
                                       "must exceed --dmin");
      if (f == Family::Lognormal) {
        d.ln_sigma_ = std::sqrt(std::log1p(s.cv * s.cv));
        d.ln_mu_ = std::log(s.mean) - 0.5 * d.ln_sigma_ * d.ln_sigma_;
      } else {
        d.g_shape_ = 1.0 / (s.cv * s.cv);
        d.g_scale_ = s.mean * s.cv * s.cv;
      }
      auto P = [&](double x) {
        if (x <= 0) return 0.0;
        if (std::isinf(x)) return 1.0;
        return f == Family::Lognormal ? gsl_cdf_lognormal_P(x, d.ln_mu_, d.ln_sigma_)
                                      : gsl_cdf_gamma_P(x, d.g_shape_, d.g_scale_);
      };
      auto Q = [&](double x) {
        if (x <= 0) return 1.0;
        if (std::isinf(x)) return 0.0;
        return f == Family::Lognormal ? gsl_cdf_lognormal_Q(x, d.ln_mu_, d.ln_sigma_)
                                      : gsl_cdf_gamma_Q(x, d.g_shape_, d.g_scale_);
      };
      d.f_lo_ = P(d.lo_);
      d.f_hi_ = P(d.hi_);
      d.q_lo_ = Q(d.lo_);
      d.q_hi_ = Q(d.hi_);
      // Mass inside [lo, hi], computed from whichever side is more accurate.
      d.norm_ = (d.f_hi_ < 0.5) ? d.f_hi_ - d.f_lo_ : d.q_lo_ - d.q_hi_;
      if (!(d.norm_ >= kMinMass))
        throw UsageError("the truncation [--dmin, --dmax] = [" + num(d.lo_) + ", " + num(d.hi_) +
                         "] leaves a probability mass " + num(d.norm_) + " of the " +
                         family_name(f) + " law (at least " + num(kMinMass) + " needed)");
      break;
    }
  }
  return d;
}

double Distribution::parent_pdf(double x) const {
  const auto& s = spec_;
  switch (s.family) {
    case Family::D1: {
      const double w = s.dmax - s.dmin, u = (x - s.dmin) / w;
      if (u <= 0) return (s.eta < 1) ? HUGE_VAL : (s.eta == 1 ? 1.0 / w : 0.0);
      return s.eta / w * std::pow(u, s.eta - 1);
    }
    case Family::D2: return s.eta / s.dmax * std::pow(x / s.dmax, s.eta - 1);
    case Family::D3: return s.eta / s.dmin * std::pow(x / s.dmin, -s.eta - 1);
    case Family::Lognormal: return gsl_ran_lognormal_pdf(x, ln_mu_, ln_sigma_);
    case Family::Gamma: return gsl_ran_gamma_pdf(x, g_shape_, g_scale_);
    default: return 0.0;
  }
}

double Distribution::pdf(double x) const {
  if (discrete() || !(x >= lo_ && x <= hi_)) return 0.0;
  return parent_pdf(x) / norm_;
}

double Distribution::parent_cdf(double x) const {
  const auto& s = spec_;
  switch (s.family) {
    case Family::D1: return std::pow((x - s.dmin) / (s.dmax - s.dmin), s.eta);
    case Family::D2: return std::pow(x / s.dmax, s.eta);
    case Family::D3: return -std::expm1(-s.eta * std::log(x / s.dmin));
    case Family::Lognormal: return gsl_cdf_lognormal_P(x, ln_mu_, ln_sigma_);
    case Family::Gamma: return gsl_cdf_gamma_P(x, g_shape_, g_scale_);
    default: return 0.0;
  }
}

double Distribution::cdf(double x) const {
  if (x < lo_) return 0.0;
  if (x >= hi_) return 1.0;
  switch (spec_.family) {
    case Family::Mono: return 1.0;
    case Family::Bidisperse: return 1.0 - p_large_;  // lo <= x < hi
    case Family::D1: return parent_cdf(x);
    case Family::D2: return (parent_cdf(x) - parent_cdf(lo_)) / norm_;
    case Family::D3: return parent_cdf(x) / norm_;
    default: return (parent_cdf(x) - f_lo_) / norm_;
  }
}

double Distribution::sample(Rng& rng) const {
  const auto& s = spec_;
  switch (s.family) {
    case Family::D1:  // d = dmin + u^(1/eta) (dmax - dmin), always inside [dmin, dmax]
      return s.dmin + std::pow(rng.uniform(), 1.0 / s.eta) * (s.dmax - s.dmin);
    case Family::D2:  // d = dmax u^(1/eta), redrawn while below dmin
      for (;;) {
        const double x = s.dmax * std::pow(rng.uniform(), 1.0 / s.eta);
        if (x >= s.dmin) return x;
      }
    case Family::D3:  // d = dmin (1 - u)^(-1/eta), redrawn while above dmax
      for (;;) {
        const double x = s.dmin * std::pow(rng.uniform_pos(), -1.0 / s.eta);
        if (x <= s.dmax) return x;
      }
    case Family::Mono: return s.diameter;
    case Family::Bidisperse: return rng.uniform() < p_large_ ? s.d_large : s.d_small;
    case Family::Lognormal:
    case Family::Gamma: return quantile(rng.uniform());
  }
  return 0.0;
}

long double Distribution::closed_moment(int k, double scale) const {
  const bool untruncated = lo_ == 0.0 && std::isinf(hi_);
  if (!untruncated) return std::numeric_limits<long double>::quiet_NaN();
  const long double kk = k;
  if (spec_.family == Family::Lognormal) {  // E[d^k] = exp(k mu + k^2 s^2 / 2)
    const long double mu = static_cast<long double>(ln_mu_) - std::log(static_cast<long double>(scale));
    const long double s2 = std::log1p(static_cast<long double>(spec_.cv) * spec_.cv);
    return std::exp(kk * mu + kk * kk * s2 / 2);
  }
  if (spec_.family == Family::Gamma) {  // E[d^k] = theta^k Gamma(a + k)/Gamma(a)
    const long double a = 1.0L / (static_cast<long double>(spec_.cv) * spec_.cv);
    const long double th = static_cast<long double>(spec_.mean) / scale / a;
    return std::pow(th, kk) * std::exp(std::lgamma(a + kk) - std::lgamma(a));
  }
  return std::numeric_limits<long double>::quiet_NaN();
}

std::vector<double> Distribution::atoms_d() const {
  if (spec_.family == Family::Mono) return {spec_.diameter};
  if (spec_.family == Family::Bidisperse) return {spec_.d_small, spec_.d_large};
  return {};
}

std::vector<double> Distribution::atoms_p() const {
  if (spec_.family == Family::Mono) return {1.0};
  if (spec_.family == Family::Bidisperse) return {1.0 - p_large_, p_large_};
  return {};
}

namespace {
// g(d) pdf(d) in the variable y = d/scale, so that the quadrature sees an O(1) interval whatever
// the units (QAGIU's map of [a, inf) onto (0, 1] assumes an O(1) scale).
struct Integrand {
  const Distribution* dist;
  const std::function<double(double)>* g;
  double scale;
};
double integrand(double y, void* p) {
  auto* in = static_cast<Integrand*>(p);
  const double x = y * in->scale;
  const double w = in->dist->pdf(x);
  return w == 0.0 ? 0.0 : (*in->g)(x) * w * in->scale;
}
struct WorkspaceDeleter {
  void operator()(gsl_integration_workspace* w) const { gsl_integration_workspace_free(w); }
};
}  // namespace

double Distribution::expect(const std::function<double(double)>& g) const {
  if (discrete()) {
    const auto d = atoms_d();
    const auto p = atoms_p();
    double s = 0;
    for (std::size_t i = 0; i < d.size(); ++i) s += p[i] * g(d[i]);
    return s;
  }
  gsl_set_error_handler_off();
  constexpr std::size_t kLimit = 2000;
  std::unique_ptr<gsl_integration_workspace, WorkspaceDeleter> ws(
      gsl_integration_workspace_alloc(kLimit));
  auto integrate = [&](gsl_function& F, double a, double b) {
    double r = 0, err = 0;
    int st = 0;
    for (double tol : {1e-12, 1e-10, 1e-8}) {
      st = std::isinf(b) ? gsl_integration_qagiu(&F, a, 0.0, tol, kLimit, ws.get(), &r, &err)
                         : gsl_integration_qags(&F, a, b, 0.0, tol, kLimit, ws.get(), &r, &err);
      if (st == GSL_SUCCESS) break;
    }
    // A relative tolerance cannot be met when the integral is (close to) zero, as for the third
    // central moment of a symmetric law; callers scale g to O(1), so accept a tiny absolute error.
    if (st != GSL_SUCCESS && !(std::fabs(err) <= 1e-13))
      throw RuntimeFailure(std::string("quadrature failed: ") + gsl_strerror(st));
    return r;
  };
  if (std::isfinite(hi_)) {
    // Bounded support: E[g(d)] = int_0^1 g(Q(u)) du over the quantile, which is smooth where the
    // density is singular (D1 with eta < 1) and avoids cancellation in d - dmin.
    struct Q {
      const Distribution* d;
      const std::function<double(double)>* g;
    } q{this, &g};
    gsl_function F{[](double u, void* p) {
                     auto* z = static_cast<Q*>(p);
                     return (*z->g)(z->d->quantile(u));
                   },
                   &q};
    double total = 0;
    for (auto [a, b] : {std::pair{0.0, 0.5}, {0.5, 0.9}, {0.9, 1.0}}) total += integrate(F, a, b);
    return total;
  }
  // Unbounded support (untruncated lognormal or gamma): integrate the density, with break points
  // at quantiles so that narrow and heavy-tailed laws are both resolved.
  const double scale = quantile(0.5);
  Integrand in{this, &g, scale};
  gsl_function F{&integrand, &in};
  std::vector<double> pts{lo_ / scale};
  for (double p : {1e-4, 1e-2, 0.1, 0.3, 0.5, 0.7, 0.9, 0.99, 0.9999}) {
    const double y = quantile(p) / scale;
    if (y > pts.back() * (1 + 1e-8)) pts.push_back(y);
  }
  double total = 0;
  for (std::size_t i = 0; i + 1 < pts.size(); ++i) total += integrate(F, pts[i], pts[i + 1]);
  return total + integrate(F, pts.back(), hi_);
}

double Distribution::quantile(double u) const {
  const auto& s = spec_;
  switch (s.family) {
    case Family::D1: return s.dmin + std::pow(u, 1.0 / s.eta) * (s.dmax - s.dmin);
    case Family::D2: {
      const double r = std::pow(s.dmin / s.dmax, s.eta);
      return std::clamp(s.dmax * std::pow(r + u * norm_, 1.0 / s.eta), lo_, hi_);
    }
    case Family::D3: return std::clamp(s.dmin * std::pow(1.0 - u * norm_, -1.0 / s.eta), lo_, hi_);
    case Family::Mono: return s.diameter;
    case Family::Bidisperse: return u < 1.0 - p_large_ ? s.d_small : s.d_large;
    case Family::Lognormal:
    case Family::Gamma: {
      // From the lower or the upper side, whichever keeps the digits in the tail.
      const double p = f_lo_ + u * norm_;
      double x;
      if (p < 0.5) {
        x = s.family == Family::Lognormal ? gsl_cdf_lognormal_Pinv(p, ln_mu_, ln_sigma_)
                                          : gsl_cdf_gamma_Pinv(p, g_shape_, g_scale_);
      } else {
        const double q = q_lo_ - u * norm_;
        x = s.family == Family::Lognormal ? gsl_cdf_lognormal_Qinv(q, ln_mu_, ln_sigma_)
                                          : gsl_cdf_gamma_Qinv(q, g_shape_, g_scale_);
      }
      return std::clamp(x, lo_, hi_);
    }
  }
  return 0.0;
}

}  // namespace polyshear::gsd

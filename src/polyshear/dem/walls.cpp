#include "polyshear/dem/walls.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "polyshear/core/errors.h"

namespace polyshear::dem {

Wall Wall::plane(double z0, int side) {
  Wall w;
  w.kind = Kind::kPlane;
  w.z_base = z0;
  w.side = side;
  return w;
}

Wall Wall::profile(double z_base, int side, double period, int n_periods, std::vector<double> px,
                   std::vector<double> ph) {
  if (px.size() < 2 || px.size() != ph.size() || period <= 0 || n_periods < 1)
    throw UsageError("wall profile: need >= 2 vertices, a positive period and >= 1 period");
  Wall w;
  w.kind = Kind::kProfile;
  w.z_base = z_base;
  w.side = side;
  w.period = period;
  w.n_periods = n_periods;
  w.px = std::move(px);
  w.ph = std::move(ph);
  const std::size_t n = w.px.size();
  w.convex.assign(n, 0);
  for (std::size_t v = 0; v < n; ++v) {
    // Previous and next vertex (periodic), in the grains' frame (height towards the grains).
    const std::size_t a = (v + n - 1) % n, c = (v + 1) % n;
    const double ax = w.px[a] - (v == 0 ? period : 0), ah = w.ph[a];
    const double cx = w.px[c] + (v == n - 1 ? period : 0), ch = w.ph[c];
    const double bx = w.px[v], bh = w.ph[v];
    const double cross = (bx - ax) * (ch - bh) - (bh - ah) * (cx - bx);
    w.convex[v] = cross < 0 ? 1 : 0;  // turning clockwise in (x, h): a peak seen from the grains
  }
  w.h_max = *std::max_element(w.ph.begin(), w.ph.end());
  return w;
}

Wall Wall::sawtooth(double z_base, int side, double tooth_length, double tooth_height, int n_teeth,
                    double apex_frac) {
  if (!(apex_frac > 0 && apex_frac <= 1)) throw UsageError("sawtooth apex fraction must be in (0, 1]");
  std::vector<double> px{0.0, apex_frac * tooth_length};
  std::vector<double> ph{0.0, tooth_height};
  if (apex_frac == 1.0) {  // vertical face: the apex and the next base share x
    px = {0.0, tooth_length * (1 - 1e-9)};
  }
  return profile(z_base, side, tooth_length, n_teeth, px, ph);
}

namespace {

// Features of period k (k may be any integer; the canonical id uses k mod n_periods) for a sphere
// centred at (u, hz) in the profile frame (u = x - x_offset, hz = height above the base towards
// the grains).
void features_of_period(const Wall& w, long k, double u, double hz, double r,
                        std::vector<WallTouch>& out) {
  const int n = static_cast<int>(w.px.size());
  // The canonical id of a feature found here (its period k mod n_periods; the two integer
  // divisions only for a feature found: most calls find none; sixteenth session).
  auto id = [&](int local) {
    const long kk = ((k % w.n_periods) + w.n_periods) % w.n_periods;
    return static_cast<int>(kk * w.features_per_period() + local);
  };
  const double x0 = static_cast<double>(k) * w.period;
  for (int s = 0; s < n; ++s) {  // segment s: vertex s -> vertex s+1 (next period for the last)
    const double ax = x0 + w.px[s], ah = w.ph[s];
    const double bx = (s + 1 < n) ? x0 + w.px[s + 1] : x0 + w.period + w.px[0];
    const double bh = (s + 1 < n) ? w.ph[s + 1] : w.ph[0];
    const double ex = bx - ax, eh = bh - ah;
    const double len2 = ex * ex + eh * eh;
    // Division-free rejections, exact: the centre behind the face (the sign of side_dist below),
    // or farther than r from the face's line (then also from the face; the margin covers rounding).
    const double cross = (u - ax) * (-eh) + (hz - ah) * ex;
    if (cross <= 0 || cross * cross >= (1 + 1e-6) * (r * r) * len2) continue;
    const double t = ((u - ax) * ex + (hz - ah) * eh) / len2;
    if (!(t > 0 && t < 1)) continue;  // the closest point is a vertex: not a face contact
    const double qx = ax + t * ex, qh = ah + t * eh;
    const double dx = qx - u, dh = qh - hz;
    // (The centre is on the grains' side of the face, whose outward normal is (-eh, ex) / len:
    // cross > 0 above.)
    const double d2 = dx * dx + dh * dh;
    if (d2 >= r * r) continue;
    const double d = std::sqrt(d2);
    out.push_back({id(s), r - d, dx / d, dh / d, d});
  }
  for (int v = 0; v < n; ++v) {
    if (!w.convex[v]) continue;
    const double dx = x0 + w.px[v] - u, dh = w.ph[v] - hz;
    const double d2 = dx * dx + dh * dh;
    if (d2 >= r * r || d2 == 0) continue;
    // Only when the closest point of both adjacent faces is this vertex (outside both face strips).
    const int a = (v + n - 1) % n, c = (v + 1) % n;
    const double ax = x0 + w.px[a] - (v == 0 ? w.period : 0), ah = w.ph[a];
    const double cx = x0 + w.px[c] + (v == n - 1 ? w.period : 0), ch = w.ph[c];
    const double vx = x0 + w.px[v], vh = w.ph[v];
    const double t_in = ((u - vx) * (vx - ax) + (hz - vh) * (vh - ah));    // >= 0: beyond the end of face a
    const double t_out = ((u - vx) * (cx - vx) + (hz - vh) * (ch - vh));  // <= 0: before face c
    if (t_in < 0 || t_out > 0) continue;
    const double d = std::sqrt(d2);
    out.push_back({id(n + v), r - d, dx / d, dh / d, d});
  }
}

void to_world(const Wall& w, std::vector<WallTouch>& out, std::size_t from) {
  // Heights were measured towards the grains: flip the z component for a wall facing down.
  for (std::size_t q = from; q < out.size(); ++q) out[q].nz *= w.side;
  // By feature id (unique): an insertion sort, the lists are a few features long (std::sort's
  // call cost more than the sorting; sixteenth session).
  for (std::size_t q = from + 1; q < out.size(); ++q) {
    const WallTouch t = out[q];
    std::size_t e = q;
    for (; e > from && out[e - 1].feature > t.feature; --e) out[e] = out[e - 1];
    out[e] = t;
  }
}

}  // namespace

void touching_features(const Wall& w, double x, double z, double r, double lx,
                       std::vector<WallTouch>& out) {
  const std::size_t from = out.size();
  const double hz = w.side * (z - w.z_base);
  if (w.kind == Wall::Kind::kPlane) {
    if (hz < r) out.push_back({0, r - hz, 0.0, -static_cast<double>(w.side), hz});
    return;
  }
  if (hz - r >= w.h_max) return;
  double u = x - w.x_offset;
  // (Without the division well inside [0, lx), where it leaves u unchanged: Box::wrap1's test.)
  if (!(u >= 0 && u < 0.999999 * lx)) u -= lx * std::floor(u / lx);
  const long k0 = static_cast<long>(std::floor((u - r) / w.period));
  const long k1 = static_cast<long>(std::floor((u + r) / w.period));
  for (long k = k0; k <= k1; ++k) features_of_period(w, k, u, hz, r, out);
  to_world(w, out, from);
}

void touching_features_brute_force(const Wall& w, double x, double z, double r, double lx,
                                   std::vector<WallTouch>& out) {
  const std::size_t from = out.size();
  const double hz = w.side * (z - w.z_base);
  if (w.kind == Wall::Kind::kPlane) {
    if (hz < r) out.push_back({0, r - hz, 0.0, -static_cast<double>(w.side), hz});
    return;
  }
  const double u0 = x - w.x_offset;
  for (int img = -3; img <= 3; ++img) {  // any image of the sphere, every tooth of the box
    const double u = u0 + img * lx;
    for (long k = 0; k < w.n_periods; ++k) features_of_period(w, k, u, hz, r, out);
  }
  to_world(w, out, from);
}

}  // namespace polyshear::dem

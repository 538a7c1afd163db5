#pragma once
/// Size scales of a diameter table shared by the scenes (sums in table order, so every scene gets
/// bitwise the same values).
#include <numbers>
#include <vector>

namespace polyshear::scene {

/// Volume of a sphere of diameter d (m^3).
inline double volume_of(double d) { return std::numbers::pi / 6 * d * d * d; }

/// Total grain volume sum(V) (m^3).
inline double solid_volume(const std::vector<double>& d) {
  double v = 0;
  for (double x : d) v += volume_of(x);
  return v;
}

/// Volume-weighted mean diameter d_aw = sum(d V)/sum(V) (m), the length of I_cw and kappa.
inline double volume_weighted_diameter(const std::vector<double>& d) {
  double sv = 0, sdv = 0;
  for (double x : d) sv += volume_of(x), sdv += x * volume_of(x);
  return sdv / sv;
}

}  // namespace polyshear::scene

#pragma once
/// The grain-size-distribution parameter flags, shared by every tool that takes a law on the
/// command line (gsd-gen, rcp-estimate), so that names, units and ranges read the same everywhere.
/// Which flags belong to which --dist is checked by gsd::Distribution::make.
#include <CLI/CLI.hpp>
#include <vector>

#include "polyshear/gsd/distribution.h"

namespace polyshear::tools {

/// sampled_only: the tool takes D1-D3 only as a sample (rcp-estimate), which --eta's help says.
/// Returns the options added (e.g. to refuse them where a table gives the diameters).
inline std::vector<CLI::Option*> add_gsd_parameter_flags(CLI::App& app, gsd::GsdSpec& spec, bool sampled_only = false) {
  return {
      app.add_option("--eta", spec.eta,
                     sampled_only ? "exponent of D1, D2, D3, in (0, 100]; those laws need a sample here: "
                                    "gsd-gen --dist D3 ... | rcp-estimate -"
                                  : "exponent of D1, D2, D3, in (0, 100]"),
      app.add_option("--dmin", spec.dmin, "smallest diameter (m); truncation for lognormal/gamma"),
      app.add_option("--dmax", spec.dmax, "largest diameter (m); truncation for lognormal/gamma"),
      app.add_option("--diameter", spec.diameter, "mono: the diameter (m)"),
      app.add_option("--d-small", spec.d_small, "bidisperse: small diameter (m)"),
      app.add_option("--d-large", spec.d_large, "bidisperse: large diameter (m)"),
      app.add_option("--number-frac-large", spec.number_frac_large,
                     "bidisperse: number fraction of large grains, in (0, 1)"),
      app.add_option("--volume-frac-large", spec.volume_frac_large,
                     "bidisperse: solid-volume fraction of large grains, in (0, 1)"),
      app.add_option("--mean", spec.mean, "lognormal/gamma: number mean of d of the untruncated law (m)"),
      app.add_option("--cv", spec.cv, "lognormal/gamma: sd(d)/mean of the untruncated law, in (0, 3]"),
  };
}

}  // namespace polyshear::tools

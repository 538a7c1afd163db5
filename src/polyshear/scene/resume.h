#pragma once
/// What a resumed run may change (docs/shear-sim.md, "Checkpoints, resume and extension"), shared
/// by the scenes (ShearCell, LeBox): a longer --strain, and at the start of the shear a different
/// --dt-frac. Everything else comes from the checkpoint.
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "polyshear/scene/measure_api.h"

namespace polyshear::scene {

struct ShearCellConfig;

/// Shear steps of `strain` at `dgamma` strain per step: llround(strain/dgamma), at least 1.
std::int64_t strain_steps(double strain, double dgamma);

/// Throws UsageError (exit 2) unless a run can be extended to `new_strain` (total_steps steps):
/// it must count strain, not --steps (steps >= 0), and, once shearing (`sheared`), go beyond the
/// `strain_done` of its `steps_done` steps.
void check_extension(std::int64_t steps, bool sheared, double strain_done, double new_strain,
                     std::int64_t total_steps, std::int64_t steps_done);

/// The shear steps of a run extended to `strain` (dgamma strain per step), after
/// check_extension() and `validate` (the scene's validate()) of cfg with the new strain.
template <class Config, class Validate>
std::int64_t extended_total_steps(const Config& cfg, double strain, double dgamma, bool sheared,
                                  double strain_done, std::int64_t steps_done, Validate validate) {
  const std::int64_t total = strain_steps(strain, dgamma);
  check_extension(cfg.steps, sheared, strain_done, strain, total, steps_done);
  Config c = cfg;
  c.strain = strain;
  validate(c);
  return total;
}

/// Throws UsageError (exit 2) unless the time step may change now: only at the start of the shear
/// (`at_shear_start`: a --save-compacted checkpoint); the message says where the checkpoint is.
void check_dt_change(bool at_shear_start, bool compacting, double strain_done);

/// Records a change made on --resume in the run's attribute "resume_changes" (flags, appended).
void note_resume_change(rw::RunWriter &w, const std::string &flags);

/// The flags of a `--resume` command line (`given(flag)`: the flag was on it) whose value in
/// `asked` differs from the checkpoint's `restored` configuration: flags that set the model, the
/// cell or the output (--mu, --en, --kappa, --lx, --output-every, --seed, ...; not --strain and
/// --dt-frac, which a resume may change, nor --diameters). They are ignored, the checkpoint's
/// values being used; shear-sim warns about each. Equal values (a script repeating its whole
/// command line) are not listed.
std::vector<std::string> ignored_on_resume(const ShearCellConfig &asked, const ShearCellConfig &restored,
                                           const std::function<bool(const std::string &)> &given);

} // namespace polyshear::scene

#include "polyshear/scene/resume.h"

#include <algorithm>
#include <cmath>

#include "polyshear/core/errors.h"
#include "polyshear/io/tsv.h"
#include "polyshear/scene/shear_cell.h"

namespace polyshear::scene {

namespace {
std::string num(double x) { return io::format_number(x); }
} // namespace

std::int64_t strain_steps(double strain, double dgamma) {
  return std::max<std::int64_t>(1, std::llround(strain / dgamma));
}

void check_extension(std::int64_t steps, bool sheared, double strain_done, double new_strain,
                     std::int64_t total_steps, std::int64_t steps_done) {
  if (steps >= 0)
    throw UsageError("--strain with --resume: this run counts --steps (" + std::to_string(steps) +
                     ", a benchmark run) and cannot be given a strain");
  if (sheared && total_steps <= steps_done)
    throw UsageError("--strain with --resume: must exceed the strain already run, " +
                     num(strain_done) + ", got " + num(new_strain));
}

void check_dt_change(bool at_shear_start, bool compacting, double strain_done) {
  if (at_shear_start)
    return;
  throw UsageError(
      std::string("--dt-frac with --resume: only for a checkpoint of the start of the shear "
                  "(written by --save-compacted); this one is ") +
      (compacting ? "in the compaction" : "at strain " + num(strain_done)));
}

void note_resume_change(rw::RunWriter &w, const std::string &flags) {
  std::string text;
  for (const auto &a : w.state().attributes)
    if (a.name == "resume_changes" && a.is_string)
      text = a.text + " ";
  w.set_attribute("resume_changes", text + flags);
}

std::vector<std::string> ignored_on_resume(const ShearCellConfig &asked, const ShearCellConfig &restored,
                                           const std::function<bool(const std::string &)> &given) {
  using C = ShearCellConfig;
  static const std::pair<const char *, double C::*> numbers[] = {
      {"--density", &C::density},         {"--en", &C::en},
      {"--kt-ratio", &C::kt_ratio},       {"--mu", &C::mu},
      {"--kn", &C::kn},                   {"--kappa", &C::kappa},
      {"--pressure", &C::pressure},       {"--rate", &C::rate},
      {"--lx", &C::lx},                   {"--ly", &C::ly},
      {"--tooth-length", &C::tooth_length}, {"--tooth-height", &C::tooth_height},
      {"--tooth-apex", &C::tooth_apex},   {"--output-every", &C::output_every},
      {"--margin", &C::margin},           {"--skin", &C::skin},
      {"--servo-tau", &C::servo_tau},     {"--phi-init", &C::phi_init}};
  std::vector<std::string> out;
  for (const auto &[flag, member] : numbers)
    if (given(flag) && !(asked.*member == restored.*member)) out.emplace_back(flag);
  if (given("--steps") && asked.steps != restored.steps) out.emplace_back("--steps");
  if (given("--seed") && asked.seed != restored.seed) out.emplace_back("--seed");
  if (given("--run-id") && asked.run_id != restored.run_id) out.emplace_back("--run-id");
  if (given("--no-slip-compensation") && restored.slip_compensation) out.emplace_back("--no-slip-compensation");
  return out;
}

} // namespace polyshear::scene

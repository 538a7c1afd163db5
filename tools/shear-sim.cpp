// shear-sim: DEM of polydisperse frictional spheres sheared between two sawtooth plates at
// constant pressure and shear rate (the paper's simulations). Thin main: parse the flags, build the
// scene, run it with signal and checkpoint handling, write run.h5 and/or the series TSV.
#include <chrono>
#include <cstdio>
#include <csignal>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <memory>
#include <sstream>
#include <unistd.h>

#ifdef POLYSHEAR_HAVE_OPENMP
#include <omp.h>
#endif

#include "polyshear/io/atomic_file.h"
#include "polyshear/io/tsv.h"
#include "polyshear/scene/le_box.h"
#include "polyshear/scene/resume.h"
#include "polyshear/scene/shear_cell.h"
#include "tool_main.h"

using namespace polyshear;

namespace {

volatile std::sig_atomic_t g_signal = 0;
extern "C" void on_signal(int s) { g_signal = s; }

/// Contacts per particle: 2 per grain-grain contact plus 1 per wall contact, over the grains.
double contacts_per_particle(const dem::System& sys) {
  const dem::System::ContactCount c = sys.contact_count();
  const double n = 2 * double(c.pairs) + double(c.walls);
  return n / std::max<double>(1, double(sys.p.size()));
}

template <class Scene>
void write_checkpoint(const Scene& cell, const std::string& path) {
  io::AtomicFile f(path);
  cell.save(f.stream());
  if (!f.stream()) throw RuntimeFailure("cannot write checkpoint " + path);
  f.commit();
}

/// What the run loop needs from the command line (both scenes).
struct DriveOptions {
  int threads = 1;
  bool tsv = false, quiet = false;
  double checkpoint_every = 600;
  long long stop_after = 0;
  std::string output, checkpoint, save_compacted;
};

/// Runs a scene (scene::ShearCell or scene::LeBox) with progress, checkpoints, signals and the
/// final output; returns the exit status.
template <class Scene>
int drive(Scene& cell, const DriveOptions& opt) {
  const int threads = opt.threads;
  const bool tsv = opt.tsv, quiet = opt.quiet;
  const double checkpoint_every = opt.checkpoint_every;
  const long long stop_after = opt.stop_after;
  const std::string &output = opt.output, &checkpoint = opt.checkpoint, &save_compacted = opt.save_compacted;
  cell.set_threads(threads);
  scene::rw::SeriesTsvWriter tsv_out(std::cout);
  if (tsv) tsv_out.write_all(cell.writer().state());
  using clock = std::chrono::steady_clock;
  const auto t0 = clock::now();
  auto last_ckpt = t0, last_progress = t0;
  const std::int64_t steps0 = cell.steps_total();
  const std::int64_t rebuilds0 = cell.system().rebuilds;

  scene::RunHooks hooks;
  if (tsv) hooks.on_row = [&](const scene::rw::SeriesRow& r) { tsv_out.write_row(r); };
  // Shear-phase bookkeeping for the summary (benchmarks time the shear phase only).
  bool shear_seen = false;
  clock::time_point t_shear;
  std::int64_t steps_shear0 = 0, rebuilds_shear0 = 0;
  dem::StepTimes times_shear0;
  double measure_shear0 = 0;
  hooks.stop_requested = [&] {
    if (!shear_seen && cell.phase() != Scene::Phase::kCompaction) {
      shear_seen = true;
      steps_shear0 = cell.steps_total(), rebuilds_shear0 = cell.system().rebuilds;
      if (!save_compacted.empty()) write_checkpoint(cell, save_compacted);
      t_shear = clock::now();
      times_shear0 = cell.system().timing, measure_shear0 = cell.measure_seconds();
    }
    if (stop_after > 0 && cell.steps_total() >= stop_after && g_signal == 0) g_signal = SIGTERM;
    return g_signal != 0;
  };
  if (!checkpoint.empty()) {
    hooks.checkpoint_due = [&] {
      if (cell.steps_total() % 256 != 0) return false;
      return std::chrono::duration<double>(clock::now() - last_ckpt).count() >= checkpoint_every;
    };
    hooks.write_checkpoint = [&] {
      write_checkpoint(cell, checkpoint);
      last_ckpt = clock::now();
    };
  }
  double f0 = -1, tf0 = 0;  // shear fraction and time at the first shear progress line (ETA)
  if (!quiet)
    hooks.progress = [&](const std::string& msg) {
      const auto now = clock::now();
      if (msg.rfind("compaction done", 0) != 0 && std::chrono::duration<double>(now - last_progress).count() < 5)
        return;
      last_progress = now;
      const double el = std::chrono::duration<double>(now - t0).count();
      const double ps = double(cell.steps_total() - steps0) * double(cell.system().p.size()) / std::max(el, 1e-9);
      std::string eta;
      const double f = cell.shear_fraction();
      if (f > 0) {
        if (f0 < 0) f0 = f, tf0 = el;
        if (f > f0 && el > tf0) {
          char b[64];
          std::snprintf(b, sizeof b, ", ETA %.0f s", (1 - f) * (el - tf0) / (f - f0));
          eta = b;
        }
      }
      std::cerr << "shear-sim: " << msg << "  [" << io::format_number(ps) << " particle-steps/s" << eta << "]\n";
    };

  auto summary = [&](const char* how) {
    const double el = std::chrono::duration<double>(clock::now() - t0).count();
    const std::int64_t ns = cell.steps_total() - steps0;
    const double ps = double(ns) * double(cell.system().p.size()) / std::max(el, 1e-9);
    std::cerr << "shear-sim: " << how << ": " << cell.steps_total() << " steps (" << ns
              << " in this process), " << io::format_number(ps) << " particle-steps/s, "
              << (cell.system().rebuilds - rebuilds0) << " neighbour rebuilds, "
              << cell.system().p.size() << " particles, " << io::format_number(el) << " s";
    if (shear_seen) {
      // Shear phase only: throughput, pair-list and contact counts per particle, time split (%).
      const auto& sys = cell.system();
      const double ts = std::chrono::duration<double>(clock::now() - t_shear).count();
      const std::int64_t nss = cell.steps_total() - steps_shear0;
      const double np = double(sys.p.size());
      const dem::StepTimes& a = sys.timing;
      const double tn = a.neighbor - times_shear0.neighbor, tp = a.pairs - times_shear0.pairs;
      const double tw = a.walls - times_shear0.walls, ti = a.integrate - times_shear0.integrate;
      const double tm = cell.measure_seconds() - measure_shear0;
      const double pct = 100 / std::max(ts, 1e-12);
      char b[512];
      std::snprintf(b, sizeof b,
                    "; shear: %lld steps, %.4g particle-steps/s, %.4g ns/particle-step, %lld rebuilds, "
                    "%.4g neighbours/particle, %.4g contacts/particle; split %%: neighbour %.1f "
                    "pairs %.1f walls %.1f integrate %.1f measure %.1f other %.1f",
                    static_cast<long long>(nss), double(nss) * np / std::max(ts, 1e-12),
                    1e9 * ts / std::max(double(nss) * np, 1.0),
                    static_cast<long long>(sys.rebuilds - rebuilds_shear0), 2.0 * double(sys.n_pairs()) / np,
                    contacts_per_particle(sys), tn * pct, tp * pct, tw * pct, ti * pct,
                    tm * pct, (ts - tn - tp - tw - ti - tm) * pct);
      std::cerr << b;
    }
    // The fingerprint of the final state (System::state_fingerprint: equal = the same bits).
    char fp[40];
    std::snprintf(fp, sizeof fp, "; state %016llx", static_cast<unsigned long long>(cell.system().state_fingerprint()));
    std::cerr << fp << "\n";
  };
  bool done = false;
  try {
    done = cell.run(hooks);
  } catch (const RuntimeFailure&) {
    summary("failed");  // the error itself follows (the last checkpoint, if any, is kept)
    throw;
  }
  if (!done) {
    const int sig = g_signal;
    // The series on stdout is cut short: say so after its rows, so that steady-extract refuses it
    // (a pipe without pipefail would otherwise pass it on as a whole run).
    if (tsv)
      std::cout << "# stopped: signal " << sig << " at step " << cell.steps_total() << ", strain "
                << io::format_number(cell.strain()) << (checkpoint.empty() ? "" : " (checkpoint " + checkpoint + ")")
                << "; the series is cut short\n"
                << std::flush;
    if (!checkpoint.empty()) {
      write_checkpoint(cell, checkpoint);
      std::cerr << "shear-sim: signal " << sig << ": checkpoint written to " << checkpoint << "\n";
    } else {
      std::cerr << "shear-sim: signal " << sig << ": no --checkpoint or -o given, state not saved\n";
    }
    summary("interrupted");
    return 128 + sig;
  }
  if (!output.empty()) cell.writer().finish(output, io::particle_state_of(cell.system().particles()));
  // The final state too, so that `--resume CHECKPOINT --strain S` can extend a finished run.
  if (!checkpoint.empty()) write_checkpoint(cell, checkpoint);
  summary("done");
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{
      "DEM of frictional spheres sheared between two sawtooth plates (periodic in x and y) at\n"
      "constant normal pressure and shear rate (docs/shear-sim.md). Linear spring-dashpot normal\n"
      "force, Coulomb-capped tangential spring with history, velocity Verlet, no gravity.\n"
      "The grains are compacted under --pressure first; the strain counts from the end of\n"
      "compaction. Output: run.h5 (-o) and/or the scalar series as TSV on stdout (--tsv).\n"
      "Defaults relative to the grains: --lx --ly 5 d_max, --tooth-length d_max, --tooth-height\n"
      "d_max, --margin d_max, --kappa 1e4, skin 0.1 d_min.\n"
      "--scene le: instead, a wall-free triply periodic Lees-Edwards cube at constant volume\n"
      "(--phi, --rate, --kn required; docs/shear-sim.md, \"Lees-Edwards box\").",
      "shear-sim"};
  app.footer(
      "Examples:\n"
      "  gsd-gen --dist D3 --eta 2 --dmin 0.0316 --dmax 0.1 -n 600 --seed 1 \\\n"
      "    | shear-sim --diameters - --pressure 1000 --rate 0.5 --kappa 1e4 --strain 5 -o run.h5\n"
      "  gsd-gen --dist mono --diameter 0.02 -n 1000 \\\n"
      "    | shear-sim --diameters - --scene le --phi 0.585 --rate 1.6 --kn 2e4 --strain 8 --tsv > le.tsv\n"
      "  shear-sim --resume run.h5.ckpt --strain 10 -o run10.h5    (continue a run to strain 10)\n");
  tools::add_version_flag(app);
  scene::ShearCellConfig cfg;
  std::string diameters, output, checkpoint, resume, save_compacted;
  bool tsv = false, quiet = false, any_version = false;
  int threads = 1;
  double checkpoint_every = 600;
  long long steps = -1, stop_after = 0;
  app.add_option("--diameters", diameters, "diameter table (gsd-gen output, column d, m); '-' = stdin");
  app.add_option("--density", cfg.density, "grain density (kg/m^3), > 0")->capture_default_str();
  app.add_option("--en", cfg.en, "normal restitution coefficient, (0, 1]")->capture_default_str();
  app.add_option("--kt-ratio", cfg.kt_ratio, "tangential/normal stiffness kt/kn, (0, 10] (default 2/7)");
  app.add_option("--mu", cfg.mu, "particle friction mu_p: 0 or [1e-4, 10]")->capture_default_str();
  app.add_option("--kn", cfg.kn, "normal stiffness (N/m), > 0; excludes --kappa");
  app.add_option("--kappa", cfg.kappa,
                 "stiffness number kn/(pressure d_aw), [10, 1e9] (default 1e4); refused when the static overlap "
                 "estimate 7 (d_max/d_aw)(d_max/d_min)/kappa exceeds 0.25 (docs/extremes.md, bound 6)");
  app.add_option("--dt-frac", cfg.dt_frac, "time step / smallest-pair contact time, (0, bound]: the smaller of the Verlet bound (~0.25) and the dashpot bound (0.022 at en 0.05, 0.085 at en 0.5); a larger value is refused, naming the bound")
      ->capture_default_str();
  app.add_option("--pressure", cfg.pressure, "target normal stress on the top plate (Pa), required; --scene le: optional, sigma_zz held by the box height");
  app.add_option("--rate", cfg.rate,
                 "shear rate (1/s), required; at constant pressure refused above the kinetic-theory bound "
                 "I_cw <= I_max(e_n, mu_p), where no steady state exists (docs/extremes.md, bound 5)");
  std::string scene_name = "cell";
  double phi = scene::kUnset;
  app.add_option("--scene", scene_name, "cell: the sawtooth shear cell; le: periodic Lees-Edwards box")
      ->capture_default_str();
  app.add_option("--phi", phi, "--scene le only: imposed solid fraction, (--phi-init, 0.74), required");
  long long compress_steps = scene::kCompressionSteps;
  app.add_option("--compress-steps", compress_steps,
                 "--scene le only: time steps of the isotropic compression to --phi, [1, 1e9]")
      ->capture_default_str();
  int compress_stages = 0;
  app.add_option("--compress-stages", compress_stages,
                 "--scene le only: 0 = one linear compression ramp; N in [1, 1000] = the LAMMPS anchor's "
                 "quasi-static way: a fast ramp to 70 % of the way in solid fraction in the first 20 % of "
                 "--compress-steps, then N equal steps of solid fraction, each half ramp, half hold")
      ->capture_default_str();
  app.add_option("--lx", cfg.lx, "box length in the flow direction x (m); default 5 d_max");
  app.add_option("--ly", cfg.ly, "box length in the vorticity direction y (m); default 5 d_max");
  app.add_option("--tooth-length", cfg.tooth_length, "tooth length (m), rounded so lx holds whole teeth; default d_max");
  app.add_option("--tooth-height", cfg.tooth_height, "tooth height (m); default d_max");
  app.add_option("--tooth-apex", cfg.tooth_apex, "apex position / tooth length, (0, 1] (0.5 symmetric, 1 saw)")
      ->capture_default_str();
  app.add_option("--strain", cfg.strain, "shear strain to run after compaction, (0, 1e6]");
  app.add_option("--steps", steps, "shear time steps to run after compaction, [1, 1e12]: instead of --strain (fixed-length benchmarks)");
  app.add_option("--output-every", cfg.output_every, "strain between output rows, (0, 1e6]")->capture_default_str();
  app.add_option("--margin", cfg.margin, "measuring slab margin from the tooth tips (m), [0, 100 d_max]; default d_max");
  app.add_option("--skin", cfg.skin, "neighbour-list skin (m), (0, d_max]; default 0.1 d_min");
  app.add_option("--servo-tau", cfg.servo_tau, "servo time constant (s); default see docs/shear-sim.md");
  app.add_option("--phi-init", cfg.phi_init, "solid fraction of the dilute initial column, [0.01, 0.35]")
      ->capture_default_str();
  app.add_option("--seed", cfg.seed, "random seed of the initial placement, [0, 2^64)")
      ->capture_default_str()
      ->check(CLI::NonNegativeNumber);
  app.add_option("--run-id", cfg.run_id, "run identifier stored in the output (default: output file name)");
  app.add_option("-o,--output", output, "run.h5 output file (written atomically at the end)");
  bool no_slip = false;
  app.add_flag("--no-slip-compensation", no_slip,
               "move the top plate at exactly rate H(t) instead of adapting its speed so that the bulk "
               "shear rate equals --rate (docs/shear-sim.md, slip compensation)");
  app.add_flag("--tsv", tsv, "write the scalar series as TSV to stdout, one row per output time");
  app.add_flag("--quiet", quiet, "no progress lines on stderr (the final summary line stays: steps, particle-steps/s, rebuilds, the time split and, last, \"state H\", a fingerprint of the final state: equal H = the same bits)");
  app.add_option("--threads", threads, "threads, [1, 1024] (results do not depend on it; the time step uses at most 2)")->capture_default_str();
  app.add_option("--checkpoint", checkpoint, "checkpoint file (default with -o: OUTPUT.ckpt), written atomically, also at the end");
  app.add_option("--checkpoint-every", checkpoint_every, "seconds of wall time between checkpoints, (0, 1e9]")
      ->capture_default_str();
  app.add_option("--stop-after-steps", stop_after,
                 "testing aid: behave as if SIGTERM arrived after this many steps in total");
  app.add_option("--save-compacted", save_compacted,
                 "write a checkpoint here when the shear phase starts, then continue (benchmarks; time-step "
                 "twins: --resume it with another --dt-frac)");
  app.add_flag("--any-version", any_version,
               "benchmark aid: --resume a checkpoint written by another build (same layout)");
  app.add_option("--resume", resume,
                 "continue the run saved in this checkpoint with its parameters; only --strain (a longer run, also "
                 "of a finished run: its final checkpoint) and, at the start of the shear (a --save-compacted "
                 "checkpoint), --dt-frac may change");

  return tools::run_tool(app, argc, argv, [&]() -> int {
    std::signal(SIGINT, on_signal);
    std::signal(SIGTERM, on_signal);
    if (threads < 1 || threads > 1024) throw UsageError("--threads: must be in [1, 1024], got " + std::to_string(threads));
    if (app.count("--steps") > 0 && (steps < 1 || steps > 1000000000000LL))
      throw UsageError("--steps: must be in [1, 1e12], got " + std::to_string(steps));
    if (app.count("--stop-after-steps") > 0 && stop_after < 1)
      throw UsageError("--stop-after-steps: must be >= 1, got " + std::to_string(stop_after));
    if (!(checkpoint_every > 0 && checkpoint_every <= 1e9))
      throw UsageError("--checkpoint-every: must be in (0, 1e9] s, got " + io::format_number(checkpoint_every));
#ifdef POLYSHEAR_HAVE_OPENMP
    omp_set_num_threads(threads);
#endif
    if (checkpoint.empty() && !output.empty()) checkpoint = output + ".ckpt";
    // Every file the run will write, checked before the first step: a missing or read-only
    // directory would otherwise be found only when the run ends (and lose it).
    const std::pair<const char*, const std::string*> files[] = {
        {"-o", &output}, {"--checkpoint", &checkpoint}, {"--save-compacted", &save_compacted}};
    for (const auto& [flag, file] : files) {
      const std::string& path = *file;
      if (path.empty()) continue;
      const std::filesystem::path dir = std::filesystem::path(path).parent_path();
      const std::string d = dir.empty() ? "." : dir.string();
      if (!std::filesystem::is_directory(d))
        throw UsageError(std::string(flag) + " " + path + ": the directory " + d + " does not exist");
      if (::access(d.c_str(), W_OK) != 0)
        throw UsageError(std::string(flag) + " " + path + ": the directory " + d + " is not writable");
    }
    if (output.empty() && !tsv && checkpoint.empty() && save_compacted.empty())
      std::cerr << "shear-sim: warning: neither -o, --tsv nor --checkpoint: the run writes no results "
                   "(only the summary line on stderr)\n";
    if (scene_name != "cell" && scene_name != "le")
      throw UsageError("--scene: must be cell or le, got '" + scene_name + "'");
    bool scene_le = scene_name == "le";
    const DriveOptions opt{threads, tsv, quiet, checkpoint_every, stop_after, output, checkpoint, save_compacted};
    std::unique_ptr<scene::ShearCell> cell;
    std::unique_ptr<scene::LeBox> le;
    const auto warn = [](const std::vector<std::string>& ws) {
      for (const auto& w : ws) std::cerr << "shear-sim: warning: " << w << "\n";
    };
    if (!resume.empty()) {
      std::ifstream in(resume, std::ios::binary);
      if (!in) throw UsageError("--resume: cannot open " + resume);
      // (a file that is not a whole checkpoint of this layout is bad input: exit 2)
      try {
        scene_le = scene::LeBox::is_checkpoint(in);
        if (scene_le) le = std::make_unique<scene::LeBox>(scene::LeBox::restore(in, any_version));
        else cell = std::make_unique<scene::ShearCell>(scene::ShearCell::restore(in, any_version));
      } catch (const RuntimeFailure& e) {
        throw UsageError("--resume " + resume + ": " + e.what());
      }
      // What a resumed run may change (docs/shear-sim.md): the time step at the start of the
      // shear, then the run length. Equal values (a script that repeats its flags) change nothing.
      const auto resumed = [&](auto& scene) {
        if (app.count("--dt-frac") > 0) scene.set_dt_frac(cfg.dt_frac);
        if (app.count("--strain") > 0) scene.extend_strain(cfg.strain);
      };
      if (scene_le) resumed(*le);
      else resumed(*cell);
      if (!scene_le) {
        cfg.steps = steps;
        const auto ignored = scene::ignored_on_resume(cfg, cell->config(),
                                                      [&](const std::string &f) { return app.count(f) > 0; });
        if (!ignored.empty()) {
          std::string list;
          for (const auto &f : ignored) list += (list.empty() ? "" : ", ") + f;
          warn({list + ": ignored with --resume, the checkpoint's values differ and are kept (only --strain and, "
                       "at the start of the shear, --dt-frac may change; docs/shear-sim.md)"});
        }
      }
    } else if (scene_le) {
      for (const char* f : {"--kappa", "--lx", "--ly", "--tooth-length", "--tooth-height",
                            "--tooth-apex", "--margin", "--servo-tau", "--no-slip-compensation"})
        if (app.count(f) > 0)
          throw UsageError(std::string(f) + ": not used by --scene le (a wall-free cube at constant volume; "
                                            "give --phi, --rate, --kn and optionally --pressure)");
      if (diameters.empty()) throw UsageError("--diameters: required (a gsd-gen table, or '-' for stdin)");
      scene::ShearCellConfig tab;
      scene::read_diameters(diameters, tab);
      scene::LeBoxConfig c;
      c.diameters = tab.diameters, c.dist = tab.dist, c.eta = tab.eta, c.dmin = tab.dmin, c.dmax = tab.dmax;
      c.density = cfg.density, c.en = cfg.en, c.kt_ratio = cfg.kt_ratio, c.mu = cfg.mu, c.kn = cfg.kn;
      c.pressure = cfg.pressure;
      c.dt_frac = cfg.dt_frac, c.phi = phi, c.rate = cfg.rate, c.strain = cfg.strain, c.steps = steps;
      c.output_every = cfg.output_every, c.seed = cfg.seed, c.skin = cfg.skin, c.phi_init = cfg.phi_init;
      c.compress_steps = compress_steps;
      c.compress_stages = compress_stages;
      c.command = io::quote_command_line(argc, argv);
      c.run_id = !cfg.run_id.empty() ? cfg.run_id : output.empty() ? "shear-sim" : output;
      le = std::make_unique<scene::LeBox>(c);
      warn(scene::warnings(c));
    } else {
      for (const char* f : {"--phi", "--compress-steps", "--compress-stages"})
        if (app.count(f) > 0) throw UsageError(std::string(f) + ": only with --scene le (the cell imposes --pressure)");
      if (diameters.empty()) throw UsageError("--diameters: required (a gsd-gen table, or '-' for stdin)");
      cfg.steps = steps;
      cfg.slip_compensation = !no_slip;
      scene::read_diameters(diameters, cfg);
      cfg.command = io::quote_command_line(argc, argv);
      if (cfg.run_id.empty()) cfg.run_id = output.empty() ? "shear-sim" : output;
      cell = std::make_unique<scene::ShearCell>(cfg);
      warn(scene::warnings(cfg));
    }
    if (scene_le) return drive(*le, opt);
    return drive(*cell, opt);
  });
}

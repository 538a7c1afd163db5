// list-check: runs a shear-sim scene (the Lees-Edwards box, with or without its barostat, or the
// sawtooth cell) on a diameter table and checks, by brute force over every pair of grains, that
// every pair that overlaps is in the Verlet list: after each run of the scene's steps (every step
// of the compression, every run of at most 64 steps in the shear; only every EVERY-th of them
// with --every). A pair that touches unlisted exerts no force, so the two grains pass into each
// other; the run's own checks see it only when a later rebuild lists them deep in (the two lost
// pairs found and fixed in the twenty-fourth session, docs/performance.md). O(N^2) per check:
// for boxes of a few thousand grains. validation/run-list-check.sh runs the matrix.
//
//   cmake --build build --target list-check
//   build/bin/list-check le DIAMETERS [--strain S] [--threads T] [--every K]
//
// Exit 0: no pair missed; 1: a pair missed (its grains, radii, overlap and step on stdout) or
// the run failed; 2: bad input.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <iostream>
#include <string>
#include <vector>

#include "polyshear/core/errors.h"
#include "polyshear/dem/system.h"
#include "polyshear/scene/le_box.h"
#include "polyshear/scene/shear_cell.h"

using namespace polyshear;

namespace {

int usage(const std::string& msg, std::FILE* out = stderr) {
  std::fprintf(out,
               "list-check: %s\n"
               "usage: list-check SCENE DIAMETERS [--strain S] [--threads T] [--every K]\n"
               "  SCENE      le (Lees-Edwards box at phi 0.658), lep (the same with its barostat at\n"
               "             10 kPa from phi 0.64) or cell (the sawtooth cell at 1 kPa)\n"
               "  DIAMETERS  a gsd-gen table (column d, m)\n"
               "  --strain   shear strain after the compression, (0, 100] (default 1)\n"
               "  --threads  threads of the scene, 1 or 2 (default 1)\n"
               "  --every    check after every K-th run of steps, [1, 1e9] (default 1)\n"
               "Parameters of the benchmark (kn 5e5 N/m, e_n 0.5, mu_p 0.3, dt-frac 0.069; le: rate\n"
               "0.2472 1/s; cell: rate 0.5 1/s). Exit 0: every overlapping pair listed; 1: one missed\n"
               "(printed) or the run failed; 2: bad input.\n",
               msg.c_str());
  return 2;
}

long g_checks = 0;

/// False (and the pair printed) when an overlapping pair is not in the list.
bool list_holds_contacts(const dem::System& s) {
  const auto& p = s.p;
  const dem::PairList& l = s.pair_list();
  if (l.start.size() != p.size() + 1) return true;  // (no list yet)
  ++g_checks;
  for (std::size_t i = 0; i < p.size(); ++i)
    for (std::size_t j = i + 1; j < p.size(); ++j) {
      double dx = p.x[j] - p.x[i], dy = p.y[j] - p.y[i], dz = p.z[j] - p.z[i];
      s.box.minimum_image(dx, dy, dz);
      const double c = p.radius[i] + p.radius[j];
      if (dx * dx + dy * dy + dz * dz >= c * c) continue;
      const auto row = l.j.begin() + l.start[i], row_end = l.j.begin() + l.start[i + 1];
      if (std::binary_search(row, row_end, static_cast<int>(j))) continue;
      std::printf("MISSED: grains %zu and %zu (r %.6g and %.6g m), overlap %.6g m, step %lld, %lld full "
                  "and %lld partial rebuilds\n",
                  s.id(i), s.id(j), p.radius[i], p.radius[j], c - std::sqrt(dx * dx + dy * dy + dz * dz),
                  static_cast<long long>(s.step_count), static_cast<long long>(s.rebuilds),
                  static_cast<long long>(s.partial_rebuilds));
      return false;
    }
  return true;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc >= 2 && (std::string(argv[1]) == "-h" || std::string(argv[1]) == "--help")) {
    usage("the Verlet list against brute force through a whole run", stdout);
    return 0;
  }
  if (argc < 3) return usage("needs SCENE and DIAMETERS");
  const std::string scene = argv[1];
  if (scene != "le" && scene != "lep" && scene != "cell") return usage("SCENE must be le, lep or cell, got '" + scene + "'");
  double strain = 1;
  int threads = 1;
  long every = 1;
  for (int a = 3; a < argc; a += 2) {
    const std::string f = argv[a];
    if (a + 1 >= argc) return usage(f + " needs a value");
    char* end = nullptr;
    const double v = std::strtod(argv[a + 1], &end);
    if (end == argv[a + 1] || *end != '\0' || !std::isfinite(v)) return usage(f + ": not a number: " + argv[a + 1]);
    if (f == "--strain" && v > 0 && v <= 100) strain = v;
    else if (f == "--threads" && (v == 1 || v == 2)) threads = static_cast<int>(v);
    else if (f == "--every" && v >= 1 && v <= 1e9 && v == std::floor(v)) every = static_cast<long>(v);
    else return usage(f + " " + argv[a + 1] + ": unknown flag or out of range");
  }
  std::vector<double> d;
  try {
    scene::ShearCellConfig table;  // (the scenes' reader of gsd-gen tables)
    scene::read_diameters(argv[2], table);
    d = table.diameters;
  } catch (const std::exception& e) {
    return usage(std::string("DIAMETERS: ") + e.what());
  }
  if (d.size() < 2) return usage("DIAMETERS: fewer than 2 grains in " + std::string(argv[2]));
  bool ok = true;
  long calls = 0;
  // The scene on `threads` threads, the list checked after every `every`-th run of its steps.
  auto run_checked = [&](auto& sc) {
    sc.set_threads(threads);
    scene::RunHooks hooks;
    hooks.stop_requested = [&] {
      if (++calls % every == 0) ok = list_holds_contacts(sc.system());
      return !ok;
    };
    sc.run(hooks);
  };
  try {
    if (scene == "le" || scene == "lep") {
      scene::LeBoxConfig c;
      c.diameters = d, c.kn = 5e5, c.en = 0.5, c.mu = 0.3, c.dt_frac = 0.069, c.rate = 0.2472;
      c.phi = scene == "lep" ? 0.64 : 0.658, c.strain = strain, c.seed = 1;
      if (scene == "lep") c.pressure = 1e4;
      scene::LeBox box(c);
      run_checked(box);
    } else {
      scene::ShearCellConfig c;
      c.diameters = d, c.pressure = 1000, c.rate = 0.5, c.strain = strain, c.mu = 0.3, c.seed = 1;
      scene::ShearCell cell(c);
      run_checked(cell);
    }
  } catch (const UsageError& e) {
    return usage(e.what());
  } catch (const std::exception& e) {
    std::printf("FAILED: %s\n", e.what());
    return 1;
  }
  std::printf("%s: %s %s, %zu grains, %ld checks\n", ok ? "OK" : "MISSED", scene.c_str(), argv[2], d.size(), g_checks);
  return ok ? 0 : 1;
}

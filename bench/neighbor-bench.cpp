// neighbor-bench: the Verlet-list build (dem::build_pairs) alone, timed on the packing of a
// shear-sim Lees-Edwards checkpoint (docs/performance.md, tenth session).
//
//   cmake --build build --target neighbor-bench
//   build/bin/neighbor-bench build/bench/poly-le5000.ckpt [REPEATS [THREADS]]
//
// Prints the grains, the listed pairs, the median and the fastest build in ns per grain, and a
// hash of the list (rows and partners): two builds of the code give the same list when the hashes
// agree.
#include <algorithm>
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <fstream>
#include <string>
#include <vector>

#include "polyshear/dem/neighbor.h"
#include "polyshear/scene/le_box.h"

namespace {
int usage(const char* msg) {
  std::fprintf(stderr,
               "neighbor-bench: %s\nusage: neighbor-bench CHECKPOINT [REPEATS [THREADS]]\n"
               "  CHECKPOINT  a shear-sim --scene le checkpoint (e.g. bench/run-bench.sh's poly-le5000.ckpt)\n"
               "  REPEATS     builds to time, [1, 100000] (default 50)\n"
               "  THREADS     OpenMP threads of the build, [1, 1024] (default 1)\n",
               msg);
  return 2;
}
bool parse(const char* s, long lo, long hi, long& v) {
  char* end = nullptr;
  v = std::strtol(s, &end, 10);
  return end != s && *end == '\0' && v >= lo && v <= hi;
}
}  // namespace

int main(int argc, char** argv) {
  using namespace polyshear;
  if (argc < 2 || argc > 4) return usage("expected 1 to 3 arguments");
  long reps = 50, threads = 1;
  if (argc > 2 && !parse(argv[2], 1, 100000, reps)) return usage("REPEATS must be an integer in [1, 100000]");
  if (argc > 3 && !parse(argv[3], 1, 1024, threads)) return usage("THREADS must be an integer in [1, 1024]");
  std::ifstream is(argv[1], std::ios::binary);
  if (!is) return usage((std::string("cannot read ") + argv[1]).c_str());
  try {
    if (!scene::LeBox::is_checkpoint(is)) return usage((std::string(argv[1]) + " is not a --scene le checkpoint").c_str());
    const scene::LeBox le = scene::LeBox::restore(is, true);
    const dem::System& s = le.system();
    dem::PairList out;
    std::vector<double> t;
    for (long r = 0; r < reps; ++r) {
      const auto a = std::chrono::steady_clock::now();
      dem::build_pairs(s.p, s.box, s.skin, out, static_cast<int>(threads));
      t.push_back(std::chrono::duration<double>(std::chrono::steady_clock::now() - a).count());
    }
    std::sort(t.begin(), t.end());
    std::uint64_t h = 1469598103934665603ull;  // FNV-1a over the CSR arrays
    for (int v : out.start) h = (h ^ static_cast<std::uint32_t>(v)) * 1099511628211ull;
    for (int v : out.j) h = (h ^ static_cast<std::uint32_t>(v)) * 1099511628211ull;
    const double n = static_cast<double>(s.p.size());
    std::printf("grains %zu pairs %zu threads %ld build median %.1f ns/grain fastest %.1f ns/grain list hash %016llx\n",
                s.p.size(), out.size(), threads, t[t.size() / 2] * 1e9 / n, t[0] * 1e9 / n,
                static_cast<unsigned long long>(h));
  } catch (const std::exception& e) {
    std::fprintf(stderr, "neighbor-bench: %s: %s\n", argv[1], e.what());
    return 2;
  }
  return 0;
}

// core-latency: how far apart two CPUs are for shared data (docs/performance.md, eleventh
// session). On the 2-vCPU VM the two-thread speed-up of shear-sim changes from one state of the
// host to another while each CPU alone runs at its usual speed; this measures what the threads
// share: a cache line passed back and forth (the one-way latency of a store seen by the other
// CPU) and a 256 KiB block written by one CPU and then read by the other (ns per 64-byte line).
//
//   cmake --build build --target core-latency
//   build/bin/core-latency [CPU_A CPU_B]          (default 0 1)
//
// Prints one line: the median and range over 7 trials of both.
#include <pthread.h>
#include <sched.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <thread>
#include <vector>

namespace {

struct alignas(64) Flag {
  std::atomic<long> v{0};
};

bool pin(int cpu) {
  cpu_set_t s;
  CPU_ZERO(&s);
  CPU_SET(cpu, &s);
  return pthread_setaffinity_np(pthread_self(), sizeof s, &s) == 0;
}

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

// One-way latency (ns): a counter handed back and forth `iters` times.
double ping_pong(int a, int b, long iters) {
  Flag f;
  std::thread t([&] {
    pin(b);
    for (long i = 1; i < 2 * iters; i += 2) {
      while (f.v.load(std::memory_order_acquire) != i) {
      }
      f.v.store(i + 1, std::memory_order_release);
    }
  });
  pin(a);
  const auto t0 = std::chrono::steady_clock::now();
  for (long i = 0; i < 2 * iters; i += 2) {
    f.v.store(i + 1, std::memory_order_release);
    while (f.v.load(std::memory_order_acquire) != i + 2) {
    }
  }
  const double s = seconds_since(t0);
  t.join();
  return s / static_cast<double>(2 * iters) * 1e9;
}

// Read cost (ns per line) of lines just written by the other CPU, 20 rounds.
double handover(int a, int b) {
  constexpr std::size_t kLines = 4096;
  std::vector<long> buf(kLines * 8);
  Flag go, done, sink;
  double ns = 0;
  constexpr int kRounds = 20;
  std::thread t([&] {
    pin(b);
    for (int r = 1; r <= kRounds; ++r) {
      while (go.v.load(std::memory_order_acquire) != r) {
      }
      const auto t0 = std::chrono::steady_clock::now();
      long s = 0;
      for (std::size_t k = 0; k < buf.size(); k += 8) s += buf[k];
      ns += seconds_since(t0) * 1e9 / kLines;
      sink.v.store(s, std::memory_order_relaxed);
      done.v.store(r, std::memory_order_release);
    }
  });
  pin(a);
  for (int r = 1; r <= kRounds; ++r) {
    for (std::size_t k = 0; k < buf.size(); k += 8) buf[k] = r;
    go.v.store(r, std::memory_order_release);
    while (done.v.load(std::memory_order_acquire) != r) {
    }
  }
  t.join();
  return ns / kRounds;
}

int usage(const char* msg) {
  std::fprintf(stderr,
               "core-latency: %s\nusage: core-latency [CPU_A CPU_B]\n"
               "  CPU_A, CPU_B  two different CPUs this process may run on, [0, %u) (default 0 1)\n",
               msg, std::thread::hardware_concurrency());
  return 2;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc == 2 && (std::string(argv[1]) == "-h" || std::string(argv[1]) == "--help")) {
    std::printf("core-latency [CPU_A CPU_B]: the one-way latency of a cache line between two CPUs and the read cost\n"
                "of lines just written by the other one (medians of 7 trials; default CPUs 0 and 1).\n");
    return 0;
  }
  if (argc != 1 && argc != 3) return usage("expected no arguments or two CPU numbers");
  int a = 0, b = 1;
  if (argc == 3) {
    char *e1 = nullptr, *e2 = nullptr;
    const long x = std::strtol(argv[1], &e1, 10), y = std::strtol(argv[2], &e2, 10);
    const long n = static_cast<long>(std::thread::hardware_concurrency());
    if (*e1 != '\0' || *e2 != '\0' || x < 0 || y < 0 || x >= n || y >= n || x == y)
      return usage("CPU_A and CPU_B must be two different CPU numbers in range");
    a = static_cast<int>(x), b = static_cast<int>(y);
  }
  if (!pin(a) || !pin(b)) return usage("cannot run on both CPUs (affinity mask)");
  std::vector<double> lat, tr;
  for (int trial = 0; trial < 7; ++trial) lat.push_back(ping_pong(a, b, 200000)), tr.push_back(handover(a, b));
  std::sort(lat.begin(), lat.end()), std::sort(tr.begin(), tr.end());
  std::printf("cpu %d <-> %d: one-way latency %.0f ns [%.0f, %.0f]; lines written by %d, read by %d: %.1f ns per line [%.1f, %.1f]\n",
              a, b, lat[3], lat[0], lat[6], a, b, tr[3], tr[0], tr[6]);
  return 0;
}

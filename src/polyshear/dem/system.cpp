#include "polyshear/dem/system.h"

#include <algorithm>
#include <array>
#include <bit>
#if defined(__SSE2__)
#include <immintrin.h>
#endif
#include <cstddef>
#include <chrono>
#include <cmath>
#include <atomic>
#include <exception>
#include <functional>
#include <iterator>
#include <limits>
#include <memory>
#include <mutex>
#include <sstream>
#include <stdexcept>
#include <thread>
#include <type_traits>

#ifdef POLYSHEAR_HAVE_OPENMP
#include <omp.h>
#endif
#if defined(__GLIBC__)
#include <malloc.h>
#endif

#include "polyshear/core/errors.h"
#include "polyshear/dem/serialize.h"

namespace polyshear::dem {

namespace {
#if defined(__GLIBC__)
/// glibc serves blocks above M_MMAP_THRESHOLD (128 KiB at the start) by mmap, page-aligned, so the
/// per-grain arrays of a system loaded from a checkpoint (from ~16000 grains on) all start at the
/// same offset within a page, and the ~25 streams of the drift and the kicks meet in the same L1
/// sets (and 4K-alias their loads and stores): at 1e5 grains the integrator cost 1.2-1.4x more
/// (docs/performance.md, eighth session). glibc raises the threshold by itself, up to 32 MiB, once
/// such a block is freed (the arrays of a run grown by push_back come from the heap): setting it
/// to that maximum from the start gives every run the heap's staggered layout. Results are not
/// affected (addresses only).
[[maybe_unused]] const bool kHeapArrays = mallopt(M_MMAP_THRESHOLD, 32 << 20) == 1;
/// With the threshold set, glibc no longer adjusts M_TRIM_THRESHOLD either, which stays at 128
/// KiB: every free at the top of the heap (the buffers a rebuild releases or outgrows) gave the
/// pages back to the kernel, and the next rebuild faulted them in again, ~7 us per page on this
/// VM (twelfth session: 1.3-1.9 ms for one 800 KB per-pair array at 20000 grains). A threshold of
/// 1 GiB keeps freed memory in the heap for the next allocation. The peak resident size, which
/// the rebuilds reach anyway, barely changes at 20000 grains (27.0 against 27.3 MiB) and rises by
/// ~0.7 MiB at 5000 (0.14 KiB per grain: freed blocks too small for a later one stay resident).
[[maybe_unused]] const bool kHeapKept = mallopt(M_TRIM_THRESHOLD, 1 << 30) == 1;
#endif
using Clock = std::chrono::steady_clock;
inline double seconds(Clock::time_point a, Clock::time_point b) {
  return std::chrono::duration<double>(b - a).count();
}
/// Minimum image of a separation of two wrapped positions (|d| < L): the same result as
/// Box::minimum_image for every pair that can interact (|d| far from L/2), without divisions.
inline double near_image(double d, double L, double half, bool periodic) {
  if (!periodic) return d;
  if (d > half) return d - L;
  if (d < -half) return d + L;
  return d;
}
/// near_image without branches, for element-wise (vectorised) loops: d - L if d > half, d + L if
/// d < -half (L = 0: not periodic). It may differ from near_image only in the sign of a zero
/// (d - 0 + 0), which a square does not see.
[[gnu::always_inline]] inline double near_image_select(double d, double L, double half) {
  return d - (d > half ? L : 0.0) + (d < -half ? L : 0.0);
}
#if defined(__AVX512F__)
// AVX-512 helpers of the drift (System::step_impl). The maskz forms with a full mask: the plain
// intrinsics pass _mm512_undefined_pd, which GCC 12 warns about as maybe uninitialised; the same
// instructions. vmax/vmin: the second operand where either is a NaN (as vmaxpd/vminpd).
[[gnu::always_inline]] inline __m512d unpacklo(__m512d a, __m512d b) { return _mm512_maskz_unpacklo_pd(0xFF, a, b); }
[[gnu::always_inline]] inline __m512d unpackhi(__m512d a, __m512d b) { return _mm512_maskz_unpackhi_pd(0xFF, a, b); }
template <int kImm>
[[gnu::always_inline]] inline __m512d lanes(__m512d a, __m512d b) { return _mm512_maskz_shuffle_f64x2(0xFF, a, b, kImm); }
[[gnu::always_inline]] inline __m512d vmax(__m512d a, __m512d b) { return _mm512_maskz_max_pd(0xFF, a, b); }
[[gnu::always_inline]] inline __m512d vmin(__m512d a, __m512d b) { return _mm512_maskz_min_pd(0xFF, a, b); }
/// near_image_select on eight lanes, the same operations (nhalf = -half): its bits.
[[gnu::always_inline]] inline __m512d near_image_select8(__m512d d, __m512d L, __m512d half, __m512d nhalf) {
  const __m512d up = _mm512_maskz_mov_pd(_mm512_cmp_pd_mask(d, half, _CMP_GT_OQ), L);
  const __m512d dn = _mm512_maskz_mov_pd(_mm512_cmp_pd_mask(d, nhalf, _CMP_LT_OQ), L);
  return _mm512_add_pd(_mm512_sub_pd(d, up), dn);
}
/// Eight 64-byte records of eight doubles from eight field vectors (r_f: field f of eight
/// consecutive grains): record g = (r_0[g], ..., r_7[g]) at out + 8 g (64-byte aligned). A
/// transpose in registers (24 shuffles) instead of 64 scalar loads and stores: the same values.
[[gnu::always_inline]] inline void store_records8(double* out, __m512d r0, __m512d r1, __m512d r2, __m512d r3,
                                                  __m512d r4, __m512d r5, __m512d r6, __m512d r7) {
  const __m512d t0 = unpacklo(r0, r1), t1 = unpackhi(r0, r1);
  const __m512d t2 = unpacklo(r2, r3), t3 = unpackhi(r2, r3);
  const __m512d t4 = unpacklo(r4, r5), t5 = unpackhi(r4, r5);
  const __m512d t6 = unpacklo(r6, r7), t7 = unpackhi(r6, r7);
  // 128-bit lanes: u0 holds grains 0 and 4 of fields 0-3, u4 those of fields 4-7, and so on.
  const __m512d u0 = lanes<0x88>(t0, t2), u1 = lanes<0xDD>(t0, t2);
  const __m512d u2 = lanes<0x88>(t1, t3), u3 = lanes<0xDD>(t1, t3);
  const __m512d u4 = lanes<0x88>(t4, t6), u5 = lanes<0xDD>(t4, t6);
  const __m512d u6 = lanes<0x88>(t5, t7), u7 = lanes<0xDD>(t5, t7);
  _mm512_store_pd(out + 0, lanes<0x88>(u0, u4));
  _mm512_store_pd(out + 32, lanes<0xDD>(u0, u4));
  _mm512_store_pd(out + 16, lanes<0x88>(u1, u5));
  _mm512_store_pd(out + 48, lanes<0xDD>(u1, u5));
  _mm512_store_pd(out + 8, lanes<0x88>(u2, u6));
  _mm512_store_pd(out + 40, lanes<0xDD>(u2, u6));
  _mm512_store_pd(out + 24, lanes<0x88>(u3, u7));
  _mm512_store_pd(out + 56, lanes<0xDD>(u3, u7));
}
#endif
}  // namespace

/// A persistent team of worker threads for System::step_impl (threads > 1): one job per step, run
/// by the caller (thread 0) and the workers. Between jobs and at barriers a thread spins for up to
/// kSpinSeconds, then spins yielding its core for up to kYieldSeconds, before it sleeps
/// (std::atomic wait, a futex), so that the synchronisation points of a step cost no
/// sleep/wake-up round trip through the OS (OpenMP's passive waiting costs 15-180 microseconds
/// per region or barrier on the 2-vCPU VM, docs/performance.md), while a thread whose partner is
/// descheduled on a busy machine wastes at most kSpinSeconds per wait (a yield hands the core to
/// any runnable task).
class Team {
 public:
  explicit Team(std::size_t n) : n_(n) {
    for (std::size_t t = 1; t < n; ++t) th_.emplace_back([this, t] { worker(t); });
  }
  ~Team() {
    stop_.store(true);
    gen_.fetch_add(1);
    wake(gen_);
    for (auto& t : th_) t.join();
  }
  Team(const Team&) = delete;
  Team& operator=(const Team&) = delete;
  std::size_t size() const { return n_; }
  /// Runs job(t) on every thread t of the team (the caller is t = 0) and returns when all are done.
  void run(const std::function<void(std::size_t)>& job) {
    job_ = &job;
    done_.store(0);
    gen_.fetch_add(1);
    wake(gen_);
    run_one(0);
    for (unsigned d = done_.load(); d != n_ - 1; d = done_.load()) wait_change(done_, d);
    job_ = nullptr;
    if (error_) {
      std::exception_ptr e = error_;
      error_ = nullptr;
      std::rethrow_exception(e);
    }
  }
  /// Waits until every thread of the running job has arrived.
  void barrier() {
    const unsigned g = bar_gen_.load();
    if (bar_count_.fetch_add(1) == n_ - 1) {
      bar_count_.store(0);
      bar_gen_.fetch_add(1);
      wake(bar_gen_);
    } else {
      wait_change(bar_gen_, g);
    }
  }

 private:
  // 20 us: as fast as 100 us on an idle machine (poly-le 5000, 2 threads: 36-38 ns per
  // particle-step either way), 2.3x faster on a busy one (a 1051-grain cell at nice 19 next to
  // another session's jobs: 10.7 s against 24.9 s; docs/performance.md).
  static constexpr double kSpinSeconds = 20e-6;
  // Then up to 500 us more of spinning with sched_yield, which hands the core to any other
  // runnable task (so a waiting thread takes nothing from a descheduled partner or another job)
  // and otherwise returns at once, so that the usual waits (the imbalance at the mid-step barrier
  // and at the end of the step, tens to hundreds of us) end without a futex sleep and wake-up
  // (eighth session: 2 threads 0.71-1.00 of the time in 10 interleaved rounds at 5000 and 20000,
  // and the 1051-grain cell at nice 19 on the busy machine 7.4-7.5 s against 7.9-8.2 s).
  static constexpr double kYieldSeconds = 500e-6;
  void run_one(std::size_t t) {
    try {
      (*job_)(t);
    } catch (...) {
      std::lock_guard<std::mutex> lock(error_mutex_);
      if (!error_) error_ = std::current_exception();
    }
  }
  void worker(std::size_t t) {
    unsigned seen = 0;
    for (;;) {
      wait_change(gen_, seen);
      seen = gen_.load();
      if (stop_.load()) return;
      run_one(t);
      if (done_.fetch_add(1) + 1 == n_ - 1) wake(done_);
    }
  }
  /// Returns once a differs from old: spins, then spins yielding the core (both bounded), then
  /// sleeps.
  void wait_change(std::atomic<unsigned>& a, unsigned old) {
    const auto t0 = Clock::now();
    for (unsigned k = 1; a.load() == old; ++k) {
#if defined(__x86_64__) || defined(__i386__)
      __builtin_ia32_pause();
#endif
      if (k % 256 != 0) continue;
      const double waited = seconds(t0, Clock::now());
      if (waited > kSpinSeconds + kYieldSeconds) {
        sleepers_.fetch_add(1);
        while (a.load() == old) a.wait(old);
        sleepers_.fetch_sub(1);
        return;
      }
      if (waited > kSpinSeconds) {
        std::this_thread::yield();
        k = 255;  // check the time again after the next pause
      }
    }
  }
  /// After a change of a: wakes its sleepers (a system call only when a thread sleeps).
  void wake(std::atomic<unsigned>& a) {
    if (sleepers_.load() > 0) a.notify_all();
  }

  const std::size_t n_;
  std::vector<std::thread> th_;
  const std::function<void(std::size_t)>* job_ = nullptr;
  std::exception_ptr error_;
  std::mutex error_mutex_;
  alignas(64) std::atomic<unsigned> gen_{0};
  alignas(64) std::atomic<unsigned> done_{0};
  alignas(64) std::atomic<unsigned> bar_gen_{0};
  alignas(64) std::atomic<unsigned> bar_count_{0};
  alignas(64) std::atomic<int> sleepers_{0};
  std::atomic<bool> stop_{false};
};


namespace {
/// job(t) on every thread t of the team, or job(0) on the caller when there is none (one thread).
void run_on(Team* tm, const std::function<void(std::size_t)>& job) {
  if (tm) tm->run(job);
  else job(0);
}

/// The two largest values of a set (order-independent, so an OpenMP reduction of it gives the
/// same result for every thread count).
struct Top2 {
  double a = 0, b = 0;  // a >= b
  void add(double v) {
    if (v > a) b = a, a = v;
    else if (v > b) b = v;
  }
  void merge(const Top2& o) { add(o.a), add(o.b); }
};

/// Velocity of the dashpot at the force time t + dt, per component (contact_law.h, "Velocity of
/// the dashpot"): v(t + dt/2) + (dt/2) [(1 + beta) a(t) - beta a(t - dt)], beta = kDashpotBeta,
/// from the mid-step velocity v_half (m/s), dt/(2m) (s/kg) and the forces of the last two
/// evaluations (N).
inline double dashpot_velocity(double v_half, double half_dt_over_m, double f, double f_old) {
  return v_half + half_dt_over_m * ((1 + kDashpotBeta) * f - kDashpotBeta * f_old);
}
#if defined(__AVX512F__)
/// dashpot_velocity on eight lanes, the same operations: its bits (System::step_impl's drift).
[[gnu::always_inline]] inline __m512d dashpot_velocity8(__m512d v_half, __m512d half_dt_over_m, __m512d f, __m512d f_old) {
  const __m512d a = _mm512_mul_pd(_mm512_set1_pd(1 + kDashpotBeta), f), b = _mm512_mul_pd(_mm512_set1_pd(kDashpotBeta), f_old);
  return _mm512_add_pd(v_half, _mm512_mul_pd(half_dt_over_m, _mm512_sub_pd(a, b)));
}
#endif

/// Half kick v += (h/m) f, w += (h/I) t of grains [a, b) (f: f_x, f_y, f_z; t: p.t): element-wise, so it vectorises (restrict
/// pointers, OpenMP simd) without changing any result. (A separate loop: fused into the drift and
/// check loops, which do not vectorise, it was 20 % slower on a dilute column, docs/performance.md.)
inline void half_kick(Particles& p, double h, std::size_t a, std::size_t b, const std::vector<double>& f_x,
                      const std::vector<double>& f_y, const std::vector<double>& f_z) {
  double *__restrict vx = p.vx.data(), *__restrict vy = p.vy.data(), *__restrict vz = p.vz.data();
  double *__restrict wx = p.wx.data(), *__restrict wy = p.wy.data(), *__restrict wz = p.wz.data();
  const double *__restrict fx = f_x.data(), *__restrict fy = f_y.data(), *__restrict fz = f_z.data();
  const double *__restrict tx = p.tx.data(), *__restrict ty = p.ty.data(), *__restrict tz = p.tz.data();
  const double *__restrict im = p.inv_mass.data(), *__restrict ii = p.inv_inertia.data();
#pragma omp simd
  for (std::size_t i = a; i < b; ++i) {
    const double ca = im[i] * h, cb = ii[i] * h;
    vx[i] += fx[i] * ca, vy[i] += fy[i] * ca, vz[i] += fz[i] * ca;
    wx[i] += tx[i] * cb, wy[i] += ty[i] * cb, wz[i] += tz[i] * cb;
  }
}

/// Arrays and box constants of the pair kernel.
struct PairGeo {
  double lx, ly, lz, hlx, hly, hlz, dt;
  bool pz;
  bool le = false;                 // Lees-Edwards box (Box::lees_edwards)
  double le_off = 0, le_vel = 0;   // its image offset (m) and velocity (m/s)
};

/// Result of one pair evaluation: kind 0 = no force, 1 = dashpot share only (the pair does not
/// touch; see boundary_weight), 2 = contact.
struct PairEval {
  int kind;
  double fx, fy, fz;  // force on i (N; kind 1)
  double diss;        // energy dissipated in the step (J; kind 1)
};

/// The kept pairs of a batch between the stages of the pair loop (System::pair_block): their
/// kinematics, history and results (ContactBatch), the radius of j and, for a cross pair, its
/// receiving slot (-1 otherwise).
struct Staged : ContactBatch {
  alignas(64) double rj[kContactBatch];
  alignas(64) int entry[kContactBatch];
  /// Lane l after the geometry stage o, ck (pair_geometry): its kind, a dashpot share's force and
  /// dissipation, a contact's kinematics and tangential history h (h: laws with history). (Inlined
  /// by force: as a plain call the one-thread step was 1.5-3 % slower.)
  [[gnu::always_inline]] void stage(std::size_t l, const PairEval& o, const ContactKinematics& ck, const double* h) {
    kind[l] = o.kind;
    if (o.kind == 1) {
      fx[l] = o.fx, fy[l] = o.fy, fz[l] = o.fz, diss[l] = o.diss;
    } else if (o.kind == 2) {
      set(l, ck);
      if (h != nullptr) hx[l] = h[0], hy[l] = h[1], hz[l] = h[2];
    }
  }
};
/// Pairs per batch of the staged pair loop (~22 kB of records, in L1; 128 was 1-3 % faster than
/// 64 at 20000 grains in 8 of 10 interleaved rounds, 256 no better).
constexpr std::size_t kBatch = kContactBatch;
/// Pairs per slice of the pair loop's first pass (System::pair_block).
constexpr std::size_t kSlice = 256;

/// Energy 0.5 kt |h|^2 (J) of a tangential spring of stiffness kt stretched by h (m).
inline double spring_energy(double kt, const double* h) {
  return 0.5 * kt * (h[0] * h[0] + h[1] * h[1] + h[2] * h[2]);
}

/// The first stage of a pair evaluation (the contact law on a batch, Law::evaluate_batch, is the
/// second): the geometry and kinematics of the pair of grains i and j (packed positions, radii
/// and velocities pi, pj, vi, vj) with damping coefficient cn. Sets o.kind; for kind 1 (dashpot
/// share only) o is complete, for kind 2 (contact) c holds what the contact law reads.
[[gnu::always_inline]] inline void pair_geometry(const PairGeo& g, const PackedGrain& pi, const PackedGrain& pj,
                                                 const PackedVelocity& vi, const PackedVelocity& vj, double cn,
                                                 ContactKinematics& c, PairEval& o) {
  const double dt = g.dt;
  double dx = near_image(pj.x - pi.x, g.lx, g.hlx, true), dz = near_image(pj.z - pi.z, g.lz, g.hlz, g.pz);
  const double dy = near_image(pj.y - pi.y, g.ly, g.hly, true);
  double du = 0;  // Lees-Edwards: j's image k lz away in z is shifted by k le_off, moves at k le_vel
  if (g.le) {
    // Only pairs through z = 0 / lz (k != 0) differ from the plain minimum image above.
    const double dzr = pj.z - pi.z, k = dzr > g.hlz ? 1.0 : (dzr < -g.hlz ? -1.0 : 0.0);
    if (k != 0) {
      dx = pj.x - pi.x - k * g.le_off;
      dx -= g.lx * std::floor(dx / g.lx + 0.5);
      du = k * g.le_vel;  // v_i - (v_j - k le_vel)
    }
  }
  const double r2 = dx * dx + dy * dy + dz * dz, sr = pi.r + pj.r;
  const double dvx = pi.vx - pj.vx + du, dvy = pi.vy - pj.vy, dvz = pi.vz - pj.vz;
  const double reach = sr + dt * (std::abs(dvx) + std::abs(dvy) + std::abs(dvz));
  if (r2 > reach * reach * (1 + 1e-9)) {
    // Apart by more than dt |v_rel|_1 >= dt |vn|: the boundary weight below would be 0 (the
    // exact skip of the general path, without the square root and divisions).
    o.kind = 0;
    return;
  }
  const double d = std::sqrt(r2), inv_d = 1.0 / d;
  c.delta = sr - d;
  c.nx = dx * inv_d, c.ny = dy * inv_d, c.nz = dz * inv_d;
  // Normal relative speed (rotation does not contribute) and the boundary weight.
  const double vn = dvx * c.nx + dvy * c.ny + dvz * c.nz;
  c.vn_damp = vn;
  c.weight = boundary_weight(c.delta, vn, dt);
  if (c.delta <= 0 || c.weight <= 0) {
    if (c.weight > 0) {  // just before touching or just after release: dashpot impulse only
      const double fn = c.weight * cn * vn;
      o.kind = 1;
      o.diss = fn * vn * dt;
      o.fx = -fn * c.nx, o.fy = -fn * c.ny, o.fz = -fn * c.nz;
    } else {
      o.kind = 0;
    }
    return;
  }
  const double ai = pi.r - 0.5 * c.delta, aj = pj.r - 0.5 * c.delta;
  // (ai w_i + aj w_j) x n
  const double sx = ai * vi.wx + aj * vj.wx, sy = ai * vi.wy + aj * vj.wy, sz = ai * vi.wz + aj * vj.wz;
  c.vx = vi.vx - vj.vx + du + (sy * c.nz - sz * c.ny);
  c.vy = vi.vy - vj.vy + (sz * c.nx - sx * c.nz);
  c.vz = vi.vz - vj.vz + (sx * c.ny - sy * c.nx);
  c.cn = cn;
  o.kind = 2;
}

}  // namespace

void System::initialise() {
  const std::size_t n = p.size();
  for (std::size_t i = 0; i < n; ++i) box.wrap(p.x[i], p.y[i], p.z[i]);
  pairs_ = {};
  pairs_.start.assign(n + 1, 0);
  hist_.clear();
  wall_contacts_.clear();
  fox_.clear(), foy_.clear(), foz_.clear();
  pack_.clear();
  id_.resize(n);
  for (std::size_t s = 0; s < n; ++s) id_[s] = static_cast<int>(s);
  rebuild_if_needed(true);
  const double d0 = dissipated, w0 = wall_work;
  if (frictional()) compute_forces(FrictionalLaw(params));
  else compute_forces(FrictionlessLaw(params));
  dissipated = d0, wall_work = w0;  // the initial evaluation is not a step
  if (!failure_.empty()) throw RuntimeFailure("initial state: " + failure_);
  warm_ = false;  // (warm_rebuild_buffers before the first step: run())
}

namespace {
/// The smallest distance |q - p| along an axis over q in [lo, hi] (periodic with length L: over
/// every image of the interval, the references lying within (-2L, 2L) of each other), a lower
/// bound of every per-grain separation test of partial_rebuild's search for the grains whose
/// references lie in the interval.
inline double axis_gap(double p, double lo, double hi, double L, bool periodic) {
  const double a = lo - p, b = hi - p;
  if (!periodic) return std::max({0.0, a, -b});
  double g = HUGE_VAL;
  for (int m = -2; m <= 2; ++m) g = std::min(g, std::max({0.0, a + m * L, -(b + m * L)}));
  return g;
}

/// Room for `count` elements in a per-pair array, with slack when it must grow
/// (capacity_with_slack, serialize.h). (Reallocated at the first partial rebuild after every
/// full one, the arrays' new memory cost ~0.6 ms of page faults per partial rebuild at 20000
/// grains: fifteenth session.)
template <class V>
void reserve_with_slack(V& v, std::size_t count) {
  if (v.capacity() < count) v.reserve(capacity_with_slack(count));
}
/// Room for m elements (reserve_with_slack), every page of it written once; the contents (the
/// first size() elements) are kept (System::warm_rebuild_buffers, warm_thread_buffers).
template <class V>
void touch_pages(V& v, std::size_t m) {
  const std::size_t keep = v.size();
  reserve_with_slack(v, m);
  v.resize(v.capacity());
  v.resize(keep);
}
/// Records of n grains with the room for the ghosts that update_blocks adds with two threads
/// (typically a few per cent of n).
inline std::size_t records_with_ghosts(std::size_t n) { return n + n / 4 + 64; }
}  // namespace

void System::grow_search_box(std::size_t i) {
  double* const B = &search_box_[7 * (i / kSearchChunk)];
  B[0] = std::min(B[0], x_ref_[i]), B[1] = std::max(B[1], x_ref_[i]);
  B[2] = std::min(B[2], y_ref_[i]), B[3] = std::max(B[3], y_ref_[i]);
  B[4] = std::min(B[4], z_ref_[i]), B[5] = std::max(B[5], z_ref_[i]);
  B[6] = std::max(B[6], p.radius[i]);
}

void System::refresh_search_boxes() {
  const std::size_t n = p.size(), nc = (n + kSearchChunk - 1) / kSearchChunk;
  search_box_.assign(7 * nc, 0.0);
  for (std::size_t c = 0; c < nc; ++c) {
    double* const B = &search_box_[7 * c];
    B[0] = B[2] = B[4] = HUGE_VAL, B[1] = B[3] = B[5] = -HUGE_VAL;
  }
  for (std::size_t i = 0; i < n; ++i) grow_search_box(i);
}

bool System::partial_rebuild() {
  const std::size_t n = p.size();
  const std::size_t kmax = partial_rebuild_cap(n);
  if (kmax == 0 || n < 4 * (kmax + 2) || x_ref_.size() != n) return false;
  const double travel = box.image_travel, strain = box.le_strain;
  const double lx = box.lx, ly = box.ly, lz = box.lz, hx = 0.5 * lx, hy = 0.5 * ly, hz = 0.5 * lz;
  // The kmax + 2 largest squared displacements since the references (the drift's formula),
  // decreasing (ties by slot: a function of the state).
  // (Each thread of the step's team over its range of slots; the two lists merged: the same
  // list for any split.)
  const std::size_t m = kmax + 2;
  const int nt = threads_for(n);
  Team* const tm = nt > 1 ? team_for(static_cast<std::size_t>(nt)) : nullptr;
  std::vector<std::vector<std::pair<double, int>>>& tops = pr_tops_;
  tops.resize(static_cast<std::size_t>(nt));
  for (auto& v : tops) v.clear(), v.reserve(2 * m + 1);
  // (The candidates above the least of the best m so far, cut back to the best m by nth_element
  // whenever they reach 2 m, then sorted: the same list as insertion into a sorted one, which
  // cost ~1 ms at 1e5 grains and m = 642, and as a heap, whose m ln(n / m) insertions were most
  // of the ~70 us at 20000 grains, on one thread and on two alike.)
  auto before = [](const std::pair<double, int>& a, const std::pair<double, int>& b) {
    return a.first > b.first || (a.first == b.first && a.second < b.second);
  };
  // Each thread over the slots of the blocks it owns in the step (owned_ranges: their data were
  // last written by its own drift). This loop, which streams its arrays, takes ~72 us per partial
  // rebuild on one thread and on two either way at 20000 grains (nineteenth session; the search
  // over the chunks that the threads owned gained from that split, 89 -> 82 us, but the search
  // below goes from the fast grains).
  const std::vector<std::pair<std::size_t, std::size_t>> own = owned_ranges(n, tops.size());
  run_on(tm, [&](std::size_t t) {
    std::vector<std::pair<double, int>>& top = tops[t];
    double least = -HUGE_VAL;  // the m-th best so far once there were m (full)
    bool full = false;
    auto cut_back = [&] {
      std::nth_element(top.begin(), top.begin() + static_cast<std::ptrdiff_t>(m - 1), top.end(), before);
      top.resize(m);
      least = top[m - 1].first, full = true;
    };
    const double *const X = p.x.data(), *const Y = p.y.data(), *const Z = p.z.data();
    const double *const XR = x_ref_.data(), *const YR = y_ref_.data(), *const ZR = z_ref_.data();
    const double lzp = box.periodic_z ? lz : 0.0;
    // In blocks: the squared displacements element-wise (vectorised; near_image_select differs
    // from near_image only in the sign of a zero, which the square does not see), then the
    // candidates.
    alignas(64) double U2[kChunk];
    for (std::size_t r = t; r < own.size(); r += tops.size())
      for (std::size_t b0 = own[r].first, b1 = own[r].second; b0 < b1; b0 += kChunk) {
        const std::size_t nb = std::min(kChunk, b1 - b0);
#pragma omp simd
        for (std::size_t q = 0; q < nb; ++q) {
          const std::size_t i = b0 + q;
          const double dx = near_image_select(X[i] - XR[i] - strain * ZR[i], lx, hx);
          const double dy = near_image_select(Y[i] - YR[i], ly, hy);
          const double dz = near_image_select(Z[i] - ZR[i], lzp, hz);
          U2[q] = dx * dx + dy * dy + dz * dz;
        }
        for (std::size_t q = 0; q < nb; ++q) {
          const double u2 = U2[q];
          // (a later slot with the same value ranks after the kept ones: skipped, as before; so
          // is a NaN, which the old sorted insertion dropped too unless fewer than m grains came
          // after it)
          if (std::isnan(u2) || (full && !(u2 > least))) continue;
          top.emplace_back(u2, static_cast<int>(b0 + q));
          if (top.size() == 2 * m) cut_back();
        }
      }
    if (top.size() > m) cut_back();
    std::sort(top.begin(), top.end(), before);
  });
  std::vector<std::pair<double, int>>& top = pr_top_;
  top.clear();
  for (const auto& v : tops) {  // (by displacement, decreasing, then by slot)
    std::vector<std::pair<double, int>> both;
    std::merge(top.begin(), top.end(), v.begin(), v.end(), std::back_inserter(both), before);
    if (both.size() > m) both.resize(m);
    top.swap(both);
  }
  if (top.size() < m) return false;
  // The smallest k that leaves room.
  std::size_t k = 0;
  for (std::size_t c = 1; c <= kmax && k == 0; ++c)
    if (gap_bound(std::sqrt(top[c].first), std::sqrt(top[c + 1].first)) < kPartialRoom * skin) k = c;
  if (k == 0) return false;
  list_bound_ = gap_bound(std::sqrt(top[k].first), std::sqrt(top[k + 1].first));
  // New references of the k fastest grains, then their pairs: every grain j whose reference is
  // within r_f + r_j + skin + travel of f's (the travel of the images since the last full build
  // bounds how much the box and its images have changed since the other references were taken).
  // A new reference is the grain's position carried back along the affine flow to the last full
  // build (x - le_strain z), where the other references are, and the search uses the images of
  // that build: their offset is le_offset - le_strain lz (up to the travel).
  std::vector<int>& fast = pr_fast_;
  fast.clear();
  for (std::size_t c = 0; c < k; ++c) fast.push_back(top[c].second);
  std::sort(fast.begin(), fast.end());
  if (search_box_.size() != 7 * ((n + kSearchChunk - 1) / kSearchChunk)) refresh_search_boxes();
  for (int f : fast) {
    const auto i = static_cast<std::size_t>(f);
    double xr = p.x[i] - strain * p.z[i];
    Box::wrap1(xr, lx);
    x_ref_[i] = xr, y_ref_[i] = p.y[i], z_ref_[i] = p.z[i];
    grow_search_box(i);  // (boxes only grow until the full build)
  }
  // The search, from the fast grains: the chunks of kSearchChunk references (their bounding boxes
  // search_box_, each with its largest radius) in a grid of cells, each chunk in every cell its
  // box widened by the largest reach meets, and each fast grain's images (in z, with their
  // Lees-Edwards x shift) looked up in their cells; every (fast grain, image, chunk) found then
  // goes through the tests of a chunk. (Before, each chunk searched the fast grains by their z,
  // a cost that grew as n k / lz with k ~ n: 1.8, 5.1 and 11.6 ms per partial rebuild at 1e5, 2e5
  // and 4e5 grains, 5 ns per particle-step at 4e5; this search 1.0, 2.4 and 4.6 ms, a timing
  // build on one thread, twenty-second session.) Every test is a lower bound of the exact test
  // that ends it, so exactly the pairs that pass it are found, whatever the order in which they
  // come (sorted below).
  double rf_max = 0;
  for (int f : fast) rf_max = std::max(rf_max, p.radius[static_cast<std::size_t>(f)]);
  Box built = box;  // the images of the last full build
  if (built.lees_edwards) {
    built.le_offset = box.le_offset - strain * lz;
    Box::wrap1(built.le_offset, lx);
  }
  std::vector<std::pair<int, int>>& add = pr_add_;
  add.clear();
  const double* const XR = x_ref_.data();
  const double* const YR = y_ref_.data();
  const double* const ZR = z_ref_.data();
  const double* const R = p.radius.data();
  std::vector<std::vector<std::pair<int, int>>>& found = pr_found_;
  found.resize(static_cast<std::size_t>(nt));
  const std::size_t nc = (n + kSearchChunk - 1) / kSearchChunk;
  const double* const SB = search_box_.data();
  const bool le = box.lees_edwards, pz = box.periodic_z;
  const double lzp = pz ? lz : HUGE_VAL;  // (the cheap reject's z period: none when not periodic)
  // The largest reach of any pair (a fast grain's radius, the skin, the travel, a chunk's largest
  // radius), widened against round-off.
  const double rw = (rf_max + skin + travel + r_max_) * (1 + 1e-9) + 1e-12 * std::max({lx, ly, lz});
  // The grid: x and y over the box (periodic), z over the boxes' range widened by rw; cells of the
  // side of a chunk's share of the volume widened by 2 rw (a compact chunk in ~2 cells per axis;
  // boxes grown by partial rebuilds or made across a jump of the Morton order lie in more), at
  // most ~8 per chunk.
  double zg0 = HUGE_VAL, zg1 = -HUGE_VAL;
  for (std::size_t ch = 0; ch < nc; ++ch) zg0 = std::min(zg0, SB[7 * ch + 4]), zg1 = std::max(zg1, SB[7 * ch + 5]);
  zg0 -= rw, zg1 += rw;
  const double side = std::cbrt(lx * ly * (zg1 - zg0) / static_cast<double>(std::max<std::size_t>(nc, 1))) + 2 * rw;
  auto cells = [side](double L) { return static_cast<long>(std::clamp(std::floor(L / side), 1.0, 1024.0)); };
  long gnx = cells(lx), gny = cells(ly), gnz = cells(zg1 - zg0);
  while (gnx * gny * gnz > 8 * static_cast<long>(nc) + 64) {
    long& big = gnx >= gny && gnx >= gnz ? gnx : (gny >= gnz ? gny : gnz);
    big = std::max(1L, big / 2);
  }
  const double wx = lx / static_cast<double>(gnx), wy = ly / static_cast<double>(gny);
  const double wz = (zg1 - zg0) / static_cast<double>(gnz);
  // The cell of v along an axis of nv cells of width w: periodic (x, y: floor(v / w) modulo nv)
  // or clamped (z). A chunk's cells: those of [lo - e, hi + e], e = 1e-9 of the axis, whose
  // floors (with e far above the round-off of v / w and of w nv against the period) take every
  // point of [lo, hi] and of its periodic images to the cells that hold it; along a periodic axis
  // all cells, once, when that reaches round the box.
  auto wrap_cell = [](long c, long nv) { return ((c % nv) + nv) % nv; };
  auto periodic_cell = [&](double v, double w, long nv) { return wrap_cell(static_cast<long>(std::floor(v / w)), nv); };
  auto clamped_cell = [](double v, double w, long nv) {
    return static_cast<long>(std::clamp(std::floor(v / w), 0.0, static_cast<double>(nv - 1)));
  };
  auto periodic_range = [](double lo, double hi, double w, double L, long nv, long& c0, long& c1) {
    lo -= 1e-9 * L, hi += 1e-9 * L;
    if (hi - lo + w >= L) c0 = 0, c1 = nv - 1;
    else c0 = static_cast<long>(std::floor(lo / w)), c1 = static_cast<long>(std::floor(hi / w));
  };
  // Each chunk in its cells (counting sort: cell starts gs, chunks gc); a chunk in more than
  // kWideCells cells (a box grown across the system) goes into `wide` instead, tried by every
  // fast grain's every image.
  constexpr long kWideCells = 64;
  std::vector<int>& gs = pr_gs_;
  std::vector<int>& gc = pr_gc_;
  std::vector<int>& wide = pr_wide_;
  std::vector<long>& gr = pr_gr_;  // per chunk: its x, y, z cell ranges
  gs.assign(static_cast<std::size_t>(gnx * gny * gnz + 1), 0);
  gr.resize(6 * nc);
  wide.clear();
  auto each_cell = [&](std::size_t ch, auto&& f) {
    const long* const g = &gr[6 * ch];
    for (long cz = g[4]; cz <= g[5]; ++cz)
      for (long cy = g[2]; cy <= g[3]; ++cy)
        for (long cx = g[0]; cx <= g[1]; ++cx)
          f(static_cast<std::size_t>((cz * gny + wrap_cell(cy, gny)) * gnx + wrap_cell(cx, gnx)));
  };
  const double ze = 1e-9 * (zg1 - zg0);  // (e along z)
  for (std::size_t ch = 0; ch < nc; ++ch) {
    const double* const B = SB + 7 * ch;
    long* const g = &gr[6 * ch];
    periodic_range(B[0] - rw, B[1] + rw, wx, lx, gnx, g[0], g[1]);
    periodic_range(B[2] - rw, B[3] + rw, wy, ly, gny, g[2], g[3]);
    g[4] = clamped_cell(B[4] - rw - zg0 - ze, wz, gnz), g[5] = clamped_cell(B[5] + rw - zg0 + ze, wz, gnz);
    if ((g[1] - g[0] + 1) * (g[3] - g[2] + 1) * (g[5] - g[4] + 1) > kWideCells) {
      wide.push_back(static_cast<int>(ch)), g[0] = 1, g[1] = 0;  // (no cells)
      continue;
    }
    each_cell(ch, [&](std::size_t c) { ++gs[c + 1]; });
  }
  for (std::size_t c = 1; c < gs.size(); ++c) gs[c] += gs[c - 1];
  gc.resize(static_cast<std::size_t>(gs.back()));
  {
    std::vector<int>& at = pr_gat_;
    at.assign(gs.begin(), gs.end() - 1);
    for (std::size_t ch = 0; ch < nc; ++ch)
      if (gr[6 * ch] <= gr[6 * ch + 1]) each_cell(ch, [&](std::size_t c) { gc[static_cast<std::size_t>(at[c]++)] = static_cast<int>(ch); });
  }
  // The new pairs of fast grain f, through its image im (z - im lz; x shifted by -im le_offset
  // with Lees-Edwards images, the x of j's image for the pairs whose z image is im:
  // Box::minimum_image, k = -im), with the references of chunk ch, into got.
  auto search_chunk = [&](std::size_t i, double xs, double zs, std::size_t ch, std::vector<std::pair<int, int>>& got) {
    const double* const B = SB + 7 * ch;
    const double xi = XR[i], yi = YR[i], zi = ZR[i], ci = R[i] + skin + travel;
    const double reach = ci + B[6], wide_reach = reach * (1 + 1e-9) + 1e-12 * std::max(lx, lz);
    // (xs and zs carry the round-off of the shift: the wider reach)
    if (axis_gap(xs, B[0], B[1], lx, true) >= wide_reach || axis_gap(yi, B[2], B[3], ly, true) >= reach ||
        axis_gap(zs, B[4], B[5], lz, false) >= wide_reach)
      return;
    // A cheap reject of the chunk's references first (element-wise, vectorised), then the
    // exact minimum image for those left. (Conservative: z references may lie up to a skin
    // outside [0, lz), where lz - az < 0 gives the image's distance squared. Each term is the
    // minimum image's distance along its axis up to round-off, which the tolerance covers, so
    // only pairs the exact test would drop are skipped. The squared sum, not each axis alone, and
    // the reject apart from the exact test, whose floor() divisions were most of a partial
    // rebuild's search at 1e5 grains: nineteenth session.)
    const std::size_t j0 = ch * kSearchChunk, nj = std::min(n, j0 + kSearchChunk) - j0;
    alignas(64) unsigned char keep[kSearchChunk];
#pragma omp simd
    for (std::size_t e = 0; e < nj; ++e) {
      const std::size_t j = j0 + e;
      const double ax = std::abs(XR[j] - xs), ay = std::abs(YR[j] - yi), az = std::abs(ZR[j] - zi);
      const double cut = ci + R[j];
      const double sx = std::min(ax, lx - ax), sy = std::min(ay, ly - ay), sz = std::min(az, lzp - az);
      keep[e] = sx * sx + sy * sy + sz * sz < cut * cut * (1 + 1e-9) ? 1 : 0;
    }
    for (std::size_t e = 0; e < nj; ++e) {
      const std::size_t j = j0 + e;
      if (!keep[e] || j == i) continue;
      double dx = XR[j] - xi, dy = YR[j] - yi, dz = ZR[j] - zi;
      const double cut = ci + R[j];
      built.minimum_image(dx, dy, dz);
      if (dx * dx + dy * dy + dz * dz < cut * cut)
        got.emplace_back(std::min<int>(static_cast<int>(i), static_cast<int>(j)), std::max<int>(static_cast<int>(i), static_cast<int>(j)));
    }
  };
  // Each thread over a share of the fast grains (every nt-th).
  auto search = [&](std::size_t t) {
    std::vector<std::pair<int, int>>& got = found[t];
    got.clear();
    for (std::size_t u = t; u < fast.size(); u += found.size()) {
      const auto i = static_cast<std::size_t>(fast[u]);
      for (int im = pz ? -2 : 0; im <= (pz ? 2 : 0); ++im) {  // (the images of axis_gap)
        const double zs = ZR[i] - im * lz;
        if (zs < zg0 || zs > zg1) continue;  // (beyond every chunk's box)
        double xs = XR[i];
        if (le && im != 0) xs -= im * built.le_offset, Box::wrap1(xs, lx);
        const auto c = static_cast<std::size_t>((clamped_cell(zs - zg0, wz, gnz) * gny + periodic_cell(YR[i], wy, gny)) * gnx +
                                                periodic_cell(xs, wx, gnx));
        for (int q = gs[c]; q < gs[c + 1]; ++q) search_chunk(i, xs, zs, static_cast<std::size_t>(gc[static_cast<std::size_t>(q)]), got);
        for (const int ch : wide) search_chunk(i, xs, zs, static_cast<std::size_t>(ch), got);
      }
    }
  };
  run_on(tm, search);
  for (const auto& v : found) add.insert(add.end(), v.begin(), v.end());
  std::sort(add.begin(), add.end());
  add.erase(std::unique(add.begin(), add.end()), add.end());
  // Drop the pairs already listed.
  std::size_t w = 0;
  for (const auto& [a, b] : add) {
    const int* const row = pairs_.j.data() + pairs_.start[static_cast<std::size_t>(a)];
    const int* const row_end = pairs_.j.data() + pairs_.start[static_cast<std::size_t>(a) + 1];
    if (!std::binary_search(row, row_end, b)) add[w++] = {a, b};
  }
  add.resize(w);
  ++partial_rebuilds;
  wall_cand_valid_ = false;
  if (add.empty()) return true;
  // Insert the new pairs into the rows (rows stay sorted by j), with their per-pair arrays: c_n
  // as a full rebuild computes it, no history, no overlap, no force. In place: the elements after
  // an insertion point move up, run by run from the end (the list the old merge into fresh
  // buffers made, element for element: it copied every per-pair array for the one new pair a
  // partial rebuild adds on average at 20000 grains; twelfth session).
  const std::size_t np = pairs_.size(), na = add.size(), nq = np + na;
  const double two_xi = 2.0 * damping_ratio(params.en);
  const bool fr = frictional() && hist_.size() == 3 * np;
  std::vector<std::size_t>& at = pr_at_;  // old index before which new pair u goes (non-decreasing)
  at.resize(na);
  for (std::size_t u = 0; u < na; ++u) {
    const auto a = static_cast<std::size_t>(add[u].first);
    const auto row = pairs_.j.begin();
    at[u] = static_cast<std::size_t>(
        std::lower_bound(row + pairs_.start[a], row + pairs_.start[a + 1], add[u].second) - row);
  }
  // Room for nq pairs (w values each), with slack so that the next partial rebuilds fit too.
  auto make_room = [&](auto& v, std::size_t w) {
    reserve_with_slack(v, w * nq);
    v.resize(w * nq);
  };
  // Old element e with at[u] <= e < at[u + 1] has u + 1 new pairs before it: the old elements
  // [e0, e1) move up, run by run from the end (those before at[0] stay).
  auto shift_range = [&](auto& v, std::size_t w, std::size_t e0, std::size_t e1) {
    std::size_t end = e1;
    for (std::size_t u = na; u-- > 0 && end > e0;) {
      const std::size_t a0 = std::max(at[u], e0);
      if (a0 < end)
        std::copy_backward(v.begin() + static_cast<std::ptrdiff_t>(w * a0), v.begin() + static_cast<std::ptrdiff_t>(w * end),
                           v.begin() + static_cast<std::ptrdiff_t>(w * (end + u + 1)));
      end = std::min(end, at[u]);
    }
  };
  // With two threads, each thread moves the entries of the rows it owns in the step (the pair
  // loop's blocks), so that they stay in its core's cache (on thread 0 alone the move took 2.1 ms
  // per 1000 steps at 20000 grains on two threads against 0.8 on one: the other thread's lines;
  // seventeenth session). Thread 0's rows hold the old entries [0, K1) and [K2, np), thread 1's
  // [K1, K2). Each range moves up into its own destinations except for two overlaps of at most
  // na entries: thread 1's last entries land on the first ones of [K2, np), which thread 0 moves
  // before the barrier, and thread 0's entries below K1 land on thread 1's first c(K1 - 1),
  // which thread 1 copies before the barrier (c(e): the new pairs inserted at or before e).
  const std::vector<std::size_t> bounds = block_bounds(n);
  Team* const tm_shift = bounds.size() == 2 ? tm : nullptr;  // (the team of the search above)
  const bool keep_blocks = [&] {
    bool k = blk_threads_ > 0 && blk_.size() >= 2 && pair_i_.size() == np;
    for (std::size_t u = 0; k && u < na; ++u) {
      const auto a = static_cast<std::size_t>(add[u].first);
      const auto ob = static_cast<std::size_t>(std::upper_bound(blk_.begin(), blk_.end(), a) - blk_.begin()) - 1;
      k = static_cast<std::size_t>(add[u].second) < blk_[ob + 1];
    }
    return k;
  }();
  // Every per-pair array (the row index and the ghosts' records only when the blocks are kept).
  auto each_array = [&](auto&& f) {
    f(pairs_.j, 1), f(pair_cn_, 1), f(pair_delta_, 1), f(pair_f_, 3);
    if (fr) f(hist_, 3);
    if (keep_blocks && ghosts_on_) f(pair_jr_, 1);
    if (keep_blocks) f(pair_i_, 1);
  };
  each_array([&](auto& v, std::size_t w) { make_room(v, w); });
  if (tm_shift == nullptr) {
    each_array([&](auto& v, std::size_t w) { shift_range(v, w, 0, np); });
  } else {
    // (pairs_.start is still the old one here)
    const auto K1 = static_cast<std::size_t>(pairs_.start[bounds[0]]), K2 = static_cast<std::size_t>(pairs_.start[bounds[1]]);
    // Thread 0's last row below K1 lands up to c(K1 - 1) elements into thread 1's range.
    const std::size_t c1 = K1 == 0 ? 0 : static_cast<std::size_t>(std::upper_bound(at.begin(), at.end(), K1 - 1) - at.begin());
    const std::size_t h1 = std::min(c1, K2 - K1);
    // Thread 1's copies, per element type: the entries of every array in each_array's order, and
    // how many of them phase two has used.
    std::pair<std::vector<int>, std::size_t> head_i{};
    std::pair<std::vector<double>, std::size_t> head_d{};
    auto head_of = [&](auto& v) -> auto& {
      if constexpr (std::is_same_v<typename std::decay_t<decltype(v)>::value_type, int>) return head_i;
      else return head_d;
    };
    run_on(tm_shift, [&](std::size_t t) {
      if (t == 0) {
        each_array([&](auto& v, std::size_t w) { shift_range(v, w, K2, np); });
      } else {
        each_array([&](auto& v, std::size_t w) {
          auto& head = head_of(v).first;
          head.insert(head.end(), v.begin() + static_cast<std::ptrdiff_t>(w * K1), v.begin() + static_cast<std::ptrdiff_t>(w * (K1 + h1)));
        });
      }
      tm_shift->barrier();
      if (t == 0) {
        each_array([&](auto& v, std::size_t w) { shift_range(v, w, 0, K1); });
      } else {
        each_array([&](auto& v, std::size_t w) {
          shift_range(v, w, K1 + h1, K2);
          auto& [head, used] = head_of(v);
          for (std::size_t e = K1; e < K1 + h1; ++e) {
            const auto c = static_cast<std::size_t>(std::upper_bound(at.begin(), at.end(), e) - at.begin());
            std::copy(head.begin() + static_cast<std::ptrdiff_t>(used + w * (e - K1)),
                      head.begin() + static_cast<std::ptrdiff_t>(used + w * (e - K1 + 1)),
                      v.begin() + static_cast<std::ptrdiff_t>(w * (e + c)));
          }
          used += w * h1;
        });
      }
    });
  }
  for (std::size_t u = 0; u < na; ++u) {
    const std::size_t o = at[u] + u;
    const auto a = static_cast<std::size_t>(add[u].first), b = static_cast<std::size_t>(add[u].second);
    pairs_.j[o] = add[u].second;
    pair_cn_[o] = pair_damping(a, b, two_xi), pair_delta_[o] = 0;
    for (std::size_t c = 0; c < 3; ++c) pair_f_[3 * o + c] = 0;
    if (fr)
      for (std::size_t c = 0; c < 3; ++c) hist_[3 * o + c] = 0;
  }
  for (std::size_t i = 0, u = 0; i <= n; ++i) {
    while (u < na && static_cast<std::size_t>(add[u].first) < i) ++u;
    pairs_.start[i] += static_cast<int>(u);
  }
  // The pair loop's blocks stay valid when no new pair crosses a block boundary (keep_blocks:
  // the usual case with one new pair: ~7 % of the pairs cross at 20000 grains): the row of every
  // pair moves with the insertions, the cross sets (xs_, keyed by j), xchunk_ and the rest are
  // unchanged (update_blocks remakes every structure: 0.6 ms at 20000 grains; twelfth session).
  if (keep_blocks && ghosts_on_) {
    // (no new pair is a cross pair: each reads j's own record)
    for (std::size_t u = 0; u < na; ++u) pair_jr_[at[u] + u] = add[u].second;
  }
  if (keep_blocks) {
    for (std::size_t u = 0; u < na; ++u) pair_i_[at[u] + u] = add[u].first;
    for (auto& c : cand_) c.resize(c.size() + na);
  } else {
    blk_threads_ = -1;
  }
  return true;
}

void System::rebuild_if_needed(bool force, bool moved) {
  const std::size_t n = p.size();
  if (!force && !moved) return;
  if (!force && partial_rebuild()) return;
  // With a storage sort the old list keeps the old slots: the merge below maps the new slots back
  // through `from` (new slot -> old slot).
  const bool sorted = sort_every > 0 && n >= kSortMinGrains && rebuilds % sort_every == 0;
  if (sorted) sort_storage();
  const std::vector<int>& from = sort_perm_;
  const int nt = threads_for(n);
  // The rebuild's parallel loops run on the step's team (no second pool of OpenMP threads
  // waiting, spinning or sleeping next to it, eleventh session): grains in nt equal ranges.
  Team* const tm = nt > 1 ? team_for(static_cast<std::size_t>(nt)) : nullptr;
  const TeamRun team_run = [tm](const std::function<void(std::size_t)>& job) { tm->run(job); };
  auto for_grains = [&](auto&& body) {
    const std::size_t k = tm ? static_cast<std::size_t>(nt) : 1;
    run_on(tm, [&](std::size_t t) { body(n * t / k, n * (t + 1) / k); });
  };
  // The new list and its per-pair arrays go into the buffers of the list before the last (swapped
  // in below), so that a rebuild reuses their memory instead of allocating, zeroing and
  // page-faulting fresh vectors (eighth session).
  PairList& fresh = rb_list_;
  reserve_with_slack(fresh.j, pairs_.size());  // size hint for build_pairs
  build_pairs(p, box, skin, fresh, nt, tm ? &team_run : nullptr, &search_scratch_);
  const std::size_t np = fresh.size();
  // Every per-pair array of the new list, in two passes on the team (each thread over the pairs
  // of its grains), with no spare per-pair buffer (twenty-fourth session: 32 bytes per listed
  // pair fewer resident, the same values). The first pass carries over, with a frictional law,
  // the tangential history and the overlap of the pairs present in both lists (zero for the
  // others; the pair loop relies on "overlap 0 implies zero history"): the history into
  // pair_f_'s buffer and the overlap into pair_cn_'s, whose old values are not read again (the
  // forces are written by the step before any read, c_n is made again for every pair). The
  // buffers then trade places, and the second pass writes c_n (pair_damping, with xi(e_n)
  // computed once) and a zero force into the old overlap's and the old history's buffers. (The
  // spare buffers were held so that a rebuild did not fault in fresh memory: ~0.5 ms per
  // rebuild at 20000 grains, fifteenth session; the trade keeps that.)
  const double two_xi = 2.0 * damping_ratio(params.en);
  const bool fr = frictional();
  std::vector<double>& delta = pair_cn_;
  std::vector<double>& h = pair_f_;
  reserve_with_slack(delta, np), delta.resize(np);  // (every entry is written below)
  if (fr) reserve_with_slack(h, 3 * np), h.resize(3 * np);
  // Where a pair's history comes from: the old rows of the same slots (rows sorted by j: a merge),
  // or after a storage sort those of the old slots: new pair (i, j) is old pair (from[i],
  // from[j]), listed in the row of the smaller old slot (rows of a few pairs; the storage moves
  // little between sorts, so the old rows are read nearly in order). No renumbered copy of the
  // old list (its fresh buffers cost ~3 ms of page faults per sort at 20000 grains).
  enum class Carry { kNone, kSameSlots, kOldSlots };
  const Carry carry = !fr || hist_.empty() ? Carry::kNone : (!sorted ? Carry::kSameSlots : Carry::kOldSlots);
  for_grains([&](std::size_t i0, std::size_t i1) {
    double *const DE = delta.data(), *const H = h.data();
    const int* const OS = pairs_.start.data();
    const int* const OJ = pairs_.j.data();
    for (std::size_t i = i0; i < i1; ++i) {
      int a = carry == Carry::kSameSlots ? OS[i] : 0;
      const int a_end = carry == Carry::kSameSlots ? OS[i + 1] : 0;
      const int oi = carry == Carry::kOldSlots ? from[i] : 0;
      for (int kk = fresh.start[i]; kk < fresh.start[i + 1]; ++kk) {
        const auto k = static_cast<std::size_t>(kk);
        const int j = fresh.j[k];
        DE[k] = 0;
        if (!fr) continue;
        H[3 * k] = H[3 * k + 1] = H[3 * k + 2] = 0;
        int src = -1;  // the pair's index in the old list
        if (carry == Carry::kSameSlots) {
          while (a < a_end && OJ[a] < j) ++a;
          if (a < a_end && OJ[a] == j) src = a;
        } else if (carry == Carry::kOldSlots) {
          const int oj = from[static_cast<std::size_t>(j)];
          const auto lo = static_cast<std::size_t>(std::min(oi, oj));
          const int hi = std::max(oi, oj);
          const int* const at = std::lower_bound(OJ + OS[lo], OJ + OS[lo + 1], hi);
          if (at != OJ + OS[lo + 1] && *at == hi) src = static_cast<int>(at - OJ);
        }
        if (src < 0) continue;
        const auto q = static_cast<std::size_t>(src);
        for (std::size_t c = 0; c < 3; ++c) H[3 * k + c] = hist_[3 * q + c];
        DE[k] = pair_delta_[q];
      }
    }
  });
  pair_delta_.swap(pair_cn_);  // pair_cn_: the old overlaps' buffer
  if (fr) hist_.swap(pair_f_);  // pair_f_: the old history's buffer
  std::swap(pairs_, fresh);  // the old list's buffers are reused by the next rebuild
  reserve_with_slack(pair_cn_, np), reserve_with_slack(pair_f_, 3 * np);
  pair_cn_.resize(np), pair_f_.resize(3 * np);
  for_grains([&](std::size_t i0, std::size_t i1) {
    double *const CN = pair_cn_.data(), *const F = pair_f_.data();
    const int* const S = pairs_.start.data();
    const int* const J = pairs_.j.data();
    for (std::size_t i = i0; i < i1; ++i)
      for (int kk = S[i]; kk < S[i + 1]; ++kk) {
        const auto k = static_cast<std::size_t>(kk);
        CN[k] = pair_damping(i, static_cast<std::size_t>(J[k]), two_xi);
        F[3 * k] = F[3 * k + 1] = F[3 * k + 2] = 0;
      }
  });
  x_ref_ = p.x, y_ref_ = p.y, z_ref_ = p.z;
  search_box_.clear();  // (made again from these references by the next partial rebuild)
  box.image_travel = 0, box.le_strain = 0;
  list_bound_ = 0;
  r_max_ = p.size() ? *std::max_element(p.radius.begin(), p.radius.end()) : 0.0;
  ++rebuilds;
  wall_cand_valid_ = false;
  blk_threads_ = -1;
}

void System::sort_storage() {
  const std::size_t n = p.size();
  // (Its memory kept between sorts, as the rebuild's: fresh vectors cost ~140 page faults per
  // sort at 20000 grains, ~1 ms; seventeenth session.)
  std::vector<int>& perm = sort_perm_;
  spatial_order(p, box, perm, sort_scratch_);
  std::vector<int>& ns = sort_ns_;
  ns.resize(n);
  for (std::size_t s = 0; s < n; ++s) ns[static_cast<std::size_t>(perm[s])] = static_cast<int>(s);
  // In place, cycle by cycle (new v[s] = old v[perm[s]]): the cycles of perm listed once, each
  // as its first slot (stored as ~s) and the slots it takes from; fixed points are left out.
  // (A fresh vector per array cost ~6 ms per sort at 20000 grains, mostly the page faults of ~6
  // MB of new memory: fifteenth session.)
  std::vector<int>& cyc = sort_cyc_;
  cyc.clear();
  {
    std::vector<char>& seen = sort_seen_;
    seen.assign(n, 0);
    for (std::size_t s = 0; s < n; ++s) {
      if (seen[s] || perm[s] == static_cast<int>(s)) continue;
      cyc.push_back(~static_cast<int>(s));
      seen[s] = 1;
      for (auto k = static_cast<std::size_t>(perm[s]); k != s; k = static_cast<std::size_t>(perm[k]))
        cyc.push_back(static_cast<int>(k)), seen[k] = 1;
    }
  }
  auto permute = [&](auto& v) {
    // (Not in use, e.g. before the first evaluation: empty. pack_ and vel_: the grains' records
    // are the first n, the ghosts after them are made again with the list.)
    if (v.size() < n) return;
    using T = typename std::remove_reference_t<decltype(v)>::value_type;
    T held{};
    std::size_t cur = n;  // (no cycle open)
    for (const int c : cyc) {
      if (c < 0) {
        if (cur != n) v[cur] = held;  // closes the previous cycle
        cur = static_cast<std::size_t>(~c), held = v[cur];
      } else {
        v[cur] = v[static_cast<std::size_t>(c)], cur = static_cast<std::size_t>(c);
      }
    }
    if (cur != n) v[cur] = held;
  };
  for (auto* v : p.arrays()) permute(*v);
  permute(fox_), permute(foy_), permute(foz_);
  permute(pack_), permute(vel_);
  permute(id_);
  for (auto& w : wall_contacts_) w.i = ns[static_cast<std::size_t>(w.i)];
  std::sort(wall_contacts_.begin(), wall_contacts_.end(),
            [](const WallContact& a, const WallContact& b) { return a.before(b); });
  wall_cand_valid_ = false;
}

Particles System::particles() const {
  Particles q = p;
  if (id_.size() != p.size()) return q;
  const auto src = p.arrays();
  auto dst = q.arrays();
  for (std::size_t a = 0; a < src.size(); ++a)
    for (std::size_t s = 0; s < id_.size(); ++s) (*dst[a])[static_cast<std::size_t>(id_[s])] = (*src[a])[s];
  return q;
}

std::uint64_t System::state_fingerprint() const {
  // Per grain, a chain over its grain index and every per-grain value (each step a bijection of
  // the chain, so a change of any one value changes it: splitmix64's finaliser, xor, rotate and an
  // odd multiplier); the grains' chains summed (mod 2^64), so that the storage slots are read in
  // order, without a copy into grain order (a copy faulted in ~8 us per fresh page: 316 ms at 1e6
  // grains; this takes 33-35 ms there); then the grain count, the time and the dissipated energy.
  auto mix = [](std::uint64_t z) {
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
    return z ^ (z >> 31);
  };
  auto step = [&](std::uint64_t h, double v) {
    return std::rotl(h ^ mix(std::bit_cast<std::uint64_t>(v)), 29) * 0x9e3779b97f4a7c15ULL;
  };
  const auto arrays = p.arrays();
  std::uint64_t sum = 0;
  for (std::size_t s = 0; s < p.size(); ++s) {
    std::uint64_t h = mix(0x243f6a8885a308d3ULL + static_cast<std::uint64_t>(id(s)));
    for (const auto* a : arrays) h = step(h, (*a)[s]);
    sum += mix(h);
  }
  std::uint64_t h = mix(sum ^ static_cast<std::uint64_t>(p.size()));
  h = step(step(h, time), dissipated);
  return mix(h);
}

bool System::refresh_wall_candidates() {
  bool moved = wall_cand_z_.size() != walls.size();
  for (std::size_t w = 0; w < walls.size() && !moved; ++w)
    moved = std::abs(walls[w].z_base - wall_cand_z_[w]) > 0.5 * skin;
  if (wall_cand_valid_ && !moved) return true;
  // A grain is a candidate of a wall when its surface is within 3.5 skin of the wall's envelope
  // (base + largest tooth height). Until the next refresh a grain moves by at most 2 skin (less
  // than skin from the pair-list reference both at this refresh and later: the list is rebuilt,
  // and the candidates refreshed, before any grain has moved by skin) and a wall by at most
  // skin/2, so any other grain stays more than skin away from the wall: more than the search
  // enlargement 0.5 dt |v_i - v_w|_1 whenever that is below skin (checked at use).
  const double margin = 3.5 * skin;
  wall_cand_.clear();
  const std::size_t n = p.size();
  for (std::size_t i = 0; i < n; ++i)
    for (std::size_t w = 0; w < walls.size(); ++w) {
      const double hz = walls[w].side * (p.z[i] - walls[w].z_base);
      if (hz - p.radius[i] < walls[w].h_max + margin) wall_cand_.emplace_back(int(i), int(w));
    }
  wall_cand_z_.resize(walls.size());
  for (std::size_t w = 0; w < walls.size(); ++w) wall_cand_z_[w] = walls[w].z_base;
  wall_cand_valid_ = true;
  return true;
}

std::vector<std::size_t> System::block_bounds(std::size_t n) {
  // Three blocks, [0, P1), [P1, P2), [P2, n) at a quarter and three quarters of the grains:
  // thread 0 owns the first and the last (b % 2), thread 1 the middle one. With the storage in
  // z quarters (spatial_order) block 1 is the middle half of the box in z and blocks 2 and 0
  // meet through the periodic z boundary, so each thread has half the grains and one cut of cross
  // pairs in its rows (0 -> 1 and 1 -> 2): both phases of a step balance at one boundary.
  std::vector<std::size_t> out;
  if (blocks_for(n) < 3) return out;
  auto at = [&](double f) {
    return std::max<std::size_t>(static_cast<std::size_t>(std::llround(f * static_cast<double>(n) / static_cast<double>(kChunk))), 1) * kChunk;
  };
  const std::size_t p1 = at(0.25), p2 = at(0.75);
  if (p1 < p2 && p2 < n) out = {p1, p2};
  return out;
}

std::vector<std::pair<std::size_t, std::size_t>> System::owned_ranges(std::size_t n, std::size_t team) {
  const std::vector<std::size_t> b = block_bounds(n);
  if (team < 2 || b.size() != 2) {
    const std::size_t k = std::max<std::size_t>(team, 1);
    std::vector<std::pair<std::size_t, std::size_t>> out;
    for (std::size_t t = 0; t < k; ++t) out.emplace_back(n * t / k, n * (t + 1) / k);
    return out;
  }
  // range r belongs to thread r % team: thread 0 blocks 0 and 2, thread 1 block 1
  return {{0, b[0]}, {b[0], b[1]}, {b[1], n}};
}

void System::size_records(std::size_t n) {
  if (pack_.size() >= n) return;
  // Room for the ghosts that update_blocks adds (typically a few per cent of n), so that adding
  // them does not move n records to fresh memory (~2.6 ms of page faults at 20000 grains).
  // (one thread has no ghosts: the slack of the other per-grain arrays, 128 bytes per grain
  // fewer resident for every 4 grains)
  const std::size_t room = threads_for(n) > 1 ? records_with_ghosts(n) : capacity_with_slack(n);
  if (pack_.capacity() < room) pack_.reserve(room), vel_.reserve(room);
  pack_.resize(n), vel_.resize(n);
}

void System::update_blocks(int nt) {
  if (blk_threads_ == nt) return;
  const std::size_t n = p.size(), np = pairs_.size();
  // The blocks of the canonical order (pair_block), the same for every thread count (one thread
  // runs them all), so that the threads give the one-thread bits.
  blk_.assign(1, 0);
  for (std::size_t b : block_bounds(n)) blk_.push_back(b);
  blk_.push_back(n);
  const std::size_t nb = blk_.size() - 1;
  // Cross pairs: a row of block b whose j lies in block b + 1 (another thread's: blocks
  // alternate between the threads). Their j's, each once, are the receiving slots, in the order
  // in which block b's pair loop first reads them, so that it reads the ghosts as one stream (in
  // slot order they cost ~50 ns of misses per cross pair on two threads: fourteenth session).
  // On the step's team (with two threads): thread t makes the cross sets of its blocks (t, t + 2,
  // ...) and fills pair_i_ for its share of the rows; the memory is sized here, by the caller,
  // and kept between calls (xs_ resized, not made again: no fresh pages; fifteenth session).
  xs_.resize(nb);
  xchunk_.assign((n + kChunk - 1) / kChunk, 0);
  ghosts_on_ = nt > 1;
  for (std::size_t b = 0; b < nb; ++b) {
    CrossSet& x = xs_[b];
    x.rx.clear();
    if (b + 1 == nb) {
      x.d0 = x.d1 = 0, x.xo.clear(), x.acc.clear();  // (no block after it)
      continue;
    }
    x.d0 = blk_[b + 1], x.d1 = blk_[b + 2];
    x.xo.assign(x.d1 - x.d0, -1);
    x.rx.reserve(x.d1 - x.d0);  // (at most every grain of the target block)
  }
  reserve_with_slack(pair_i_, np);
  pair_i_.resize(np);
  Team* const tm = nt > 1 ? team_for(static_cast<std::size_t>(nt)) : nullptr;
  run_on(tm, [&](std::size_t t) {
    const std::size_t team = tm ? tm->size() : 1;
    for (std::size_t b = t; b + 1 < nb; b += team) {
      CrossSet& x = xs_[b];
      for (std::size_t c0 = blk_[b]; c0 < blk_[b + 1]; c0 += kChunk) {
        const std::size_t c1 = std::min(c0 + kChunk, blk_[b + 1]);
        for (int k = pairs_.start[c0]; k < pairs_.start[c1]; ++k) {
          const auto j = static_cast<std::size_t>(pairs_.j[static_cast<std::size_t>(k)]);
          if (j < x.d0 || j >= x.d1) continue;
          xchunk_[c0 / kChunk] = 1;
          int& s = x.xo[j - x.d0];
          if (s < 0) s = static_cast<int>(x.rx.size()), x.rx.push_back(static_cast<int>(j));
        }
      }
    }
    int* const PI = pair_i_.data();
    const int* const S = pairs_.start.data();
    for (std::size_t i = n * t / team; i < n * (t + 1) / team; ++i)
      std::fill(PI + S[i], PI + S[i + 1], static_cast<int>(i));
  });
  // Ghosts: with two threads the rows read the receiving grains from copies that their owner
  // writes after its drift (one contiguous stream instead of lines another core has just
  // written), the records after the grains' in pack_ and vel_.
  std::size_t ng = n;
  for (std::size_t b = 0; b + 1 < nb; ++b) {
    CrossSet& x = xs_[b];
    x.acc.assign(6 * x.rx.size(), 0.0);
    x.g0 = ng;
    if (ghosts_on_) ng += x.rx.size();
  }
  reserve_with_slack(pack_, ng), reserve_with_slack(vel_, ng);
  pack_.resize(ng), vel_.resize(ng);
  // The record of j that the pair loop reads for every listed pair (with ghosts): j's own, or
  // for a cross pair its ghost's; by the thread of the pair's block.
  if (ghosts_on_) {
    reserve_with_slack(pair_jr_, np);
    pair_jr_.resize(np);
    run_on(tm, [&](std::size_t t) {
      const std::size_t team = tm ? tm->size() : 1;
      for (std::size_t b = t; b < nb; b += team) {
        const CrossSet& x = xs_[b];
        const auto k0 = static_cast<std::size_t>(pairs_.start[blk_[b]]);
        const auto k1 = static_cast<std::size_t>(pairs_.start[blk_[b + 1]]);
        for (std::size_t k = k0; k < k1; ++k) {
          const int j = pairs_.j[k];
          const auto ju = static_cast<std::size_t>(j);
          pair_jr_[k] = ju >= x.d0 && ju < x.d1 ? static_cast<int>(x.g0) + x.xo[ju - x.d0] : j;
        }
      }
    });
  } else {
    pair_jr_.clear();
  }
  // Candidate buffers of the pair loop (pair_block): the most pairs of any chunk of rows.
  std::size_t most = 0;
  for (std::size_t c0 = 0; c0 < n; c0 += kChunk)
    most = std::max(most, static_cast<std::size_t>(pairs_.start[std::min(c0 + kChunk, n)] - pairs_.start[c0]));
  cand_.resize(nb);
  for (auto& c : cand_) c.resize(most);
  slots_.assign(nb, ThreadSlot{});
  blk_threads_ = nt;
}

void System::add_cross(std::size_t t, std::size_t team) {
  double *const FX = p.fx.data(), *const FY = p.fy.data(), *const FZ = p.fz.data();
  double *const TX = p.tx.data(), *const TY = p.ty.data(), *const TZ = p.tz.data();
  for (std::size_t b = 0; b + 1 < xs_.size(); ++b) {
    if ((b + 1) % team != t) continue;  // (the target block's thread)
    const CrossSet& x = xs_[b];
    const double* const XA = x.acc.data();
    for (std::size_t r = 0; r < x.rx.size(); ++r) {
      const auto m = static_cast<std::size_t>(x.rx[r]);
      const double* const a = XA + 6 * r;
      FX[m] += a[0], FY[m] += a[1], FZ[m] += a[2];
      TX[m] += a[3], TY[m] += a[4], TZ[m] += a[5];
    }
  }
}

Team* System::team_for(std::size_t n) {
  if (!team_ || team_->size() != n) team_ = std::make_shared<Team>(n);
  return team_.get();
}

int System::threads_for(std::size_t n) const {
#ifdef POLYSHEAR_HAVE_OPENMP
  // The blocks of the canonical order (pair_block) on at most kThreadsMax threads.
  return std::min(std::min(blocks_for(n), kThreadsMax), threads > 0 ? threads : omp_get_max_threads());
#else
  (void)n;
  return 1;
#endif
}

namespace {
inline int thread_id() {
#ifdef POLYSHEAR_HAVE_OPENMP
  return omp_get_thread_num();
#else
  return 0;
#endif
}
}  // namespace

template <class Law>
void System::compute_forces(const Law& law) {
  const std::size_t n = p.size();
  const auto t_start = Clock::now();
  // Predicted end-of-step velocities for the dashpot (dashpot_velocity, contact_law.h), from the
  // forces F(t) and F(t - dt) (in a step, the drift loop packs them).
  size_records(n);
  if (fox_.size() != n) fox_ = p.fx, foy_ = p.fy, foz_ = p.fz;
  double vmax1 = 0;  // largest |v|_1 (bounds the wall search)
  for (std::size_t i = 0; i < n; ++i) {
    const double im = 0.5 * dt * p.inv_mass[i];
    vel_[i] = {p.vx[i], p.vy[i], p.vz[i], p.wx[i], p.wy[i], p.wz[i], 0, 0};
    PackedGrain& q = pack_[i];
    q.x = p.x[i], q.y = p.y[i], q.z = p.z[i], q.r = p.radius[i];
    q.vx = dashpot_velocity(p.vx[i], im, p.fx[i], fox_[i]);
    q.vy = dashpot_velocity(p.vy[i], im, p.fy[i], foy_[i]);
    q.vz = dashpot_velocity(p.vz[i], im, p.fz[i], foz_[i]);
    fox_[i] = p.fx[i], foy_[i] = p.fy[i], foz_[i] = p.fz[i];
    vmax1 = std::max(vmax1, std::abs(p.vx[i]) + std::abs(p.vy[i]) + std::abs(p.vz[i]));
  }
  const int nt = threads_for(n);
  update_blocks(nt);
  chunk_diss_.assign((n + kChunk - 1) / kChunk, 0.0);
  fill_ghosts(0, 1);
#pragma omp parallel for schedule(static, 1) num_threads(nt) if (nt > 1)
  for (std::size_t b = 0; b < blk_.size() - 1; ++b) pair_block(law, b, HUGE_VAL, true);
  add_cross(0, 1);
  finish_pairs();
  timing.pairs += seconds(t_start, Clock::now());
  wall_forces(law, vmax1);
}

template <class Law>
void System::pair_block(const Law& law, std::size_t b, double reach_extra, bool store_f) {
  // Canonical order: every grain's force and torque are the sum of its pair terms in increasing
  // pair index, starting from zero (the order of one serial pass over the list that adds each
  // pair to i and subtracts it from j), except that a grain of blocks 1 and 2 sums the terms of
  // its cross pairs apart (below). The dissipated energy is summed per chunk of kChunk rows (in
  // pair order) and the chunk sums in chunk order (finish_pairs). Both orders are independent of
  // the thread count, so every thread count gives the same bits.
  //
  // The blocks: from 512 grains on the rows are split into three blocks at boundaries that depend
  // on the grain count only (block_bounds), run one after the other by one thread; with two,
  // thread 0 runs blocks 0 and 2 and thread 1 block 1 (block b on thread b % 2). A "cross" pair is
  // one whose row lies in block b and whose j in block b + 1 (the other thread's). A grain m of
  // block b + 1 has two sums: its terms from every other pair (in increasing pair index, from
  // zero, in p.f and p.t: block 2's grains get those of block 0's rows and then of their own), and
  // the j-side terms of its cross pairs (in increasing pair index, from zero, in xs_[b].acc),
  // added once after the pair loops (add_cross). Every cross pair is evaluated once, by its row's
  // block, which alone updates its history, overlap, force and dissipation; with two threads it
  // reads j from the ghosts that j's thread copies after its drift. Every grain's force and torque
  // are written by the thread of its block only (the sums of the cross terms by the row's thread,
  // then added by j's after a barrier), and no per-pair cache line is written by two threads. The
  // order depends on the blocks, never on the thread count: the same bits.
  const std::size_t np = pairs_.size();
  const PackedGrain* const PK = pack_.data();
  const PackedVelocity* const PV = vel_.data();
  const PairGeo g{box.lx,    box.ly,    box.lz,    0.5 * box.lx, 0.5 * box.ly, 0.5 * box.lz,
                  dt,        box.periodic_z, box.lees_edwards, box.le_offset, box.le_velocity};
  // Raw pointers: the loops below write through them, and plain locals let the compiler keep
  // them in registers (no reloads of the vectors' data pointers after every store).
  const int* const PS = pairs_.start.data();
  const int* const PJ = pairs_.j.data();
  const int* const PI = pair_i_.data();
  const double* const CN = pair_cn_.data();
  double* const PF = pair_f_.data();
  double* const PD = pair_delta_.data();
  double* const HI = Law::kHistory ? hist_.data() : nullptr;
  const double* R = p.radius.data();
  double *const FX = p.fx.data(), *const FY = p.fy.data(), *const FZ = p.fz.data();
  double *const TX = p.tx.data(), *const TY = p.ty.data(), *const TZ = p.tz.data();
  double* const CD = chunk_diss_.data();
  const std::size_t b0 = blk_[b], b1 = blk_[b + 1];
  CrossSet& xs = xs_[b];
  const bool GH = ghosts_on_;  // (two threads: the cross pairs' j from the ghosts, pair_jr_)
  const int* const PJR = GH ? pair_jr_.data() : nullptr;
  const int* const XO = xs.xo.data();
  double* const XA = xs.acc.data();
  const std::size_t cd0 = xs.d0, cd1 = xs.d1;  // the cross pairs' j: [cd0, cd1)
  // The spring energy 0.5 kt |h|^2 a contact's tangential history holds (J). When the contact
  // opens the model drops the spring, so that energy is booked as dissipated (a released contact
  // can still hold a stretched spring: the dashpot's tensile force keeps the Coulomb cap open).
  auto released = [&](std::size_t k) -> double {
    if constexpr (Law::kHistory) {
      return spring_energy(law.kt, &HI[3 * k]);
    } else {
      (void)k;
      return 0.0;
    }
  };
  // Clears a pair that does not touch (only when it did before: PD == 0 implies zero history)
  // and returns the spring energy it released.
  auto clear = [&](std::size_t k) -> double {
    double rel = 0;
    if (PD[k] != 0) {
      rel = released(k);
      PD[k] = 0;
      if (store_f) PF[3 * k] = PF[3 * k + 1] = PF[3 * k + 2] = 0;
      if constexpr (Law::kHistory) HI[3 * k] = HI[3 * k + 1] = HI[3 * k + 2] = 0;
    }
    return rel;
  };
  // The sums start from zero: at the first block of each thread (b < 2), that thread's blocks
  // (b, b + 2, ...: the rows of block 0 add onto block 2's grains directly).
  if (b < 2)
    for (std::size_t e = b; e + 1 < blk_.size(); e += 2) {
      const std::size_t e0 = blk_[e], e1 = blk_[e + 1];
      std::fill(FX + e0, FX + e1, 0.0), std::fill(FY + e0, FY + e1, 0.0), std::fill(FZ + e0, FZ + e1, 0.0);
      std::fill(TX + e0, TX + e1, 0.0), std::fill(TY + e0, TY + e1, 0.0), std::fill(TZ + e0, TZ + e1, 0.0);
    }
  // The batch's lanes: zeroed once per thread (the law reads every lane of a batch, other kinds
  // keep their values: zeros at first, then those of earlier pairs), not at every call (25 kB,
  // three calls per step: ~1 % of a 760-grain cell's run; sixteenth session).
  static thread_local Staged st{};
  // The sums of the cross terms of this block's rows.
  std::fill(xs.acc.begin(), xs.acc.end(), 0.0);
#if defined(__SSE2__)
  // With two threads: every ghost record this block's rows read, requested at once at the
  // block's start (their owner wrote them with non-temporal stores: they come from memory), so
  // that they are in the cache when the rows with cross pairs come (~1 % of a two-thread step at
  // 20000 grains in the fast state, 3 x 8-10 paired rounds: 0.988-0.990; requesting them one to
  // four chunks ahead of their rows gave nothing, sixteenth session).
  if (GH)
    for (std::size_t r = 0; r < xs.rx.size(); ++r) {
      _mm_prefetch(reinterpret_cast<const char*>(PK + xs.g0 + r), _MM_HINT_T0);
      _mm_prefetch(reinterpret_cast<const char*>(PV + xs.g0 + r), _MM_HINT_T0);
    }
#endif
  std::size_t my_fail = np;
  // The rows, chunk by chunk in two compiled variants: with cross pairs and without (xchunk_).
  // Two passes per chunk of rows. The first (cheap, without unpredictable branches) keeps the
  // pairs that can do anything in this step: those within the exact reach test of pair_geometry
  // (the same operations, so the same decision; for Lees-Edwards pairs through z = 0 / lz, whose
  // x image the pass wraps without pair_geometry's floor(), a superset; seventeenth session:
  // they were all kept before, ~5 us per step of block 0 at 20000 grains), and those that
  // touched before (PD != 0: they must be cleared). Every other pair would
  // give kind 0 with nothing to clear. The second evaluates the kept pairs in pair order, each
  // grain's sums therefore in the same order as one pass over the list: the same bits.
  Cand* const CA = cand_[b].data();
  const bool prefetch_j = p.size() >= kPrefetchMinGrains;
  const bool prefetch_far = p.size() >= far_prefetch_min_grains;
  const int block_end = PS[b1];  // (the requests stay within this block's pairs)
  const double reach_tol = 1 + 1e-9, sup_tol = 1 + 1e-6;
  const bool sup = reach_extra < HUGE_VAL;
  // One chunk of rows; kCross: the chunk has cross pairs (xchunk_).
  auto rows = [&](auto cross_pairs, std::size_t c0) {
    constexpr bool kCross = decltype(cross_pairs)::value;
    {
      const std::size_t c1 = std::min(c0 + kChunk, b1);
      std::size_t nc = 0;
      // Flat loops over the chunk's pairs (the rows are short: a loop per row costs a
      // mispredicted exit per row), in slices of kSlice pairs: the decisions element-wise
      // (vectorised, with gathers of the packed records), then the kept pairs in pair order.
      const double pz = g.pz ? 1.0 : 0.0, hlx = g.hlx, hly = g.hly, hlz = g.hlz;
      const double lx = g.lx, ly = g.ly, lzp = g.lz * pz, gdt = g.dt;
      const bool le = g.le;
      const double le_off = g.le_off, le_vel = g.le_vel, le_reach = gdt * std::abs(g.le_vel);
      const double lef = le ? 1.0 : 0.0;
      // The records the two passes read for j: with two threads, in a chunk with cross pairs,
      // pair_jr_ (a cross pair's j from its ghost, pack_[xs.g0 + r]); otherwise j's own.
      const int* const PJD = kCross && GH ? PJR : PJ;
      for (int s0 = PS[c0], k_end = PS[c1]; s0 < k_end; s0 += static_cast<int>(kSlice)) {
        const int s1 = std::min(s0 + static_cast<int>(kSlice), k_end);
#if defined(__SSE2__)
        // (very large systems: every line of a far j that the pairs kFarPrefetchPairs ahead will
        // touch, requested now; a cross pair's sums go to XA instead of j's, whose lines belong
        // to another thread's block: not requested)
        if (prefetch_far)
          for (int kk = s0 + kFarPrefetchPairs, e = std::min(s1 + kFarPrefetchPairs, block_end); kk < e; ++kk) {
            const int j = PJ[kk];
            if (j - PI[kk] < kFarPrefetchReach) continue;
            const int jr = PJD[kk];
            _mm_prefetch(reinterpret_cast<const char*>(PK + jr), _MM_HINT_T0);
            _mm_prefetch(reinterpret_cast<const char*>(PV + jr), _MM_HINT_T0);
            if (static_cast<std::size_t>(j) >= cd0 && static_cast<std::size_t>(j) < cd1) continue;
            for (const double* a : {FX, FY, FZ, TX, TY, TZ}) _mm_prefetch(reinterpret_cast<const char*>(a + j), _MM_HINT_T0);
          }
#endif
        int KF[kSlice];
        // The squared distance of the packed records of pair kk (minimum image), with kz the
        // image of j in z (Lees-Edwards only: +-1 for a pair through z = 0 / lz, whose x is
        // then shifted by kz le_offset, as in pair_geometry; 0 otherwise). The x difference
        // then lies in (-2 lx, 2 lx): two branch-free wraps give its minimum image, which
        // differs from pair_geometry's floor() form at most in round-off (covered by sup_tol
        // below). For every other pair the second wrap changes nothing (d - 0 + 0: at most the
        // sign of a zero, which the square does not see).
        auto dist2 = [&](const PackedGrain& pi, const PackedGrain& pj, double& kz) {
          const double ddx0 = pj.x - pi.x, ddy = pj.y - pi.y, dzr = pj.z - pi.z;
          kz = lef * ((dzr > hlz ? 1.0 : 0.0) - (dzr < -hlz ? 1.0 : 0.0));
          const double ddx = ddx0 - kz * le_off;
          const double dx = near_image_select(near_image_select(ddx, lx, hlx), lx, hlx);
          const double dy = near_image_select(ddy, ly, hly);
          const double dz = near_image_select(dzr, lzp, hlz);
          return dx * dx + dy * dy + dz * dz;
        };
        // In a step (sup): a superset of the exact decision without the velocities (4 of its 7
        // gathered fields): dt |dv|_1 <= reach_extra for every pair, and the tolerance 1e-6
        // covers the round-off of that bound (a NaN or infinite bound, as after a blow-up, takes
        // the exact decision: sup is false). A pair
        // kept by it that the exact test would drop gives kind 0 in the geometry stage with
        // nothing to clear (PD == 0): the same bits. Otherwise the exact decision.
        // (With two threads a cross pair's j belongs to another thread's block, whose records
        // that thread has just written: its ghost, a copy that thread wrote for this loop,
        // stands in for it. Keeping every cross pair instead, without reading its j here, and
        // finding the ghost through xo here each cost ~10 us per block at 20000 grains:
        // sixteenth session.)
        auto decide = [&](auto superset) {
          constexpr bool kSup = decltype(superset)::value;
#pragma omp simd
          for (int kk = s0; kk < s1; ++kk) {
            const PackedGrain& pi = PK[PI[kk]];
            const PackedGrain& pj = PK[PJD[kk]];
            double kz;
            const double r2 = dist2(pi, pj, kz);
            bool near;
            if constexpr (kSup) {
              // (a pair through z = 0 / lz also moves at the images' velocity: dt |le_velocity|)
              const double reach = pi.r + pj.r + (reach_extra + std::abs(kz) * le_reach);
              near = !(r2 > reach * reach * sup_tol);
            } else {
              const double dvx = pi.vx - pj.vx + kz * le_vel, dvy = pi.vy - pj.vy, dvz = pi.vz - pj.vz;
              const double reach = pi.r + pj.r + gdt * (std::abs(dvx) + std::abs(dvy) + std::abs(dvz));
              near = !(r2 > reach * reach * (kz != 0 ? sup_tol : reach_tol));
            }
            // (and the pairs that touched before, whatever their distance: they must be cleared)
            KF[kk - s0] = (near | (PD[kk] != 0)) ? 1 : 0;
          }
        };
        if (sup) decide(std::true_type{});
        else decide(std::false_type{});
        for (int kk = s0; kk < s1; ++kk) {
          CA[nc] = {kk, PI[kk]};
          nc += static_cast<std::size_t>(KF[kk - s0]);
        }
      }
      // The kept pairs in batches of kBatch, in three stages: geometry (every pair of the batch,
      // independent iterations, so that the square roots and divisions of consecutive pairs
      // overlap; the contacts' kinematics and history go into the batch's arrays), the contact
      // law on the whole batch, element-wise (Law::evaluate_batch: vectorised, evaluate()'s bits
      // in every lane), then in pair order the sums onto the grains, the pair records, the
      // history and the dissipation.
      double part = 0;
      for (std::size_t c0b = 0; c0b < nc; c0b += kBatch) {
        const std::size_t nbt = std::min(nc - c0b, kBatch);
        Staged& B = st;
#if defined(__SSE2__)
        // (large systems: the next batch's mid-step velocities of j requested now; below
        // kPrefetchMinGrains they are in the cache anyway and the requests cost more)
        if (prefetch_j)
          for (std::size_t c = c0b + kBatch; c < std::min(nc, c0b + 2 * kBatch); ++c)
            _mm_prefetch(reinterpret_cast<const char*>(PV + PJD[CA[c].k]), _MM_HINT_T0);
#endif
        for (std::size_t c = 0; c < nbt; ++c) {
          const auto k = static_cast<std::size_t>(CA[c0b + c].k);
          const auto i = static_cast<std::size_t>(CA[c0b + c].i);
          const auto j = static_cast<std::size_t>(PJ[k]);
          const bool cross = kCross && j >= cd0 && j < cd1;
          const int r = cross ? XO[j - cd0] : -1;
          B.entry[c] = r;
          const auto jr = static_cast<std::size_t>(PJD[k]);  // (a cross pair's: its ghost)
          const PackedGrain& pj = PK[jr];
          B.rj[c] = pj.r;
          ContactKinematics ck;
          PairEval o;
          pair_geometry(g, PK[i], pj, PV[i], PV[jr], CN[k], ck, o);
          B.stage(c, o, ck, Law::kHistory ? HI + 3 * k : nullptr);
        }
        law.evaluate_batch(B, nbt, g.dt);
        for (std::size_t c = 0; c < nbt; ++c) {
          const int kind = B.kind[c];
          const auto k = static_cast<std::size_t>(CA[c0b + c].k);
          const auto i = static_cast<std::size_t>(CA[c0b + c].i);
          const auto j = static_cast<std::size_t>(PJ[k]);
          const bool cross = kCross && B.entry[c] >= 0;
          if (kind == 0) {
            const double rel = clear(k);
            if (rel != 0) part += rel;
          } else {
            const double fx = B.fx[c], fy = B.fy[c], fz = B.fz[c];
            // Energy dissipated in the step: the law's, plus the spring of a contact that has
            // just opened (kind 1 after a contact).
            part += kind == 1 && PD[k] > 0 ? B.diss[c] + released(k) : B.diss[c];
            FX[i] += fx, FY[i] += fy, FZ[i] += fz;
            double* const xa = cross ? XA + 6 * B.entry[c] : nullptr;
            if (!cross) FX[j] -= fx, FY[j] -= fy, FZ[j] -= fz;
            else xa[0] -= fx, xa[1] -= fy, xa[2] -= fz;
            if (store_f) PF[3 * k] = fx, PF[3 * k + 1] = fy, PF[3 * k + 2] = fz;
            if (kind == 1) {
              PD[k] = -1;  // marks a force without contact (reduced, never exported)
              if constexpr (Law::kHistory) HI[3 * k] = HI[3 * k + 1] = HI[3 * k + 2] = 0;
            } else {
              const double delta = B.delta[c];
              PD[k] = delta;
              const double ri = R[i];
              if constexpr (Law::kHistory) {
                HI[3 * k] = B.hx[c], HI[3 * k + 1] = B.hy[c], HI[3 * k + 2] = B.hz[c];
                const double cx = B.cx[c], cy = B.cy[c], cz = B.cz[c];
                const double ai = ri - 0.5 * delta;
                TX[i] += ai * cx, TY[i] += ai * cy, TZ[i] += ai * cz;
                // (j's radius from its packed record, not R[j]: one line fewer for a j far
                // from i; 0.99 at 1e5 and 5000, twentieth session)
                const double aj = B.rj[c] - 0.5 * delta;
                if (!cross) TX[j] += aj * cx, TY[j] += aj * cy, TZ[j] += aj * cz;
                else xa[3] += aj * cx, xa[4] += aj * cy, xa[5] += aj * cz;
              }
              if (delta > kMaxOverlapFraction * std::min(ri, B.rj[c])) my_fail = std::min(my_fail, k);
            }
          }
        }
      }
      CD[c0 / kChunk] = part;
    }
  };
  for (std::size_t c0 = b0; c0 < b1; c0 += kChunk) {
    if (xchunk_[c0 / kChunk]) rows(std::true_type{}, c0);
    else rows(std::false_type{}, c0);
  }
  slots_[b].fail = my_fail;
}

void System::fill_ghosts(std::size_t t, std::size_t team) {
  if (!ghosts_on_) return;
  for (std::size_t b = 1; b + 1 < blk_.size(); ++b)
    if (b % team == t) fill_ghost_range(b, blk_[b], blk_[b + 1]);
#if defined(__SSE2__)
  _mm_sfence();  // (before the barrier that publishes the ghosts)
#endif
}

void System::fill_ghost_range(std::size_t b, std::size_t c0, std::size_t c1) {
  // The receiving grains of block b are those of the cross pairs of block b - 1's rows.
  const CrossSet& x = xs_[b - 1];
  const int* const XO = x.xo.data();
  for (std::size_t m = c0; m < c1; ++m) {
    const int r = XO[m - x.d0];
    if (r < 0) continue;
    const std::size_t gr = x.g0 + static_cast<std::size_t>(r);
#if defined(__SSE2__)
    // Non-temporal stores: the ghost lines were last read by the other thread's core, and a
    // normal store would first fetch each of them back (one round trip per line).
    const auto* src_g = reinterpret_cast<const __m128i*>(&pack_[m]);
    const auto* src_v = reinterpret_cast<const __m128i*>(&vel_[m]);
    auto* dst_g = reinterpret_cast<__m128i*>(&pack_[gr]);
    auto* dst_v = reinterpret_cast<__m128i*>(&vel_[gr]);
    for (int w = 0; w < 4; ++w) _mm_stream_si128(dst_g + w, _mm_load_si128(src_g + w));
    for (int w = 0; w < 4; ++w) _mm_stream_si128(dst_v + w, _mm_load_si128(src_v + w));
#else
    pack_[gr] = pack_[m], vel_[gr] = vel_[m];
#endif
  }
}

void System::finish_pairs() {
  const std::size_t np = pairs_.size();
  std::size_t fail_k = np;  // first pair (in list order) whose overlap is too large
  for (const ThreadSlot& s : slots_) fail_k = std::min(fail_k, s.fail);
  if (fail_k < np && failure_.empty()) {
    std::size_t i = 0;
    while (static_cast<std::size_t>(pairs_.start[i + 1]) <= fail_k) ++i;
    std::ostringstream m;
    m << "overlap " << pair_delta_[fail_k] << " m between particles " << id(i) << " and "
      << id(static_cast<std::size_t>(pairs_.j[fail_k]))
      << " exceeds " << kMaxOverlapFraction << " of the smaller radius";
    failure_ = m.str();
  }
  for (double d : chunk_diss_) dissipated += d;
}

template <class Law>
void System::wall_forces(const Law& law, double vmax1) {
  const auto t_pairs = Clock::now();
  const std::size_t n = p.size();
  const double* const X = p.x.data();
  const double* const Z = p.z.data();
  const double* const R = p.radius.data();
  const PackedGrain* const PK = pack_.data();
  // --- walls (particle order, then wall, then feature) ---------------------------------------
  for (auto& w : walls) w.fx = w.fy = w.fz = 0;
  wall_scratch_.clear();
  std::size_t old = 0;
  const auto& prev = wall_contacts_;
  // Only (grain, wall) candidates within reach are examined (see refresh_wall_candidates); when
  // the velocity bound does not hold, every grain is (the same result, in the same order).
  double wv = 0;
  for (const auto& w : walls) wv = std::max(wv, std::abs(w.vx) + std::abs(w.vy) + std::abs(w.vz));
  const double two_xi = 2.0 * damping_ratio(params.en);  // c_n = two_xi sqrt(m kn) (wall: m_eff = m)
  const bool use_cand = refresh_wall_candidates() && 0.5 * dt * (vmax1 + wv) < skin;
  const std::size_t n_cand = use_cand ? wall_cand_.size() : n * walls.size();
  for (std::size_t q = 0; q < n_cand; ++q) {
    {
      const std::size_t i = use_cand ? static_cast<std::size_t>(wall_cand_[q].first) : q / walls.size();
      const std::size_t wi = use_cand ? static_cast<std::size_t>(wall_cand_[q].second) : q % walls.size();
      Wall& w = walls[wi];
      touch_scratch_.clear();
      const double reach = 0.5 * dt * (std::abs(p.vx[i] - w.vx) + std::abs(p.vy[i] - w.vy) +
                                       std::abs(p.vz[i] - w.vz));
      touching_features(w, X[i], Z[i], R[i] + reach, box.lx, touch_scratch_);
      for (WallTouch& t : touch_scratch_) {
        t.delta -= reach;  // features were searched with the radius enlarged by `reach`
        const double vn_w = (PK[i].vx - w.vx) * t.nx + (PK[i].vz - w.vz) * t.nz;
        const double weight = boundary_weight(t.delta, vn_w, dt);
        if (weight <= 0) continue;
        if (t.delta <= 0) {  // dashpot share of the step just before touching / after release
          const double fn = weight * (two_xi * std::sqrt(p.mass[i] * params.kn)) * vn_w;
          dissipated += fn * vn_w * dt;
          p.fx[i] += -fn * t.nx, p.fz[i] += -fn * t.nz;
          w.fx += fn * t.nx, w.fz += fn * t.nz;
          continue;
        }
        WallContact wc{};
        wc.i = static_cast<int>(i), wc.wall = static_cast<int>(wi), wc.feature = t.feature;
        while (old < prev.size() && prev[old].before(wc)) ++old;
        if constexpr (Law::kHistory) {
          if (old < prev.size() && prev[old].i == wc.i && prev[old].wall == wc.wall &&
              prev[old].feature == wc.feature)
            for (int c = 0; c < 3; ++c) wc.h[c] = prev[old].h[c];
        }
        ContactKinematics c;
        c.delta = t.delta;
        c.nx = t.nx, c.ny = 0, c.nz = t.nz;
        const double a = t.dist;  // arm: centre -> contact point on the wall surface
        const double sx = a * p.wx[i], sy = a * p.wy[i], sz = a * p.wz[i];
        c.vx = p.vx[i] - w.vx + (sy * c.nz - sz * c.ny);
        c.vy = p.vy[i] - w.vy + (sz * c.nx - sx * c.nz);
        c.vz = p.vz[i] - w.vz + (sx * c.ny - sy * c.nx);
        c.cn = two_xi * std::sqrt(p.mass[i] * params.kn);
        c.weight = weight;
        c.vn_damp = vn_w;
        double fx, fy, fz, fn, de;
        law.evaluate(c, dt, wc.h, fx, fy, fz, fn, de);
        dissipated += de;
        p.fx[i] += fx, p.fy[i] += fy, p.fz[i] += fz;
        p.tx[i] += a * (c.ny * fz - c.nz * fy);
        p.ty[i] += a * (c.nz * fx - c.nx * fz);
        p.tz[i] += a * (c.nx * fy - c.ny * fx);
        w.fx -= fx, w.fy -= fy, w.fz -= fz;
        wc.fx = fx, wc.fy = fy, wc.fz = fz;
        wc.lx = a * c.nx, wc.ly = 0, wc.lz = a * c.nz;
        wc.delta = t.delta;
        wall_scratch_.push_back(wc);
        if (t.delta > kMaxOverlapFraction * R[i] && failure_.empty()) {
          std::ostringstream m;
          m << "overlap " << t.delta << " m between particle " << id(i) << " and wall " << wi
            << " exceeds " << kMaxOverlapFraction << " of its radius";
          failure_ = m.str();
        }
      }
    }
  }
  if constexpr (Law::kHistory) {
    // Wall contacts of the last step that are gone release their spring energy (as pairs do).
    std::size_t q = 0;
    for (const auto& c : prev) {
      while (q < wall_scratch_.size() && wall_scratch_[q].before(c)) ++q;
      const bool kept = q < wall_scratch_.size() && !c.before(wall_scratch_[q]);
      if (!kept) dissipated += spring_energy(law.kt, c.h);
    }
  }
  wall_contacts_.swap(wall_scratch_);
  // Work done on the grains by the moving walls during the step (J).
  for (const auto& w : walls) wall_work -= (w.fx * w.vx + w.fy * w.vy + w.fz * w.vz) * dt;
  timing.walls += seconds(t_pairs, Clock::now());
}
std::string System::grain_failure(std::size_t i) const {
  const double s = p.x[i] + p.y[i] + p.z[i] + p.vx[i] + p.vy[i] + p.vz[i] + p.wx[i] + p.wy[i] + p.wz[i];
  if (!std::isfinite(s)) {
    // Velocities are integrated first, so a non-finite velocity is the origin.
    const char* q = !std::isfinite(p.vx[i] + p.vy[i] + p.vz[i])   ? "velocity"
                    : !std::isfinite(p.wx[i] + p.wy[i] + p.wz[i]) ? "angular velocity"
                                                                  : "position";
    std::ostringstream m;
    m << "step " << step_count << ": particle " << id(i) << ": " << q << " is not finite";
    return m.str();
  }
  for (std::size_t w = 0; w < walls.size(); ++w)
    if (walls[w].side * (p.z[i] - walls[w].z_base) <= 0) {
      std::ostringstream m;
      m << "step " << step_count << ": particle " << id(i) << ": position z = " << p.z[i]
        << " m has left the cell through wall " << w << " (base z = " << walls[w].z_base << " m)";
      return m.str();
    }
  return {};
}

void System::check_state() const {
  const std::size_t n = p.size();
  // Fast parallel scan; the serial loop below (which names the first culprit) runs only on a failure.
  int bad = failure_.empty() ? 0 : 1;
#pragma omp parallel for schedule(static) reduction(| : bad) num_threads(threads_for(n))
  for (std::size_t i = 0; i < n; ++i) {
    const double s = p.x[i] + p.y[i] + p.z[i] + p.vx[i] + p.vy[i] + p.vz[i] + p.wx[i] + p.wy[i] + p.wz[i];
    int b = std::isfinite(s) ? 0 : 1;
    for (const auto& w : walls) b |= w.side * (p.z[i] - w.z_base) <= 0 ? 1 : 0;
    bad |= b;
  }
  if (!bad) return;
  for (std::size_t i = 0; i < n; ++i) {
    const std::string m = grain_failure(i);
    if (!m.empty()) throw RuntimeFailure(m);
  }
  if (!failure_.empty()) {
    throw RuntimeFailure("step " + std::to_string(step_count) + ": " + failure_);
  }
}

template <class Law>
void System::step_impl(const Law& law, bool drift_done, bool fuse_next) {
  const std::size_t n = p.size();
  const double h = 0.5 * dt;
  const auto t0 = Clock::now();
  // One parallel region per step (threads > 1; docs/performance.md): every thread owns the grains
  // of its pair-list blocks (update_blocks) for the half kicks, the drift and the pair forces, so
  // the threads meet only after the drift (the list check needs every displacement, the pair
  // forces every position), after the pair forces (a grain needs the sums of its cross terms that
  // the other thread's pair loop makes: add_cross) and, with walls, around the serial wall loop.
  //
  // Half kick and drift, fused with the Verlet-list displacement check. Every grain's
  // displacement u_i is taken relative to the affine flow of the Lees-Edwards strain s since the
  // last full build (Box::le_strain; s = 0 without Lees-Edwards images): w_i = r_i - r_ref,i -
  // s z_ref,i e_x, against the grains' list references (the last full build, or a partial rebuild
  // for the grains it refreshed). For a pair (i, j) and an image of j, with d0 the separation of
  // their references across the images of the last full build, the separation now is exactly
  // d = d0 + w_j - w_i + s d0_z e_x + (the images' own travel, Box::image_travel). A pair not in
  // the list had |d0| >= r_i + r_j + skin; it can touch only if |d_z| < r_i + r_j, i.e. |d0_z| <
  // r_i + r_j + |w_i| + |w_j|; so its gap has closed by at most (1 + |s|)(u_1 + u_2) +
  // 2 |s| r_max + travel (gap_bound; u_1, u_2 the two largest), and the list stays valid while
  // that is < skin. (2 u_1, the usual bound, rebuilds earlier whenever one fast grain leads the
  // others; and without the affine frame, the streaming of a tall box, rate lz, would use up the
  // skin.) The drift also packs what the pair kernel reads: positions, radii and the predicted
  // velocities from the forces of this and the previous evaluation.
  //
  // Fused steps (run(), without walls): drift_done means that the previous step's tail has made
  // this step's half kick and drift (below, fuse_next: in the same pass over the grains as its
  // second half kick, chunk by chunk); the box, the force buffers and the drift's results
  // (next_drift_, the ghosts) were set at its end.
  if (!drift_done) {
    box.advance_le(dt);  // Lees-Edwards image offset at t + dt (no-op otherwise)
    if (fox_.size() != n) fox_ = p.fx, foy_ = p.fy, foz_ = p.fz;
    // The forces of the last evaluation become the previous ones: a swap instead of a copy (fox_
    // now holds F(t), p.f F(t - dt); the drift reads both, the pair loop clears p.f and sums the
    // new forces into it). Before the threads start, so no thread sees a half-done swap.
    p.fx.swap(fox_), p.fy.swap(foy_), p.fz.swap(foz_);
  }
  // The box of the next step's drift when this step makes it (fuse_next; the pair loop of this
  // step reads `box`; made again after a rebuild, which resets the strain and the travel).
  Box next_box = box;
  if (fuse_next) next_box.advance_le(dt);
  size_records(n);
  chunk_diss_.resize((n + kChunk - 1) / kChunk);  // every entry is written by the pair loop
  const int nt = threads_for(n);
  update_blocks(nt);
  if (fuse_next) {
    next_drift_.assign(static_cast<std::size_t>(std::max(nt, 1)), DriftResult{});
    fused_fail_.assign(static_cast<std::size_t>(std::max(nt, 1)), {});
  }
  Clock::time_point t1, t2, t3;
  bool rebuild = false;
  double reach_extra = HUGE_VAL;  // (set after the drift)
  double vmax1 = 0, zlo = -HUGE_VAL, zhi = HUGE_VAL;
  int bad = 0;
  // The team (threads > 1): job(t) on every thread, sync() its barrier.
  Team* const tm = nt > 1 ? team_for(static_cast<std::size_t>(nt)) : nullptr;
  auto sync = [tm] {
    if (tm) tm->barrier();
  };
  auto run = [tm](const std::function<void(std::size_t)>& job) { run_on(tm, job); };
  // The first half kick and the drift of the grains [c0, c1) (one chunk of kChunk at most), in
  // the box bx, with the forces F(t) ft and F(t - dt) fo, their list check and speeds into a.
  struct DriftAcc {
    Top2 top;               // the two largest squared displacements
    double vm = 0, qm = 0;  // the largest |v|_1 and |v_dashpot|_1
    int pos_bad = 0;        // a non-finite position (see the wrap below)
    DriftResult result() const { return {top.a, top.b, vm, qm, pos_bad}; }
  };
  using Forces = std::array<const std::vector<double>*, 3>;
  auto drift_chunk = [&](const Box& bx, const Forces& ft, const Forces& fo, std::size_t c0, std::size_t c1, DriftAcc& a) {
    const double lx = bx.lx, ly = bx.ly, lz = bx.lz, hx = 0.5 * lx, hy = 0.5 * ly, hz = 0.5 * lz;
    const bool pz = bx.periodic_z;
    const double strain = bx.le_strain;  // (the affine frame of the displacements)
    double *const XR = x_ref_.data(), *const ZR = z_ref_.data();
    const double* const YR = y_ref_.data();
    double *const PX = p.x.data(), *const PY = p.y.data(), *const PZ = p.z.data();
    double* const VX = p.vx.data();
    const double *const VY = p.vy.data(), *const VZ = p.vz.data();
    const double *const WX = p.wx.data(), *const WY = p.wy.data(), *const WZ = p.wz.data();
    PackedVelocity* const PV = vel_.data();
    const double step = dt;
    PackedGrain* const PK = pack_.data();
    const double *const FX = ft[0]->data(), *const FY = ft[1]->data(), *const FZ = ft[2]->data();  // F(t)
    const double *const OX = fo[0]->data(), *const OY = fo[1]->data(), *const OZ = fo[2]->data();  // F(t - dt)
    const double *const IM = p.inv_mass.data(), *const RA = p.radius.data();
    // In chunks of kChunk grains, so that the drift reads what the kick has just written. Five
    // passes per chunk, each grain's operations those of one pass in grain order (the same
    // bits): (1) the new positions, element-wise (vectorised), flagging a chunk in which a grain
    // leaves the wrap's fast path; (2) only then, the wrap of every grain of the chunk (for a
    // grain inside the box it changes nothing, as Box::wrap1's fast path); (3) the displacements
    // since the list references and the predicted velocities, element-wise; (4) the packed
    // records; (5) the two largest displacements and the largest speeds (with AVX-512, (3)-(5)
    // are one pass, below).
    const double wlx = 0.999999 * lx, wly = 0.999999 * ly;
    const double wlz = bx.lees_edwards ? lz : (pz ? 0.999999 * lz : HUGE_VAL);
    const double zmin = bx.lees_edwards || pz ? 0.0 : -HUGE_VAL;
    const double lzp = pz ? lz : 0.0;  // (0: z not periodic)
    alignas(64) double D2[kChunk], V1[kChunk], Q1[kChunk], QX[kChunk], QY[kChunk], QZ[kChunk];
    half_kick(p, h, c0, c1, *ft[0], *ft[1], *ft[2]);
    int out = 0;
#pragma omp simd reduction(| : out)
    for (std::size_t i = c0; i < c1; ++i) {
      const double x = PX[i] + VX[i] * step, y = PY[i] + VY[i] * step, z = PZ[i] + VZ[i] * step;
      PX[i] = x, PY[i] = y, PZ[i] = z;
      out |= ((x >= 0) & (x < wlx) & (y >= 0) & (y < wly) & (z >= zmin) & (z < wlz)) ? 0 : 1;
    }
    if (out) {
      for (std::size_t i = c0; i < c1; ++i) {
        double x = PX[i], y = PY[i], z = PZ[i];
        // (A non-finite position always lands here: it fails the box test above when z is
        // periodic; the scan after the kick then needs only the velocities.)
        a.pos_bad |= std::isfinite(x + y + z) ? 0 : 1;
        if (bx.lees_edwards) {
          // Crossing z: re-enters shifted by the image offset with vx changed by the image
          // velocity; its list reference moves with it, by the offset of the last full
          // build's images (le_offset - strain lz) in x and by lz in z, so that the
          // displacement relative to the affine flow, x - XR - strain ZR, is unchanged.
          const int k = bx.wrap_le(x, y, z);
          if (k != 0) {
            VX[i] -= k * bx.le_velocity;
            double xr = XR[i] - k * (bx.le_offset - strain * lz);
            Box::wrap1(xr, lx);
            XR[i] = xr, ZR[i] -= k * lz;
            // The partial rebuilds' search finds a reference only inside its chunk's box: grown
            // to the moved one (a chunk of 64 slots lies in one thread's rows). Without it, a
            // fast grain's search missed a grain that had crossed z since the boxes were made:
            // a touching pair never listed (twenty-fourth session).
            if (!search_box_.empty()) grow_search_box(i);
          }
        } else {
          bx.wrap(x, y, z);
        }
        PX[i] = x, PY[i] = y, PZ[i] = z;
      }
    }
    // (3) The displacements since the list references and the predicted velocities, (4) the
    // packed records (whole records in sequential stores: an element-wise loop would scatter every
    // field; the pads are zero, as value-initialised), (5) the two largest displacements and the
    // largest speeds (order-independent: the two largest of a multiset, maxima; a NaN is skipped
    // as by the scalar comparisons, the values are >= 0). With AVX-512 the three in one pass,
    // eight grains at a time in registers (the same operations in the same order: the same bits),
    // the records transposed (store_records8), the reductions in eight lanes merged after; the
    // scalar loops do a chunk's last grains (and everything without AVX-512).
    std::size_t i0 = c0;
#if defined(__AVX512F__)
    static_assert(sizeof(PackedGrain) == 64 && sizeof(PackedVelocity) == 64 && offsetof(PackedGrain, x) == 0 &&
                  offsetof(PackedGrain, pad) == 56 && offsetof(PackedVelocity, vx) == 0 && offsetof(PackedVelocity, pad1) == 56);
    {
      const __m512d zero = _mm512_setzero_pd(), vstrain = _mm512_set1_pd(strain);
      const __m512d vlx = _mm512_set1_pd(lx), vly = _mm512_set1_pd(ly), vlz = _mm512_set1_pd(lzp);
      const __m512d vhx = _mm512_set1_pd(hx), vhy = _mm512_set1_pd(hy), vhz = _mm512_set1_pd(hz);
      const __m512d nhx = _mm512_set1_pd(-hx), nhy = _mm512_set1_pd(-hy), nhz = _mm512_set1_pd(-hz);
      const __m512d half_step = _mm512_set1_pd(0.5 * step);
      auto abs_sum = [](__m512d a, __m512d b, __m512d c) {
        return _mm512_add_pd(_mm512_add_pd(_mm512_abs_pd(a), _mm512_abs_pd(b)), _mm512_abs_pd(c));
      };
      __m512d ta = zero, tb = zero, vm = zero, qm = zero;
      for (; i0 + 8 <= c1; i0 += 8) {
        const std::size_t i = i0;
        const __m512d x = _mm512_loadu_pd(PX + i), y = _mm512_loadu_pd(PY + i), z = _mm512_loadu_pd(PZ + i);
        const __m512d zr = _mm512_loadu_pd(ZR + i);
        const __m512d ex = _mm512_sub_pd(_mm512_sub_pd(x, _mm512_loadu_pd(XR + i)), _mm512_mul_pd(vstrain, zr));
        const __m512d dx = near_image_select8(ex, vlx, vhx, nhx);
        const __m512d dy = near_image_select8(_mm512_sub_pd(y, _mm512_loadu_pd(YR + i)), vly, vhy, nhy);
        const __m512d dz = near_image_select8(_mm512_sub_pd(z, zr), vlz, vhz, nhz);
        const __m512d d2 = _mm512_add_pd(_mm512_add_pd(_mm512_mul_pd(dx, dx), _mm512_mul_pd(dy, dy)), _mm512_mul_pd(dz, dz));
        const __m512d im = _mm512_mul_pd(half_step, _mm512_loadu_pd(IM + i));
        const __m512d vx = _mm512_loadu_pd(VX + i), vy = _mm512_loadu_pd(VY + i), vz = _mm512_loadu_pd(VZ + i);
        const __m512d qx = dashpot_velocity8(vx, im, _mm512_loadu_pd(FX + i), _mm512_loadu_pd(OX + i));
        const __m512d qy = dashpot_velocity8(vy, im, _mm512_loadu_pd(FY + i), _mm512_loadu_pd(OY + i));
        const __m512d qz = dashpot_velocity8(vz, im, _mm512_loadu_pd(FZ + i), _mm512_loadu_pd(OZ + i));
        store_records8(&PK[i].x, x, y, z, _mm512_loadu_pd(RA + i), qx, qy, qz, zero);
        store_records8(&PV[i].vx, vx, vy, vz, _mm512_loadu_pd(WX + i), _mm512_loadu_pd(WY + i),
                       _mm512_loadu_pd(WZ + i), zero, zero);
        const __m512d d = vmax(d2, zero);  // (a NaN -> 0: no change)
        tb = vmax(tb, vmin(ta, d)), ta = vmax(ta, d);
        vm = vmax(abs_sum(vx, vy, vz), vm), qm = vmax(abs_sum(qx, qy, qz), qm);
      }
      alignas(64) double la[8], lb[8], lv[8], lq[8];
      _mm512_store_pd(la, ta), _mm512_store_pd(lb, tb), _mm512_store_pd(lv, vm), _mm512_store_pd(lq, qm);
      for (int e = 0; e < 8; ++e)
        a.top.merge(Top2{la[e], lb[e]}), a.vm = std::max(a.vm, lv[e]), a.qm = std::max(a.qm, lq[e]);
    }
#endif
#pragma omp simd
    for (std::size_t i = i0; i < c1; ++i) {
      const double x = PX[i], y = PY[i], z = PZ[i];
      // (x - XR lies in (-lx, lx); with |strain ZR| > lx / 2, possible only in a box much
      // taller than wide, near_image_select may leave |dx| >= lx / 2: a rebuild, never a miss.)
      const double ex = x - XR[i] - strain * ZR[i], ey = y - YR[i], ez = z - ZR[i];
      const double dx = near_image_select(ex, lx, hx), dy = near_image_select(ey, ly, hy);
      const double dz = near_image_select(ez, lzp, hz);
      D2[i - c0] = dx * dx + dy * dy + dz * dz;
      const double im = 0.5 * step * IM[i];
      QX[i - c0] = dashpot_velocity(VX[i], im, FX[i], OX[i]);
      QY[i - c0] = dashpot_velocity(VY[i], im, FY[i], OY[i]);
      QZ[i - c0] = dashpot_velocity(VZ[i], im, FZ[i], OZ[i]);
      V1[i - c0] = std::abs(VX[i]) + std::abs(VY[i]) + std::abs(VZ[i]);
      Q1[i - c0] = std::abs(QX[i - c0]) + std::abs(QY[i - c0]) + std::abs(QZ[i - c0]);
    }
    for (std::size_t i = i0; i < c1; ++i) {
      PackedGrain& q = PK[i];
      q.x = PX[i], q.y = PY[i], q.z = PZ[i], q.r = RA[i];
      q.vx = QX[i - c0], q.vy = QY[i - c0], q.vz = QZ[i - c0];
      PackedVelocity& u = PV[i];
      u.vx = VX[i], u.vy = VY[i], u.vz = VZ[i], u.wx = WX[i], u.wy = WY[i], u.wz = WZ[i];
    }
    for (std::size_t i = i0 - c0; i < c1 - c0; ++i) a.top.add(D2[i]), a.vm = std::max(a.vm, V1[i]), a.qm = std::max(a.qm, Q1[i]);
  };
  // Pair forces, walls, second half kick and the scan for blow-ups, by thread t of the team; with
  // fuse_next, chunk by chunk after the scan, the next step's first half kick and drift.
  auto tail = [&](std::size_t t, std::size_t team, double reach_extra) {
    const std::size_t nb2 = blk_.size() - 1;  // the blocks of the (possibly rebuilt) list
    // (The per-pair force records only in the last step of run(), the one without fuse_next:
    // contacts() and save() see no other; pair_f_.)
    for (std::size_t b = t; b < nb2; b += team) pair_block(law, b, reach_extra, !fuse_next);
    // The sums of the cross terms onto the receiving grains, by their thread once the other
    // thread's pair loop has made them (the canonical order, pair_block).
    if (nb2 > 1) {
      if (team > 1) sync();
      add_cross(t, team);
    }
    if (!walls.empty()) {
      sync();
      if (t == 0) {
        finish_pairs();
        t3 = Clock::now();
        timing.pairs += seconds(t2, t3);
        wall_forces(law, vmax1);  // timed as walls
        t3 = Clock::now();        // the integration's share starts after the walls
      }
      sync();
    }
    // Second half kick, fused with the fast scan of check_state (non-finite state, grain through
    // a wall); check_state names the culprit only on a failure.
    const double *const PX = p.x.data(), *const PY = p.y.data(), *const PZ = p.z.data();
    const double *const VX = p.vx.data(), *const VY = p.vy.data(), *const VZ = p.vz.data();
    const double *const WX = p.wx.data(), *const WY = p.wy.data(), *const WZ = p.wz.data();
    // Without walls in a box periodic in z, the drift has checked the positions (drift.bad_pos)
    // and only the velocities are left to scan; otherwise the positions too, against the walls.
    const bool velocities_only = walls.empty() && (box.periodic_z || box.lees_edwards);
    int my_bad = velocities_only ? slots_[t].drift.bad_pos : 0;
    // fuse_next: the next step's first half kick and drift of every chunk, right after its scan
    // (the state of this step is then gone for the chunk: a chunk that fails the scan gets its
    // culprit named first, and the drift stops there; fused_fail_).
    DriftAcc na;
    const bool fuse_here = fuse_next && my_bad == 0;  // (a non-finite position: no drift at all)
    bool fusing = fuse_here;
    // The first failing grain of slots [i0, i1), while their state is this step's.
    auto name_failure = [&](std::size_t i0, std::size_t i1) {
      for (std::size_t i = i0; i < i1 && fused_fail_[t].second.empty(); ++i)
        if (std::string m = grain_failure(i); !m.empty()) fused_fail_[t] = {i, std::move(m)};
    };
    for (std::size_t b = t; b < nb2; b += team) {
      if (t == 0 && b == 0 && walls.empty()) t3 = Clock::now();
      // In chunks of kChunk grains, so that the scan reads what the kick has just written.
      for (std::size_t c0 = blk_[b]; c0 < blk_[b + 1]; c0 += kChunk) {
        const std::size_t c1 = std::min(c0 + kChunk, blk_[b + 1]);
        half_kick(p, h, c0, c1, p.fx, p.fy, p.fz);
        int chunk_bad = 0;
        if (velocities_only) {
          for (std::size_t i = c0; i < c1; ++i) {
            const double sum = VX[i] + VY[i] + VZ[i] + WX[i] + WY[i] + WZ[i];
            chunk_bad |= std::isfinite(sum) ? 0 : 1;
          }
        } else {
          for (std::size_t i = c0; i < c1; ++i) {
            const double sum = PX[i] + PY[i] + PZ[i] + VX[i] + VY[i] + VZ[i] + WX[i] + WY[i] + WZ[i];
            chunk_bad |= (std::isfinite(sum) ? 0 : 1) | (PZ[i] <= zlo ? 1 : 0) | (PZ[i] >= zhi ? 1 : 0);
          }
        }
        my_bad |= chunk_bad;
        if (fusing && chunk_bad) name_failure(c0, c1), fusing = false;
        if (fusing) {
          drift_chunk(next_box, {&p.fx, &p.fy, &p.fz}, {&fox_, &foy_, &foz_}, c0, c1, na);
          // The chunk's ghosts while its records are in the cache (fill_ghosts).
          if (team > 1 && ghosts_on_ && b > 0) fill_ghost_range(b, c0, c1);
        }
      }
    }
    if (fusing) {
      next_drift_[t] = na.result();
#if defined(__SSE2__)
      if (team > 1) _mm_sfence();  // (the ghosts' stores, before the threads meet)
#endif
    } else if (fuse_next && !fuse_here) {
      // (nothing drifted: this step's state of every own grain is there to be scanned)
      for (std::size_t b = t; b < nb2; b += team) name_failure(blk_[b], blk_[b + 1]);
    }
    slots_[t].bad = my_bad;
  };
  run([&](std::size_t t) {
    const std::size_t team = tm ? tm->size() : 1;
    const std::size_t nb = blk_.size() - 1;
    if (!drift_done) {
      DriftAcc a;
      for (std::size_t b = t; b < nb; b += team)
        for (std::size_t c0 = blk_[b]; c0 < blk_[b + 1]; c0 += kChunk)
          drift_chunk(box, {&fox_, &foy_, &foz_}, {&p.fx, &p.fy, &p.fz}, c0, std::min(c0 + kChunk, blk_[b + 1]), a);
      slots_[t].drift = a.result();
      if (team > 1) fill_ghosts(t, team);  // (again after a rebuild)
      sync();
    }
    // The list check, by every thread from the same slots in the same order (the same decision),
    // so that no second barrier is needed: the master's serial part below writes nothing the other
    // threads read before the next barrier (with walls: the one before the wall loop).
    Top2 top;
    double vm1 = 0, qm1 = 0;
    for (std::size_t s = 0; s < team; ++s) {
      const DriftResult& d = slots_[s].drift;
      top.merge(Top2{d.top_a, d.top_b});
      vm1 = std::max(vm1, d.vm), qm1 = std::max(qm1, d.qm);
    }
    const double bound = gap_bound(std::sqrt(top.a), std::sqrt(top.b));
    const bool moved = bound >= skin;
    if (t == 0) {
      list_bound_ = bound;  // (a rebuild below sets its own)
      // The walls, the time and the step count (serial).
      vmax1 = vm1;
      for (auto& w : walls) {
        w.z_base += w.vz * dt;
        if (w.kind == Wall::Kind::kProfile) {
          w.x_offset += w.vx * dt;
          w.x_offset -= box.lx * std::floor(w.x_offset / box.lx);
        }
      }
      // A grain is through a wall when side (z - z_base) <= 0, i.e. z <= zlo for a wall facing
      // up (side +1) and z >= zhi for one facing down (side -1).
      for (const auto& w : walls) {
        if (w.side > 0) zlo = std::max(zlo, w.z_base);
        else if (w.side < 0) zhi = std::min(zhi, w.z_base);
        else bad = 1;  // not a valid side: the full check below
      }
      time += dt;
      ++step_count;
      t1 = t2 = Clock::now();
      rebuild = moved;
    }
    // (chunk_diss_ keeps its size between rebuilds; the pair loop writes every entry.)
    // A bound on every pair's dt |dv|_1 in the pair loop's first pass: dt (|q_i|_1 + |q_j|_1) <=
    // 2 dt max |q|_1 (q the dashpot velocities of the packed records).
    const double my_reach_extra = exact_pair_filter ? HUGE_VAL : 2 * dt * qm1;  // (every thread the same value)
    if (t == 0) reach_extra = my_reach_extra;     // (read after this parallel region)
    if (!moved) tail(t, team, my_reach_extra);
  });
  if (rebuild) {
    // The list is rebuilt between two parallel regions (its own loops are threaded too).
    t1 = Clock::now();
    rebuild_if_needed(false, true);
    update_blocks(nt);
    chunk_diss_.assign((n + kChunk - 1) / kChunk, 0.0);
    if (fuse_next) next_box = box, next_box.advance_le(dt);
    t2 = Clock::now();
    run([&](std::size_t t) {
      const std::size_t team = tm ? tm->size() : 1;
      if (team > 1) {
        fill_ghosts(t, team);
        sync();
      }
      tail(t, team, reach_extra);
    });
  }
  if (walls.empty()) {
    finish_pairs();
    timing.pairs += seconds(t2, t3);
  }
  for (const ThreadSlot& s : slots_) bad |= s.bad;
  if (!failure_.empty()) bad = 1;
  if (bad && fuse_next) {
    // The culprits of the scan (named before their chunks drifted on), the first grain first,
    // then the pair loop's failure: check_state's messages, which it cannot find any more.
    const std::pair<std::size_t, std::string>* first = nullptr;
    for (const auto& f : fused_fail_)
      if (!f.second.empty() && (first == nullptr || f.first < first->first)) first = &f;
    if (first != nullptr) throw RuntimeFailure(first->second);
    if (!failure_.empty()) throw RuntimeFailure("step " + std::to_string(step_count) + ": " + failure_);
  }
  if (bad) check_state();
  if (fuse_next) {
    // The next step's drift is made: its box, its force buffers (F(t) in fox_, p.f to be cleared
    // by its pair loop), its list check's inputs and its ghosts.
    box = next_box;
    p.fx.swap(fox_), p.fy.swap(foy_), p.fz.swap(foz_);
    for (std::size_t t = 0; t < next_drift_.size() && t < slots_.size(); ++t) slots_[t].drift = next_drift_[t];
  }
  timing.integrate += seconds(t0, t1) + seconds(t3, Clock::now());
  timing.neighbor += seconds(t1, t2);
}

void System::step() { run(1); }

template <class Law>
void System::run_impl(const Law& law, std::int64_t k) {
  const bool fuse = walls.empty();
  for (std::int64_t s = 0; s < k; ++s) step_impl(law, fuse && s > 0, fuse && s + 1 < k);
}

void System::run(std::int64_t k) {
  // The memory of the rebuilds and the records written once, before the first step, for the
  // thread count of that step (at the load, a run that then set two threads had reallocated the
  // records for the ghosts and kept the one-thread ones as holes in the heap: ~130 bytes per
  // grain of peak RSS; twenty-fourth session).
  if (!warm_) warm_rebuild_buffers(), warm_ = true;
  if (frictional()) run_impl(FrictionalLaw(params), k);
  else run_impl(FrictionlessLaw(params), k);
}

System::ContactCount System::contact_count() const {
  ContactCount c;
  for (const double d : pair_delta_) c.pairs += d > 0 ? 1 : 0;
  c.walls = wall_contacts_.size();
  return c;
}

void System::contact_pieces(ContactSet& s, std::size_t piece,
                            const std::function<void(const ContactSet&)>& f) const {
  if (piece < 1) throw std::invalid_argument("contact_pieces: piece must be >= 1");
  const std::size_t n = p.size();
  auto clear = [&] {
    for (auto* v : {&s.i, &s.j, &s.wall}) v->clear();
    for (auto* v : {&s.fx, &s.fy, &s.fz, &s.lx, &s.ly, &s.lz, &s.overlap}) v->clear();
  };
  clear();
  {
    // Sized once (grown by push_back, the ten vectors of a whole set cost ~150 page faults per
    // call at 20000 grains, ~1 ms: fifteenth session).
    const ContactCount cc = contact_count();
    const std::size_t m = std::min(piece, cc.pairs + cc.walls);
    for (auto* v : {&s.i, &s.j, &s.wall}) v->reserve(m);
    for (auto* v : {&s.fx, &s.fy, &s.fz, &s.lx, &s.ly, &s.lz, &s.overlap}) v->reserve(m);
  }
  auto push = [&](int i, int j, int w, double fx, double fy, double fz, double lx, double ly,
                  double lz, double d) {
    if (s.size() == piece) f(s), clear();
    s.i.push_back(i), s.j.push_back(j), s.wall.push_back(w);
    s.fx.push_back(fx), s.fy.push_back(fy), s.fz.push_back(fz);
    s.lx.push_back(lx), s.ly.push_back(ly), s.lz.push_back(lz), s.overlap.push_back(d);
  };
  for (std::size_t i = 0; i < n; ++i)
    for (int kk = pairs_.start[i]; kk < pairs_.start[i + 1]; ++kk) {
      const auto k = static_cast<std::size_t>(kk);
      if (pair_delta_[k] <= 0) continue;
      const auto j = static_cast<std::size_t>(pairs_.j[k]);
      double dx = p.x[j] - p.x[i], dy = p.y[j] - p.y[i], dz = p.z[j] - p.z[i];
      box.minimum_image(dx, dy, dz);
      push(int(i), int(j), -1, pair_f_[3 * k], pair_f_[3 * k + 1], pair_f_[3 * k + 2], dx, dy, dz,
           pair_delta_[k]);
    }
  for (const auto& w : wall_contacts_) push(w.i, -1, w.wall, w.fx, w.fy, w.fz, w.lx, w.ly, w.lz, w.delta);
  if (s.size() > 0) f(s);
}

ContactSet System::contacts() const {
  ContactSet s;
  contact_pieces(s, std::numeric_limits<std::size_t>::max(), [](const ContactSet&) {});
  return s;
}

double System::kinetic_energy() const {
  double e = 0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    e += 0.5 * p.mass[i] * (p.vx[i] * p.vx[i] + p.vy[i] * p.vy[i] + p.vz[i] * p.vz[i]);
    e += 0.5 / p.inv_inertia[i] * (p.wx[i] * p.wx[i] + p.wy[i] * p.wy[i] + p.wz[i] * p.wz[i]);
  }
  return e;
}

double System::elastic_energy() const {
  const double kn = params.kn, kt = params.kn * params.kt_ratio;
  double e = 0;
  for (std::size_t k = 0; k < pairs_.size(); ++k) {
    if (pair_delta_[k] <= 0) continue;
    e += 0.5 * kn * pair_delta_[k] * pair_delta_[k];
    if (frictional() && !hist_.empty()) e += spring_energy(kt, &hist_[3 * k]);
  }
  for (const auto& w : wall_contacts_) {
    e += 0.5 * kn * w.delta * w.delta;
    if (frictional()) e += spring_energy(kt, w.h);
  }
  return e;
}

void System::save(std::ostream& os) const {
  put(os, box);
  put(os, params);
  put(os, dt), put(os, skin), put(os, time), put(os, step_count), put(os, rebuilds);
  put(os, dissipated), put(os, wall_work);
  put<std::uint64_t>(os, walls.size());
  for (const auto& w : walls) {
    put(os, w.kind), put(os, w.side), put(os, w.z_base), put(os, w.x_offset);
    put(os, w.vx), put(os, w.vy), put(os, w.vz), put(os, w.period), put(os, w.n_periods);
    put_vec(os, w.px), put_vec(os, w.ph), put_vec(os, w.convex), put(os, w.h_max);
    put(os, w.fx), put(os, w.fy), put(os, w.fz);
  }
  for (const auto* v : p.arrays()) put_vec(os, *v);
  put_vec(os, pairs_.start), put_vec(os, pairs_.j), put_vec(os, pair_cn_), put_vec(os, hist_);
  put_vec(os, pair_f_), put_vec(os, pair_delta_);
  put_vec(os, x_ref_), put_vec(os, y_ref_), put_vec(os, z_ref_);
  put_vec(os, wall_contacts_);
  put_vec(os, fox_), put_vec(os, foy_), put_vec(os, foz_);
  put(os, sort_every), put_vec(os, id_);
}

void System::load(std::istream& is) {
  box = get<Box>(is);
  params = get<ContactParams>(is);
  dt = get<double>(is), skin = get<double>(is), time = get<double>(is);
  step_count = get<std::int64_t>(is), rebuilds = get<std::int64_t>(is);
  dissipated = get<double>(is), wall_work = get<double>(is);
  const auto nw = get<std::uint64_t>(is);
  if (nw > 1000) throw RuntimeFailure("checkpoint: corrupt wall count");
  walls.assign(static_cast<std::size_t>(nw), Wall{});
  for (auto& w : walls) {
    w.kind = get<Wall::Kind>(is), w.side = get<int>(is), w.z_base = get<double>(is);
    w.x_offset = get<double>(is), w.vx = get<double>(is), w.vy = get<double>(is);
    w.vz = get<double>(is), w.period = get<double>(is), w.n_periods = get<int>(is);
    get_vec(is, w.px), get_vec(is, w.ph), get_vec(is, w.convex), w.h_max = get<double>(is);
    w.fx = get<double>(is), w.fy = get<double>(is), w.fz = get<double>(is);
  }
  for (auto* v : p.arrays()) get_vec(is, *v);
  get_vec(is, pairs_.start), get_vec(is, pairs_.j, true), get_vec(is, pair_cn_, true), get_vec(is, hist_, true);
  get_vec(is, pair_f_, true), get_vec(is, pair_delta_, true);
  get_vec(is, x_ref_), get_vec(is, y_ref_), get_vec(is, z_ref_);
  get_vec(is, wall_contacts_);
  get_vec(is, fox_), get_vec(is, foy_), get_vec(is, foz_);
  sort_every = get<int>(is), get_vec(is, id_);
  if (id_.size() != p.size()) throw RuntimeFailure("checkpoint: corrupt grain-slot map");
  r_max_ = p.size() ? *std::max_element(p.radius.begin(), p.radius.end()) : 0.0;
  failure_.clear();
  wall_cand_valid_ = false;
  blk_threads_ = -1;
  search_box_.clear();
  warm_ = false;  // (warm_rebuild_buffers before the first step: run())
}

void System::set_threads(int t) {
  threads = t;
  // The warm-up for t threads now (before a tool starts its clocks), or the second thread's part.
  if (!warm_) warm_rebuild_buffers(), warm_ = true;
  else warm_thread_buffers();
}

void System::warm_thread_buffers() {
  // Two threads read a cross pair's j from its ghost (pair_jr_ per listed pair, the ghosts' records
  // after the grains' in pack_ and vel_, n / 4 of room: size_records), which the first steps write
  // with non-temporal stores. Two threads at 20000 grains, against the code before the warm-up,
  // 8 paired rounds: 0.972 without it, 0.952 with it (seventeenth session). One thread needs
  // neither: 8 bytes per listed pair and 32 per grain fewer resident (twenty-third session).
  const std::size_t n = p.size();
  if (n == 0 || threads_for(n) < 2) return;
  // (and the search's part of the second thread, when the search was warmed for one: the pair
  // vector of one thread's part given back first, so that the two halves can take its memory)
  if (search_scratch_.found.size() < static_cast<std::size_t>(kThreadsMax)) {
    for (auto& v : search_scratch_.found) std::vector<std::pair<int, int>>().swap(v);
    warm_search(kThreadsMax);
  }
  touch_pages(pair_jr_, std::max(rb_list_.size(), pairs_.size()));
  const std::size_t room = records_with_ghosts(n);
  if (pack_.capacity() < room) {
    pack_.reserve(room), vel_.reserve(room);  // (exactly the room, as size_records reserves it)
    touch_pages(pack_, room), touch_pages(vel_, room);
  }
}

void System::warm_search(int parts) {
  const TeamRun serial = [parts](const std::function<void(std::size_t)>& job) {
    for (std::size_t t = 0; t < static_cast<std::size_t>(parts); ++t) job(t);
  };
  reserve_with_slack(rb_list_.j, pairs_.size());
  build_pairs(p, box, skin, rb_list_, parts, &serial, &search_scratch_);
}

void System::warm_rebuild_buffers() {
  // The memory a run's first rebuilds and steps would otherwise fault in, one fresh page at a time
  // (~8 us each on this VM): the spare list and the neighbour search's scratch (a throwaway
  // build of the list into them, with the per-thread parts of the step's threads run one after
  // the other: the same memory a build on them uses; a second thread's part is warmed by
  // warm_thread_buffers, twenty-fourth session: on one thread it had held ~10 bytes per listed
  // pair that no build used), the slack of every per-pair and per-record array. A run loaded from a checkpoint paid ~800 faults at its
  // first full rebuild at 20000 grains (~6 ms; ~6000 at 1e5); it now pays them here, once, before
  // its first step (seventeenth session, docs/performance.md). No state changes: the spare
  // list's contents and the arrays' values beyond their sizes are not read before they are
  // written again.
  const std::size_t n = p.size();
  if (n == 0) return;
  warm_search(threads_for(n));
  const std::size_t np = std::max(rb_list_.size(), pairs_.size());
  touch_pages(pair_cn_, np), touch_pages(pair_delta_, np);
  touch_pages(pair_i_, np);
  touch_pages(pair_f_, 3 * np);
  if (frictional()) touch_pages(hist_, 3 * np);
  // The records (size_records) and, for two threads, the ghosts' memory (warm_thread_buffers).
  size_records(n);
  touch_pages(pack_, pack_.capacity()), touch_pages(vel_, vel_.capacity());
  warm_thread_buffers();
  if (sort_every > 0 && n >= kSortMinGrains) {  // sort_storage's memory
    touch_pages(sort_scratch_.key, n), touch_pages(sort_scratch_.key2, n), touch_pages(sort_scratch_.idx2, n);
    touch_pages(sort_perm_, n), touch_pages(sort_ns_, n), touch_pages(sort_cyc_, n), touch_pages(sort_seen_, n);
  }
}

}  // namespace polyshear::dem

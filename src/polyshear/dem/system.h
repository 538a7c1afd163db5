#pragma once
/// The DEM system: particles, box, walls, contact law parameters, Verlet pair list with per-pair
/// tangential history, and the velocity-Verlet integrator. Knows nothing of measurements, files
/// or scenes; a scene drives it (sets wall velocities, calls step(), reads contacts()).
///
/// Determinism: every loop runs in a fixed order (particles by index, pairs in CSR order, wall
/// contacts by (particle, wall, feature)). Pair forces are written per pair and reduced onto the
/// particles in pair order, so a threaded force loop (issue 4) can keep the reduction order and
/// give bitwise-identical trajectories on any thread count.
#include <cmath>
#include <cstdint>
#include <functional>
#include <iosfwd>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "polyshear/dem/contact_law.h"
#include "polyshear/dem/neighbor.h"
#include "polyshear/dem/particles.h"
#include "polyshear/dem/walls.h"

namespace polyshear::dem {

class Team;  // the worker threads of step() (system.cpp)

/// One active contact, as exported for measurements.
struct ContactRecord {
  int i, j;            ///< storage slots (System::id), j = -1 for a wall contact
  int wall;            ///< wall index for wall contacts, -1 otherwise
  double fx, fy, fz;   ///< total contact force ON i (N)
  double lx, ly, lz;   ///< branch vector from the centre of i to that of j (minimum image), or to
                       ///< the contact point for a wall (m)
  double overlap;      ///< (m), > 0
};

/// Contacts of the current state in structure-of-arrays form (the measure module's ContactView).
struct ContactSet {
  std::vector<int> i, j, wall;  ///< i, j: storage slots, indices into System::p (System::id)
  std::vector<double> fx, fy, fz, lx, ly, lz, overlap;
  std::size_t size() const { return i.size(); }
};

/// Wall-clock seconds spent in the phases of step() since the start of this process (not part of
/// checkpoints; for benchmarks: a few steady_clock reads per step).
struct StepTimes {
  double neighbor = 0;   ///< displacement check and Verlet-list rebuilds
  double pairs = 0;      ///< grain-grain forces and their reduction
  double walls = 0;      ///< wall candidates and wall contacts
  double integrate = 0;  ///< velocity-Verlet updates and blow-up checks
  double total() const { return neighbor + pairs + walls + integrate; }
};

/// What the pair kernel reads of a grain, packed into one cache line (copied every step): centre
/// (m), radius (m) and the predicted velocity of the dashpot (m/s, see contact_law.h).
struct alignas(64) PackedGrain {
  double x, y, z, r, vx, vy, vz, pad;
};

/// The mid-step velocity (m/s) and angular velocity (rad/s) of a grain as the pair kernel reads
/// them (copied by the drift: the threads' second half kicks may then run while other threads
/// still evaluate pairs with these grains).
struct alignas(64) PackedVelocity {
  double vx, vy, vz, wx, wy, wz, pad0, pad1;
};

/// Blow-up limits (docs/shear-sim.md): a run stops when an overlap exceeds this fraction of the
/// smaller radius of the pair (or of the radius, against a wall), when a position or velocity is
/// not finite, or when a centre crosses a wall's base.
inline constexpr double kMaxOverlapFraction = 0.5;

/// Default System::sort_every (a build option for before/after benchmarks:
/// -DPOLYSHEAR_SORT_EVERY=0 builds the unsorted code).
#ifdef POLYSHEAR_SORT_EVERY
inline constexpr int kDefaultSortEvery = POLYSHEAR_SORT_EVERY;
#else
inline constexpr int kDefaultSortEvery = 8;
#endif

/// Default System::partial_rebuild_max (a build option, as POLYSHEAR_SORT_EVERY:
/// -DPOLYSHEAR_PARTIAL_REBUILD=0 builds the code without partial rebuilds, whose trajectories at
/// 512 grains and more are those before the eighth session bit for bit).
#ifdef POLYSHEAR_PARTIAL_REBUILD
inline constexpr int kDefaultPartialRebuildMax = POLYSHEAR_PARTIAL_REBUILD;
#else
inline constexpr int kDefaultPartialRebuildMax = 32;
#endif

class System {
 public:
  Box box;
  Particles p;
  ContactParams params;
  std::vector<Wall> walls;
  double dt = 0;     ///< time step (s)
  double skin = 0;   ///< neighbour skin (m)
  double time = 0;   ///< simulated time (s)
  std::int64_t step_count = 0;
  std::int64_t rebuilds = 0;
  double dissipated = 0;  ///< energy dissipated by dashpots and sliding since the start (J)
  double wall_work = 0;   ///< work done on the grains by the moving walls since the start (J)
  StepTimes timing;       ///< time split of step() (s), this process only
  /// Threads of step() (0: the OpenMP default number; at most two, between which the blocks of the
  /// pair loop's canonical order alternate; systems below 512 grains always run on one):
  /// a team of persistent worker threads (system.cpp, Team) for the step, OpenMP for the list
  /// build and the initial evaluation. The trajectory is bitwise the same for every value (every
  /// reduction runs in a fixed order). Not part of checkpoints.
  int threads = 1;
  /// Sets `threads` and writes the memory two threads use before the first step (a page fault in
  /// the timed steps costs ~8 us on this VM); the same trajectory as setting `threads`.
  void set_threads(int t);
  /// Storage sorting (issue 4, docs/performance.md): at every sort_every-th Verlet-list rebuild
  /// (counting the first, in initialise(); 0: never) the grains are moved to the storage slots of
  /// spatial_order() (a Morton order of their positions), so that the pair and integrator loops
  /// walk memory in space order. Systems below kSortMinGrains grains are never sorted. From then
  /// on p, contacts() and pair_list() index storage slots; id(s) is the grain index of slot s
  /// (the order in which the grains were added to p) and particles() gives the grains in grain
  /// order. The slots are a function of the state: every thread count gives the same bits, and
  /// checkpoints (which store the slots) continue bitwise.
  int sort_every = kDefaultSortEvery;
  static constexpr std::size_t kSortMinGrains = 512;
  /// From this many grains on, the pair loop requests the mid-step velocity records of the next
  /// batch's j in advance (software prefetch). A tuning for this machine (docs/performance.md,
  /// seventeenth session): at 1e5 grains, whose step (~800 bytes per grain) is several times the
  /// ~16 MB of L3 one core sees, 0.979 of the time without; at 5000 1.008, at 20000 1.004 on
  /// one thread and 0.995 on two. The bits do not depend on it.
  static constexpr std::size_t kPrefetchMinGrains = 50000;
  /// From far_prefetch_min_grains grains on, the pair loop also requests, kFarPrefetchPairs
  /// pairs ahead, every line that the pair will read or add to of a j at least
  /// kFarPrefetchReach slots after its row: j's packed and velocity records and its six force
  /// and torque sums (software prefetch). A tuning for this machine (docs/performance.md,
  /// twenty-first session): where the step's memory is many times the L3 (4e5 grains, ~300 MB),
  /// those lines come from memory, and the requests take 0.85 of the time on one thread and
  /// 0.88 on two (0.89 and 0.97 at 2e5); at 1e5 grains (whose lines the L3 still holds)
  /// 1.00-1.02, at 20000 1.19-1.23, at 5000 1.11. The bits do not depend on it. (A member so that
  /// the tests can run the requests on small systems.)
  static constexpr std::size_t kFarPrefetchMinGrains = 200000;
  static constexpr int kFarPrefetchPairs = 256;
  static constexpr int kFarPrefetchReach = 16;
  std::size_t far_prefetch_min_grains = kFarPrefetchMinGrains;
  /// Partial Verlet-list rebuilds (issue 4, docs/performance.md, eighth session): when the list
  /// check fails (gap_bound(u_1, u_2) >= skin, u the displacements since each grain's list
  /// reference, relative to the affine flow of Box::le_strain), but the (k+1)-th and (k+2)-th
  /// largest displacements leave room (gap_bound(u_(k+1), u_(k+2)) < kPartialRoom skin) for some
  /// k <= partial_rebuild_cap(n), only the k fastest grains get new references (their current
  /// positions, carried back along the affine flow) and their missing pairs are
  /// added to the list (a search of their neighbourhoods over every grain's reference position);
  /// the list stays a valid superset with the same check, and a full rebuild follows when no k
  /// leaves room. Pairs that are listed but far apart change no result, and every grain keeps its
  /// sum in increasing slot order, but the full rebuilds (and with them the storage sorts, every
  /// sort_every-th full rebuild) come at other steps: at 512 grains and more the trajectory
  /// differs from that without partial rebuilds at round-off (it stays bitwise independent of
  /// the thread count and continues bitwise from checkpoints). 0: off. Not part of checkpoints.
  /// (Per kPartialGrains grains: partial_rebuild_cap.)
  int partial_rebuild_max = kDefaultPartialRebuildMax;
  /// The largest k of a partial rebuild in a system of n grains: partial_rebuild_max per
  /// kPartialGrains grains (at least partial_rebuild_max), so that the share of the grains a
  /// partial rebuild may refresh does not fall with the system size. With a fixed 32, the full
  /// rebuilds of the dense sheared 1e5 packing came every 85 steps against 154 at 5000
  /// (nineteenth session, docs/performance.md): more grains, more of them fast.
  std::size_t partial_rebuild_cap(std::size_t n) const {
    return static_cast<std::size_t>(std::max(partial_rebuild_max, 0)) * std::max<std::size_t>(1, n / kPartialGrains);
  }
  static constexpr std::size_t kPartialGrains = 5000;
  /// Testing aid: the pair loop's first pass takes the exact decision of pair_geometry at every
  /// step instead of the superset bound from the drift's largest dashpot speed (2 dt max |q|_1).
  /// Either gives the same bits when that bound holds; a test compares them.
  bool exact_pair_filter = false;
  static constexpr double kPartialRoom = 0.7;
  /// Partial rebuilds done since the start of this process (statistics; not part of checkpoints).
  std::int64_t partial_rebuilds = 0;
  /// The list check's bound (m) after the last step: how far the gap of a pair not in the list
  /// can have closed since the list was made (gap_bound of the two largest displacements relative
  /// to the affine flow; 0 right after a full build; after a partial rebuild, that of the grains
  /// it did not refresh). Every pair within r_i + r_j + skin - list_bound() is in the list.
  double list_bound() const { return list_bound_; }

  /// Must be called after particles, walls and parameters are set: builds the pair list and
  /// evaluates the initial forces.
  void initialise();
  /// One velocity-Verlet step (translation and rotation). Throws RuntimeFailure on a blow-up,
  /// naming the step, the particle and the quantity.
  void step();
  /// k >= 1 steps: the trajectory of k calls of step(), bit for bit (and the same failures).
  /// Without walls, each step's second half kick and the next step's first half kick and drift
  /// are one pass over the grains, chunk by chunk, and two threads meet twice per step instead of
  /// three times (after the pair forces and after the drift; twelfth and fourteenth sessions,
  /// docs/performance.md). The state is that of a step only on return.
  void run(std::int64_t k);

  /// Active contacts of the current state (pairs in list order, then wall contacts).
  ContactSet contacts() const;
  /// The contacts of contacts(), in the same order, handed to f in consecutive pieces of at most
  /// `piece` (>= 1) contacts, each in `buf` (cleared before each piece; it holds the last one on
  /// return). A measurement that sums over the contacts (measure::ContactSums) then holds one
  /// piece instead of the whole set: ~68 bytes per contact, ~175 per grain of a dense
  /// monodisperse packing, which every output row took and gave back (twenty-fourth session).
  void contact_pieces(ContactSet& buf, std::size_t piece,
                      const std::function<void(const ContactSet&)>& f) const;
  /// The contacts' pieces for the measurements (contact_pieces): ~70 KB.
  static constexpr std::size_t kContactPiece = 1024;
  /// How many grain pairs and wall contacts touch (the sizes of contacts()).
  struct ContactCount {
    std::size_t pairs = 0, walls = 0;
  };
  ContactCount contact_count() const;
  /// Kinetic energy, translational + rotational (J).
  double kinetic_energy() const;
  /// Elastic energy stored in the normal and tangential springs of active contacts (J).
  double elastic_energy() const;
  /// Number of pairs currently in the Verlet list.
  std::size_t n_pairs() const { return pairs_.size(); }
  /// True when the contact law carries tangential history (mu > 0).
  bool frictional() const { return params.mu > 0; }

  /// Full state for checkpoints (bitwise: a restored system continues exactly as the original).
  void save(std::ostream& os) const;
  void load(std::istream& is);

  /// The storage slots at which the pair loop's row blocks of a system of n grains start (after
  /// slot 0; empty below 512 grains): a function of n only, so that full and partial rebuilds,
  /// checkpoints and every thread count give the same blocks, which the canonical order of the
  /// force sums depends on (system.cpp, pair_block).
  static std::vector<std::size_t> block_bounds(std::size_t n);
  /// Slot ranges of a loop split over a team of `team` threads by the blocks each owns in the
  /// step: range r belongs to thread r % team (two threads and three blocks: 0 and 2 to thread 0,
  /// 1 to thread 1; otherwise contiguous equal ranges, one per thread).
  static std::vector<std::pair<std::size_t, std::size_t>> owned_ranges(std::size_t n, std::size_t team);
  /// Pair list over storage slots (for tests).
  const PairList& pair_list() const { return pairs_; }
  /// Grain index of storage slot s (see sort_every).
  int id(std::size_t s) const { return id_.empty() ? static_cast<int>(s) : id_[s]; }
  /// The grains in grain-index order (p with the storage sorting undone; a copy).
  Particles particles() const;
  /// A 64-bit fingerprint of the state: every per-grain value (positions, velocities, forces, ...,
  /// bit for bit) with its grain index, the time and the dissipated energy; it does not depend on
  /// the storage slots. Equal states give equal fingerprints; a change of any one value always
  /// changes it, several changes leave it equal with a chance of ~2^-64. The benchmarks compare
  /// runs by it (bench/ab.sh, bench/threads.sh), since their printed series (~10 significant
  /// digits) do not show a last-bit difference within their windows.
  std::uint64_t state_fingerprint() const;

 private:
  /// Packs the grains, then pair and wall forces (outside step(): the initial evaluation).
  template <class Law>
  void compute_forces(const Law& law);
  /// Pair forces of row block b (one thread; see the comment in system.cpp); reach_extra: a bound
  /// on dt |v_i - v_j|_1 of every pair (dashpot velocities) for the first pass's cheaper test
  /// (HUGE_VAL: none, the exact test); store_f: write the per-pair force records (pair_f_).
  template <class Law>
  void pair_block(const Law& law, std::size_t b, double reach_extra, bool store_f);
  /// After every block's pair_block: the overlap failure, the dissipation sum.
  void finish_pairs();
  /// Copies the receiving grains of thread t's blocks (of a team of team threads) into their
  /// ghosts (ghosts_on_).
  void fill_ghosts(std::size_t t, std::size_t team);
  /// The ghosts of the grains [c0, c1) of block b (b >= 1; fill_ghosts without the fence).
  void fill_ghost_range(std::size_t b, std::size_t c0, std::size_t c1);
  /// Wall contacts (serial), vmax1 the largest |v|_1 of the grains.
  template <class Law>
  void wall_forces(const Law& law, double vmax1);
  /// One step; drift_done: its first half kick and drift were made by the previous step
  /// (fuse_next there); fuse_next: make the next step's in this step's pass of the second kick.
  template <class Law>
  void step_impl(const Law& law, bool drift_done, bool fuse_next);
  template <class Law>
  void run_impl(const Law& law, std::int64_t k);
  /// The blow-up message of grain slot i (check_state's), empty when it is fine.
  std::string grain_failure(std::size_t i) const;
  /// Rebuilds the Verlet list when force or moved (the list is no longer valid: computed by the
  /// caller, see step_impl).
  void rebuild_if_needed(bool force, bool moved = false);
  /// The partial rebuild of partial_rebuild_cap (false: not possible, a full rebuild is needed).
  bool partial_rebuild();
  /// c_n of the listed pair (i, j) as every rebuild (full or partial) stores it: 2 xi sqrt(m_eff
  /// kn) (damping_coefficient), two_xi = 2 damping_ratio(e_n) computed once by the caller.
  double pair_damping(std::size_t i, std::size_t j, double two_xi) const {
    const double m_eff = 1.0 / (p.inv_mass[i] + p.inv_mass[j]);
    return two_xi * std::sqrt(m_eff * params.kn);
  }
  void check_state() const;
  /// Writes once every page of the memory the next rebuilds and steps will use, for the thread
  /// count of the steps (set_threads, or the first run() after load() or initialise(); no state
  /// changes: system.cpp).
  void warm_rebuild_buffers();
  bool warm_ = false;  // warm_rebuild_buffers done since the last load() or initialise()
  /// The memory only two threads use (pair_jr_, the ghosts' records), written once before the first
  /// step that needs it (warm_rebuild_buffers, set_threads); nothing when the system runs on one.
  void warm_thread_buffers();
  /// A throwaway build of the list into the spare list with `parts` parts of the search run one
  /// after the other (the memory a build on that many threads uses).
  void warm_search(int parts);
  bool refresh_wall_candidates();
  int threads_for(std::size_t n) const;
  /// The team of n threads (made on first use; copies of a System share it, so copies must not
  /// step concurrently).
  Team* team_for(std::size_t n);
  void update_blocks(int nt);
  /// pack_ and vel_ with at least the n grains' records (update_blocks adds the ghosts').
  void size_records(std::size_t n);
  /// Moves the grains (and every per-grain array) to the slots of spatial_order(); sort_perm_
  /// is then the old slot of every new slot (the Verlet list keeps the old slots until the
  /// rebuild that follows, whose history merge maps them).
  void sort_storage();
  std::vector<int> sort_perm_, sort_ns_, sort_cyc_;  // sort_storage's memory
  std::vector<char> sort_seen_;
  SpatialOrderScratch sort_scratch_;

  PairList pairs_;
  std::vector<double> pair_cn_;        // damping coefficient per listed pair
  std::vector<double> hist_;           // 3 per listed pair (frictional laws only)
  /// 3 per listed pair: force on i of the last evaluation that stored it (pair_block's store_f:
  /// the initial evaluation and the last step of run(), whose forces contacts() and save() see;
  /// writing them at every step cost ~2 % of a step at 5000 grains and ~6 % at 1e5, eighteenth
  /// session). The other steps leave older values; those of the pairs that touch (pair_delta_ >
  /// 0, the only ones contacts() exports) are made again by the last step, and no step reads them.
  std::vector<double> pair_f_;
  std::vector<double> pair_delta_;     // overlap per listed pair (0 when not touching)
  // The buffers of the list before the last (rebuild_if_needed builds into them and swaps; the
  // per-pair arrays trade buffers among themselves instead, twenty-fourth session).
  PairList rb_list_;
  PairSearchScratch search_scratch_;  // the neighbour search's memory (build_pairs)
  // Scratch of partial_rebuild: the largest displacements, the fast grains, the new pairs.
  std::vector<std::pair<double, int>> pr_top_;
  std::vector<std::vector<std::pair<double, int>>> pr_tops_;  // per thread
  std::vector<int> pr_fast_;
  // partial_rebuild's grid of the chunks: cell starts, chunks, a fill cursor, the chunks in too
  // many cells, each chunk's cell ranges
  std::vector<int> pr_gs_, pr_gc_, pr_gat_, pr_wide_;
  std::vector<long> pr_gr_;
  std::vector<std::pair<int, int>> pr_add_;
  std::vector<std::size_t> pr_at_;  // the insertion points of pr_add_ in the list
  // partial_rebuild's search: per chunk of kSearchChunk slots, the bounding box of the list
  // references (x, y, z: lo, hi) and the largest radius; made by the first partial rebuild after
  // a full build or a load, grown by every refreshed reference and by every reference that the
  // drift's Lees-Edwards wrap moves (by lz in z and by the offset of the last full build's
  // images in x).
  static constexpr std::size_t kSearchChunk = 64;
  std::vector<double> search_box_;
  void refresh_search_boxes();
  /// Grows the box of grain slot i's chunk to its reference and radius.
  void grow_search_box(std::size_t i);
  std::vector<std::vector<std::pair<int, int>>> pr_found_;  // per thread
  // The pair loop's blocks (step_impl, pair_block; update_blocks): row blocks (boundaries blk_,
  // multiples of kChunk, a function of the grain count only: block_bounds), block b on thread
  // b % team; the cross pairs of block b's rows (j in block b + 1: xs_[b]); dissipation per row
  // chunk.
  static constexpr std::size_t kChunk = 256;
  /// The blocks of the canonical order (pair_block): three for every thread count from 512
  /// grains on (thread 0 runs the first and the last, thread 1 the middle one), one below. The
  /// step runs on at most kThreadsMax threads (threads_for).
  static constexpr int kThreadsMax = 2;
  static int blocks_for(std::size_t n) { return n < 512 ? 1 : 3; }
  /// What a thread's drift found, for the list check and the pair loop's first pass.
  struct DriftResult {
    double top_a = 0, top_b = 0;  // the two largest squared displacements (m^2)
    double vm = 0;                // the largest |v|_1 (m/s)
    double qm = 0;                // the largest |v_dashpot|_1 (m/s; the pair loop's first pass)
    int bad_pos = 0;              // a non-finite position
  };
  /// Results of a step (one cache line each): the drift and the scan per thread, the overlap
  /// failure per block (slots_ has one per block, at least one per thread).
  struct alignas(64) ThreadSlot {
    DriftResult drift;
    std::size_t fail = 0;         // first pair with a too large overlap (np: none)
    int bad = 0;                  // a non-finite state or a grain through a wall
  };
  std::vector<std::size_t> blk_;
  /// The cross pairs of one block's rows: those whose j lies in the next block (another thread's),
  /// [d0, d1).
  struct CrossSet {
    std::size_t d0 = 0, d1 = 0;
    std::vector<int> xo;       // per grain d0 + m of the target block: its receiving slot (-1: none)
    std::vector<int> rx;       // per receiving slot: the grain (in the order the rows read them)
    std::vector<double> acc;   // per receiving slot: the sums of its cross terms (fx fy fz tx ty tz)
    std::size_t g0 = 0;        // ghosts_on_: receiving slot r's ghost is pack_[g0 + r], vel_[g0 + r]
  };
  std::vector<CrossSet> xs_;  // per block
  std::vector<char> xchunk_;  // per chunk of kChunk rows: it has cross pairs (pair_block's variant)
  /// After the pair loops: every receiving grain of the blocks thread t owns += its sums of the
  /// cross terms (one addition each: the canonical order, pair_block).
  void add_cross(std::size_t t, std::size_t team);
  // Threads: the receiving grains as the rows of the block before read them (ghosts_on_: two
  // threads), copies that their owner writes after its drift (fill_ghosts), so that the pair
  // loops read other threads' grains as one contiguous stream. They are the records after the n
  // grains' in pack_ and vel_ (CrossSet::g0), so that the first pass of the pair loop gathers
  // a pair's two records from one array whether j is a ghost or not. One buffer: the pair loops
  // read them before the threads meet after the pair forces, and their owners write them after
  // that, in the drift.
  bool ghosts_on_ = false;
  // A fused step's tail (step_impl, fuse_next): the next step's drift results per thread, and
  // the first culprit of a failed scan per thread (grain slot, message).
  std::vector<DriftResult> next_drift_;
  std::vector<std::pair<std::size_t, std::string>> fused_fail_;
  std::vector<ThreadSlot> slots_;
  struct Cand {
    int k, i;  // pair, row grain
  };
  std::vector<int> pair_i_;             // row grain of every listed pair
  std::vector<int> pair_jr_;            // ghosts_on_: the pack_ record of j (a cross pair's ghost)
  std::vector<std::vector<Cand>> cand_;  // per block: the kept pairs of a chunk (pair_block)
  std::shared_ptr<Team> team_;
  std::vector<double> chunk_diss_;
  int blk_threads_ = -1;  // thread count the blocks were made for (-1: invalid)
  std::vector<std::pair<int, int>> wall_cand_;  // (grain, wall) within reach, sorted
  std::vector<double> wall_cand_z_;    // wall bases at the last candidate refresh
  bool wall_cand_valid_ = false;
  std::vector<double> x_ref_, y_ref_, z_ref_;  // positions at the last build (see gap_bound)
  double r_max_ = 0;                            // largest radius (set by every full build and load)
  double list_bound_ = 0;                       // list_bound()
  /// The list check's bound (m) on how far the gap of any pair not in the list can have closed
  /// since the list references, given the two largest displacements ua, ub relative to the affine
  /// flow (step_impl): (1 + |s|)(ua + ub) + 2 |s| r_max + image travel, s = Box::le_strain.
  /// Without Lees-Edwards images (s = 0) it is ua + ub + image travel, bit for bit.
  double gap_bound(double ua, double ub) const {
    const double s = std::abs(box.le_strain);
    return (1 + s) * (ua + ub) + 2 * s * r_max_ + box.image_travel;
  }
  // Per step, the n grains' records and then the ghosts' (ghosts_on_; sized by update_blocks).
  std::vector<PackedGrain> pack_;              // positions, radii, predicted velocities
  std::vector<PackedVelocity> vel_;            // mid-step velocities (pair kernel)
  std::vector<double> fox_, foy_, foz_;        // forces of the previous evaluation
  // Wall contacts of the last evaluation, sorted by (i, wall, feature).
  struct WallContact {
    int i, wall, feature;
    double h[3];
    double fx, fy, fz, lx, ly, lz, delta;
    /// Order of the list: grain, then wall, then feature (the order the wall loop makes them).
    bool before(const WallContact& o) const {
      if (i != o.i) return i < o.i;
      if (wall != o.wall) return wall < o.wall;
      return feature < o.feature;
    }
  };
  std::vector<WallContact> wall_contacts_, wall_scratch_;
  std::vector<WallTouch> touch_scratch_;
  std::vector<int> id_;  // grain index of every storage slot
  // First blow-up found inside a loop (reported after it).
  mutable std::string failure_;
};

}  // namespace polyshear::dem

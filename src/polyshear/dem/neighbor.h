#pragma once
/// Neighbour search for polydisperse spheres: a hierarchical grid (one cell grid per size class,
/// Ogarko & Luding 2012 in spirit). Grains are split into levels whose radii differ by at most a
/// factor 2; level L has cells of width >= 2 r_max(L) + skin. A grain of level Li looks for
/// partners only in levels L <= Li, in the cells of level L that cover a sphere of radius
/// r_i + r_max(L) + skin around it: every pair is found exactly once (from its larger member;
/// within a level, from the lower index), and the work per grain is proportional to the number of
/// grains that can actually reach it, so the search stays O(N) at a 10:1 size ratio (a single grid
/// sized by the largest grain would put O((d_max/d_min)^3) small grains in every cell).
///
/// The result is a Verlet list in CSR form: pairs (i, j) with i < j, rows sorted by j. A pair is
/// listed when the gap between the spheres is below `skin`; the list stays valid while the two
/// largest displacements since the build (plus the travel of the periodic images) sum to less
/// than `skin` (System::step; System::partial_rebuild_max refreshes a few fast grains alone).
#include <functional>
#include <utility>
#include <cstdint>
#include <vector>

#include "polyshear/dem/particles.h"

namespace polyshear::dem {

/// CSR pair list: the partners of i are j[start[i] .. start[i+1]), all > i, increasing.
struct PairList {
  std::vector<int> start;
  std::vector<int> j;
  std::size_t size() const { return j.size(); }
};

/// Runs job(t) for t = 0 .. threads - 1, one per thread, and returns when all are done (e.g.
/// System's persistent team).
using TeamRun = std::function<void(const std::function<void(std::size_t)>&)>;

namespace detail {
/// A grain as the search reads it (one stream per level, in cell order).
struct SearchMember {
  double x, y, z, r;
};
/// One level of the hierarchical grid.
struct SearchLevel {
  double r_max = 0;
  double cell = 0;  // requested cell width
  int nx = 1, ny = 1, nz = 1;
  double wx = 1, wy = 1, wz = 1, z0 = 0;
  std::vector<int> cell_start, items;  // counting-sorted members
  std::vector<SearchMember> at;        // the members' centres and radii, in the order of items
  std::vector<int> fill;               // (scratch of the counting sort)
};
}  // namespace detail

/// The memory of build_pairs (its grids, per-grain arrays and per-thread pair vectors), kept by
/// a caller that builds often so that every build after the first writes into pages it has
/// touched before (a fresh page costs ~8 us to fault in on this VM: ~0.25 KiB per grain, ~1 ms
/// per build at 20000 grains; fifteenth session). Holds no state between builds: the list does
/// not depend on it.
struct PairSearchScratch {
  std::vector<int> level;
  std::vector<std::size_t> cell_of;
  std::vector<detail::SearchLevel> lv;
  std::vector<std::vector<std::pair<int, int>>> found;  // per thread
  std::vector<int> row_fill;
};

/// Builds the pair list with the hierarchical grid. Requires lx, ly (and lz when periodic) of at
/// least 2 (2 r_max + skin), so that a pair interacts through at most one periodic image.
/// Throws UsageError otherwise. threads: threads of the search (the list is the same for every
/// value), those of `run` when given (it must run `threads` of them), otherwise OpenMP's.
/// scratch: the memory to reuse (none: fresh memory per call).
void build_pairs(const Particles& p, const Box& box, double skin, PairList& out, int threads = 1,
                 const TeamRun* run = nullptr, PairSearchScratch* scratch = nullptr);

/// Spatial order of the grains (storage sorting, issue 4): a permutation perm with perm[s] = the
/// current index of the grain that goes to slot s: by quarter of the box in z (so that the pair
/// loop's blocks, System::block_bounds, are slabs in z), then in the Morton (Z-order) sequence of
/// a grid of cells of about one grain volume each over the box (z over the grains' range when z
/// is not periodic); ties keep the current order. A pure function of the positions.
std::vector<int> spatial_order(const Particles& p, const Box& box);
/// The memory of spatial_order (kept by a caller that sorts often: System::sort_storage).
struct SpatialOrderScratch {
  std::vector<std::uint64_t> key, key2;
  std::vector<int> idx2;
  std::vector<std::size_t> count;
};
/// spatial_order into perm, with the scratch's memory (the same permutation).
void spatial_order(const Particles& p, const Box& box, std::vector<int>& perm, SpatialOrderScratch& scratch);

/// O(N^2) reference: every pair with gap < skin (minimum image). For tests.
void build_pairs_brute_force(const Particles& p, const Box& box, double skin, PairList& out);

}  // namespace polyshear::dem

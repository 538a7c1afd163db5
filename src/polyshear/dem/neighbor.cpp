#include "polyshear/dem/neighbor.h"

#include <algorithm>
#include <bit>
#include <climits>
#include <cmath>
#include <cstdint>
#include <tuple>
#include <string>

#include "polyshear/core/errors.h"

#ifdef POLYSHEAR_HAVE_OPENMP
#include <omp.h>
#endif

namespace polyshear::dem {

namespace {

using Member = detail::SearchMember;
using Level = detail::SearchLevel;

inline int cell_coord(double v, double w, int n) {
  int c = static_cast<int>(std::floor(v / w));
  return std::clamp(c, 0, n - 1);
}

/// job(t, team) on every thread t of `threads`: those of `run` when given (it runs `threads` of
/// them), otherwise OpenMP's (team: the number it started).
template <class Job>
void on_threads(int threads, const TeamRun* run, Job&& job) {
  if (run != nullptr && threads > 1) {
    (*run)([&](std::size_t t) { job(t, static_cast<std::size_t>(threads)); });
    return;
  }
#pragma omp parallel num_threads(threads) if (threads > 1)
  {
#ifdef POLYSHEAR_HAVE_OPENMP
    job(static_cast<std::size_t>(omp_get_thread_num()), static_cast<std::size_t>(omp_get_num_threads()));
#else
    job(0, 1);
#endif
  }
}

/// The CSR list of the pairs found (in any order, over any number of vectors): counting sort by
/// row, then every row sorted by j, so the result does not depend on the search order.
void finish_csr(std::size_t n, const std::vector<std::vector<std::pair<int, int>>>& found, PairList& out, int threads,
                const TeamRun* run = nullptr, std::vector<int>* fill_buf = nullptr) {
  out.start.assign(n + 1, 0);
  std::size_t total = 0;
  for (const auto& pairs : found) {
    total += pairs.size();
    for (const auto& pr : pairs) ++out.start[static_cast<std::size_t>(pr.first) + 1];
  }
  for (std::size_t i = 0; i < n; ++i) out.start[i + 1] += out.start[i];
  out.j.resize(total);  // (every entry is written below)
  std::vector<int> own_fill;
  std::vector<int>& fill = fill_buf ? *fill_buf : own_fill;
  fill.assign(out.start.begin(), out.start.end() - 1);
  for (const auto& pairs : found)
    for (const auto& pr : pairs) out.j[static_cast<std::size_t>(fill[static_cast<std::size_t>(pr.first)]++)] = pr.second;
  int* const J = out.j.data();
  const int* const S = out.start.data();
  // The rows are short (1-2 pairs on average in a dense packing): an insertion sort, inline
  // (std::sort per row cost ~20 ns of call and set-up each: ~0.3 ms per build at 20000 grains;
  // fifteenth session).
  on_threads(threads, run, [&](std::size_t t, std::size_t team) {
    for (std::size_t i = n * t / team; i < n * (t + 1) / team; ++i)
      for (int a = S[i] + 1; a < S[i + 1]; ++a) {
        const int v = J[a];
        int b = a;
        for (; b > S[i] && J[b - 1] > v; --b) J[b] = J[b - 1];
        J[b] = v;
      }
  });
}

void finish_csr(std::size_t n, std::vector<std::pair<int, int>>& pairs, PairList& out) {
  std::vector<std::vector<std::pair<int, int>>> found(1);
  found[0].swap(pairs);
  finish_csr(n, found, out, 1);
}

/// Spreads the low 21 bits of v to every third bit (Morton code).
inline std::uint64_t spread3(std::uint64_t v) {
  v &= 0x1fffff;
  v = (v | v << 32) & 0x1f00000000ffffULL;
  v = (v | v << 16) & 0x1f0000ff0000ffULL;
  v = (v | v << 8) & 0x100f00f00f00f00fULL;
  v = (v | v << 4) & 0x10c30c30c30c30c3ULL;
  v = (v | v << 2) & 0x1249249249249249ULL;
  return v;
}

}  // namespace

void spatial_order(const Particles& p, const Box& box, std::vector<int>& perm, SpatialOrderScratch& w) {
  const std::size_t n = p.size();
  perm.resize(n);
  if (n == 0) return;
  double zlo = 0, zspan = box.lz;
  if (!box.periodic_z) {
    const auto [a, b] = std::minmax_element(p.z.begin(), p.z.end());
    zlo = *a, zspan = std::max(*b - *a, 1e-300);
  }
  // Cells of about one grain volume (at most 2^21 per side).
  double cw = std::cbrt(box.lx * box.ly * zspan / static_cast<double>(n));
  cw = std::max({cw, box.lx / 2097151.0, box.ly / 2097151.0, zspan / 2097151.0});
  const double iw = 1.0 / cw;
  const auto coord = [iw](double v) {
    return static_cast<std::uint64_t>(std::clamp(std::floor(v * iw), 0.0, 2097151.0));
  };
  // The z quarter first (System::block_bounds: the blocks of the pair loop are then slabs in z),
  // then the Morton code, then the current index. With b bits per cell coordinate the code has
  // 3b bits, so the quarter above them gives one integer key of 3b + 2 bits in that order; a
  // stable radix sort of the keys in index order then ties by index: the order of a comparison
  // sort by (quarter, code, index), ~10x faster at 20000 grains (seventeenth session). Keys
  // wider than 64 bits (a box more than ~2^20 cells long on a side) take the comparison sort.
  const double iq = 4.0 / zspan;
  auto quarter = [&](std::size_t i) {
    return static_cast<std::uint64_t>(std::clamp(std::floor((p.z[i] - zlo) * iq), 0.0, 3.0));
  };
  std::uint64_t cmax = 0;
  for (std::size_t i = 0; i < n; ++i)
    cmax = std::max({cmax, coord(p.x[i]), coord(p.y[i]), coord(p.z[i] - zlo)});
  const int bits = static_cast<int>(std::bit_width(cmax));
  auto code = [&](std::size_t i) {
    return spread3(coord(p.x[i])) | spread3(coord(p.y[i])) << 1 | spread3(coord(p.z[i] - zlo)) << 2;
  };
  if (3 * bits + 2 > 64) {
    std::vector<std::tuple<std::uint64_t, std::uint64_t, int>> key(n);
    for (std::size_t i = 0; i < n; ++i) key[i] = {quarter(i), code(i), static_cast<int>(i)};
    std::sort(key.begin(), key.end());  // by quarter, code, then current index
    for (std::size_t s = 0; s < n; ++s) perm[s] = std::get<2>(key[s]);
    return;
  }
  std::vector<std::uint64_t>&key = w.key, &key2 = w.key2;
  std::vector<int>& idx2 = w.idx2;
  key.resize(n), key2.resize(n), idx2.resize(n);
  for (std::size_t i = 0; i < n; ++i) key[i] = quarter(i) << (3 * bits) | code(i), perm[i] = static_cast<int>(i);
  // LSD radix sort, 11 bits per pass (stable: equal keys keep their order).
  constexpr int kDigit = 11;
  constexpr std::size_t kBuckets = std::size_t{1} << kDigit;
  std::vector<std::size_t>& count = w.count;
  for (int shift = 0; shift < 3 * bits + 2; shift += kDigit) {
    count.assign(kBuckets + 1, 0);
    for (std::size_t i = 0; i < n; ++i) ++count[((key[i] >> shift) & (kBuckets - 1)) + 1];
    for (std::size_t d = 1; d <= kBuckets; ++d) count[d] += count[d - 1];
    for (std::size_t i = 0; i < n; ++i) {
      const std::size_t at = count[(key[i] >> shift) & (kBuckets - 1)]++;
      key2[at] = key[i], idx2[at] = perm[i];
    }
    key.swap(key2), perm.swap(idx2);
  }
}

std::vector<int> spatial_order(const Particles& p, const Box& box) {
  std::vector<int> perm;
  SpatialOrderScratch w;
  spatial_order(p, box, perm, w);
  return perm;
}

void build_pairs(const Particles& p, const Box& box, double skin, PairList& out, int threads, const TeamRun* run,
                 PairSearchScratch* scratch) {
  PairSearchScratch own;
  PairSearchScratch& w = scratch ? *scratch : own;
  const std::size_t n = p.size();
  const std::size_t hint = std::max(out.j.size(), out.j.capacity());  // e.g. the previous list size
  if (n == 0) {
    std::vector<std::pair<int, int>> none;
    finish_csr(0, none, out);
    return;
  }
  const int nt = std::max(threads, 1);
  const auto [rmin_it, rmax_it] = std::minmax_element(p.radius.begin(), p.radius.end());
  const double rmin = *rmin_it, rmax = *rmax_it;
  const double reach = 2 * rmax + skin;
  if (box.lx < 2 * reach || box.ly < 2 * reach || (box.periodic_z && box.lz < 2 * reach))
    throw UsageError("box too small: periodic lengths must be at least 2 (d_max + skin) = " +
                     std::to_string(2 * reach) + " m");
  const int n_levels = 1 + static_cast<int>(std::floor(std::log2(rmax / rmin) + 1e-12));
  std::vector<int>& level = w.level;
  level.resize(n);  // (every entry is written below)
  std::vector<Level>& lv = w.lv;
  lv.resize(static_cast<std::size_t>(n_levels));
  for (Level& g : lv) {  // (the defaults, keeping the vectors' memory)
    g.r_max = g.cell = 0, g.nx = g.ny = g.nz = 1, g.wx = g.wy = g.wz = 1, g.z0 = 0;
    g.cell_start.clear(), g.items.clear(), g.at.clear();
  }
  // The grains' levels, and per level the count and the largest radius, with the z range: each
  // thread over its range of grains, then the threads' parts combined (sums, minima and maxima:
  // the same values for any split). Here and below, the per-grain loops of the set-up run on the
  // threads of the search (~0.3 ms per build at 20000 grains on one thread; fifteenth session).
  struct Part {
    std::vector<std::size_t> count;
    std::vector<double> r_max;
    double zlo, zhi;
  };
  std::vector<Part> part(static_cast<std::size_t>(nt), Part{std::vector<std::size_t>(lv.size(), 0), std::vector<double>(lv.size(), 0.0), p.z[0], p.z[0]});
  on_threads(nt, run, [&](std::size_t t, std::size_t team) {
    Part& q = part[t];
    for (std::size_t i = n * t / team; i < n * (t + 1) / team; ++i) {
      int L = static_cast<int>(std::floor(std::log2(p.radius[i] / rmin) + 1e-12));
      L = std::clamp(L, 0, n_levels - 1);
      level[i] = L;
      q.r_max[static_cast<std::size_t>(L)] = std::max(q.r_max[static_cast<std::size_t>(L)], p.radius[i]);
      ++q.count[static_cast<std::size_t>(L)];
      q.zlo = std::min(q.zlo, p.z[i]);
      q.zhi = std::max(q.zhi, p.z[i]);
    }
  });
  std::vector<std::size_t> count(lv.size(), 0);
  double zlo = p.z[0], zhi = p.z[0];
  for (const Part& q : part) {
    for (std::size_t L = 0; L < lv.size(); ++L) count[L] += q.count[L], lv[L].r_max = std::max(lv[L].r_max, q.r_max[L]);
    zlo = std::min(zlo, q.zlo), zhi = std::max(zhi, q.zhi);
  }
  for (std::size_t L = 0; L < lv.size(); ++L) {
    Level& g = lv[L];
    if (count[L] == 0) continue;
    double cell = 2 * g.r_max + skin;
    // Bound the memory of sparse levels: at most ~4 cells per member (+ a constant).
    const double zspan = box.periodic_z ? box.lz : std::max(zhi - zlo, cell);
    for (;;) {
      g.nx = std::max(1, static_cast<int>(std::floor(box.lx / cell)));
      g.ny = std::max(1, static_cast<int>(std::floor(box.ly / cell)));
      g.nz = box.periodic_z ? std::max(1, static_cast<int>(std::floor(box.lz / cell)))
                            : static_cast<int>(std::floor(zspan / cell)) + 1;
      const double cells = double(g.nx) * g.ny * g.nz;
      if (cells <= 4.0 * static_cast<double>(count[L]) + 64.0) break;
      cell *= 1.25;
    }
    g.cell = cell;
    g.wx = box.lx / g.nx;
    g.wy = box.ly / g.ny;
    g.wz = box.periodic_z ? box.lz / g.nz : cell;
    g.z0 = box.periodic_z ? 0.0 : zlo;
    const std::size_t ncell = static_cast<std::size_t>(g.nx) * g.ny * g.nz;
    g.cell_start.assign(ncell + 1, 0);
    g.items.assign(count[L], 0);
  }
  std::vector<std::size_t>& cell_of = w.cell_of;
  cell_of.resize(n);  // (every entry is written below)
  on_threads(nt, run, [&](std::size_t t, std::size_t team) {
    for (std::size_t i = n * t / team; i < n * (t + 1) / team; ++i) {
      const Level& g = lv[static_cast<std::size_t>(level[i])];
      const int cx = cell_coord(p.x[i], g.wx, g.nx), cy = cell_coord(p.y[i], g.wy, g.ny);
      const int cz = cell_coord(p.z[i] - g.z0, g.wz, g.nz);
      cell_of[i] = (static_cast<std::size_t>(cz) * g.ny + cy) * g.nx + cx;
    }
  });
  for (std::size_t i = 0; i < n; ++i) ++lv[static_cast<std::size_t>(level[i])].cell_start[cell_of[i] + 1];
  for (auto& g : lv) {
    for (std::size_t c = 1; c < g.cell_start.size(); ++c) g.cell_start[c] += g.cell_start[c - 1];
  }
  {
    for (Level& g : lv) g.fill.assign(g.cell_start.begin(), g.cell_start.empty() ? g.cell_start.begin() : g.cell_start.end() - 1);
    for (std::size_t i = 0; i < n; ++i) {
      Level& g = lv[static_cast<std::size_t>(level[i])];
      g.items[static_cast<std::size_t>(g.fill[cell_of[i]]++)] = static_cast<int>(i);
    }
    for (auto& g : lv) g.at.resize(g.items.size());
    on_threads(nt, run, [&](std::size_t t, std::size_t team) {
      for (auto& g : lv) {
        const std::size_t m = g.items.size();
        for (std::size_t q = m * t / team; q < m * (t + 1) / team; ++q) {
          const auto j = static_cast<std::size_t>(g.items[q]);
          g.at[q] = {p.x[j], p.y[j], p.z[j], p.radius[j]};
        }
      }
    });
  }
  // Search: grains split into contiguous ranges, one per thread, each with its own pair vector
  // (finish_csr makes the same list from any split).
  const bool le = box.lees_edwards && box.periodic_z;
  const double hlx = 0.5 * box.lx, hly = 0.5 * box.ly, hlz = 0.5 * box.lz;
  // (The pair vectors are the scratch's: kept between calls by System, not in a thread_local,
  // whose copies in the threads raised the peak RSS of a 5000-grain run by ~0.15 KiB per grain in
  // the tenth session.)
  std::vector<std::vector<std::pair<int, int>>>& found = w.found;
  found.resize(static_cast<std::size_t>(nt));
  for (auto& v : found) v.clear();
  auto search = [&](const std::size_t t, const std::size_t team) {
  std::vector<std::pair<int, int>>& pairs = found[t];
  pairs.reserve((hint + hint / 4) / team + 16);
  // The cells covering [c - R, c + R] along a periodic axis of nc cells (width 1/iw) as at most
  // two runs of consecutive cells [r[0], r[1]], [r[2], r[3]] (every cell once; the members of a
  // run are contiguous in a row of the grid), with the image of each run in im[] (a member at
  // coordinate u of a run lies at u + im lx from the centre's side: the minimum image for every
  // member within R, since the unwrapped cells span less than the box), or kAll when the range
  // covers every cell (then each member needs its own minimum image); returns the number of runs.
  constexpr int kAll = INT_MIN;
  auto periodic_runs = [](double c, double R, double iw, int nc, int* r, int* im) {
    const int a = static_cast<int>(std::floor((c - R) * iw));
    const int b = static_cast<int>(std::floor((c + R) * iw));
    if (b - a + 1 >= nc) {
      r[0] = 0, r[1] = nc - 1, im[0] = kAll;
      return 1;
    }
    int s = a, k = 0;  // the first cell wrapped, a = s + k nc (no division: |a| is below ~2 nc)
    while (s < 0) s += nc, --k;
    while (s >= nc) s -= nc, ++k;
    const int e = s + (b - a);  // the cells s .. e, wrapped
    im[0] = k;
    if (e < nc) {
      r[0] = s, r[1] = e;
      return 1;
    }
    r[0] = s, r[1] = nc - 1, r[2] = 0, r[3] = e - nc, im[1] = im[0] + 1;
    return 2;
  };
  // The fast path's pairs (written for every candidate, kept by advancing nb), appended to pairs
  // when full and at the end.
  std::vector<std::pair<int, int>> buf(4096);
  std::size_t nb = 0;
  for (std::size_t i = n * t / team; i < n * (t + 1) / team; ++i) {
    const double xi = p.x[i], yi = p.y[i], zi = p.z[i], ri = p.radius[i];
    const int li = level[i];
    for (int L = 0; L <= li; ++L) {
      const Level& g = lv[static_cast<std::size_t>(L)];
      if (g.items.empty()) continue;
      // The cells covering [c - R, c + R] in each direction, with R enlarged by a relative 1e-9 so
      // that the cell index by a multiplication with 1/w (not a division) covers at least the
      // same cells: a superset of cells gives the same list (every candidate meets the exact
      // cut-off test below).
      const double R = (ri + g.r_max + skin) * (1 + 1e-9);
      const double iwx = 1.0 / g.wx, iwy = 1.0 / g.wy, iwz = 1.0 / g.wz;
      int xr[4], yr[4], xim[2], yim[2];
      const int nxr = periodic_runs(xi, R, iwx, g.nx, xr, xim);
      const int nyr = periodic_runs(yi, R, iwy, g.ny, yr, yim);
      // z: the layers qa .. qb (unwrapped), wrapped when periodic, clipped otherwise.
      const double zc = zi - g.z0;
      int qa = static_cast<int>(std::floor((zc - R) * iwz)), qb = static_cast<int>(std::floor((zc + R) * iwz));
      const bool all_z = qb - qa + 1 >= g.nz;
      if (!box.periodic_z) qa = std::max(qa, 0), qb = std::min(qb, g.nz - 1);
      else if (all_z) qa = 0, qb = g.nz - 1;
      const int* const CS = g.cell_start.data();
      const int* const IT = g.items.data();
      const Member* const AT = g.at.data();
      // Within a level every pair is found once: from the grain in the lower z layer (the
      // layers of the grid cells, with the image: cz + k nz against i's own layer), and within
      // a layer from the lower index, so the layers below i's are skipped (half the same-level
      // candidates; twelfth session). The rule is antisymmetric: j within the cut-off sees i
      // at the opposite layer offset, each range covering the other's cell. In a periodic grid
      // of at most 4 layers, by index alone: there the z range of some grains covers every layer
      // (each cell visited once, without its image) and that of others does not, and the two
      // rules mixed lost the pairs that each grain left to the other (a 1000-grain Lees-Edwards
      // box of the 10:1 mix, 3 layers at its top level; twenty-fourth session). With 5 layers or
      // more no range covers them all: R <= 2 r_max(L) + skin <= the layer width, up to 1e-9.
      const bool by_layer = L == li && !(box.periodic_z && g.nz <= 4);
      const int own_layer = static_cast<int>(cell_of[i] / (static_cast<std::size_t>(g.nx) * static_cast<std::size_t>(g.ny)));
      for (int q = qa; q <= qb; ++q) {
        int cz = q, k = 0;  // the layer's cell and its image (q = cz + k nz)
        if (box.periodic_z && !all_z) {
          while (cz < 0) cz += g.nz, --k;
          while (cz >= g.nz) cz -= g.nz, ++k;
        }
        const int dq = cz + k * g.nz - own_layer;
        if (by_layer && dq < 0) continue;
        // (the lower index decides within i's layer, and within the level when not by_layer)
        const int jmin = L != li || (by_layer && dq > 0) ? -1 : static_cast<int>(i);
        // Lees-Edwards: layer q lies in the image k, shifted in x by k le_offset, so its x cells
        // cover xi - k le_offset (all x cells when the z range covers every layer; the plain x
        // cells for k = 0). Each cell is still visited once.
        const int *lx_r = xr, *lx_im = xim;
        int nlx = nxr, lxr[4], lxim[2];
        if (le && k != 0) {
          nlx = periodic_runs(xi - k * box.le_offset, R, iwx, g.nx, lxr, lxim);
          lx_r = lxr, lx_im = lxim;
        } else if (le && all_z) {
          lxr[0] = 0, lxr[1] = g.nx - 1, lxim[0] = kAll, nlx = 1, lx_r = lxr, lx_im = lxim;
        }
        // The fast path: every run's image known (no axis covers all its cells), so a member's
        // displacement is its coordinate difference plus the run's image shift: the same value
        // as the minimum image below for every member within the cut-off (the image of the
        // z layer, then the Lees-Edwards x shift of that image, then the x run's image, in the
        // order and with the operations of the general path), and no more than a member's
        // distance for any other. No branch per candidate: the pair is written, and kept by
        // advancing the end.
        // Every run of cells of this layer: fn(u, v, q0, q1) for y run u, x run v and the members
        // [q0, q1) of one row of the grid.
        auto each_run = [&](auto&& fn) {
          for (int u = 0; u < nyr; ++u)
            for (int cy = yr[2 * u]; cy <= yr[2 * u + 1]; ++cy) {
              const std::size_t c = (static_cast<std::size_t>(cz) * g.ny + static_cast<std::size_t>(cy)) * g.nx;
              for (int v = 0; v < nlx; ++v)
                fn(u, v, CS[c + static_cast<std::size_t>(lx_r[2 * v])], CS[c + static_cast<std::size_t>(lx_r[2 * v + 1]) + 1]);
            }
        };
        const bool fast = !(box.periodic_z && all_z) && yim[0] != kAll && lx_im[0] != kAll;
        if (fast) {
          // (kz: the general path's image sign of j, -k; its x shift kz le_offset and z shift lz kz)
          const double kz = -static_cast<double>(k);
          const double kzoff = le ? kz * box.le_offset : 0.0, zs = box.periodic_z ? -(box.lz * kz) : 0.0;
          each_run([&](int u, int v, int q0, int q1) {
            const double ys = yim[u] * box.ly, xs = lx_im[v] * box.lx;
            if (nb + static_cast<std::size_t>(q1 - q0) > buf.size()) {
              pairs.insert(pairs.end(), buf.begin(), buf.begin() + static_cast<std::ptrdiff_t>(nb));
              nb = 0;
              if (static_cast<std::size_t>(q1 - q0) > buf.size()) buf.resize(static_cast<std::size_t>(q1 - q0));
            }
            std::pair<int, int>* const PO = buf.data();
            std::size_t w = nb;
            for (int qq = q0; qq < q1; ++qq) {
              const int j = IT[qq];
              const Member& mj = AT[qq];
              const double dx = ((mj.x - xi) - kzoff) + xs, dy = (mj.y - yi) + ys, dz = (mj.z - zi) + zs;
              const double cut = ri + mj.r + skin;
              PO[w] = {std::min<int>(static_cast<int>(i), j), std::max<int>(static_cast<int>(i), j)};
              w += (j > jmin) & (dx * dx + dy * dy + dz * dz < cut * cut) ? 1 : 0;
            }
            nb = w;
          });
          continue;
        }
        each_run([&](int, int, int q0, int q1) {
          for (int qq = q0; qq < q1; ++qq) {
            const int j = IT[qq];
            if (j <= jmin) continue;
            const Member& mj = AT[qq];
            // Minimum image without divisions (wrapped coordinates: |d| < L); it differs from
            // Box::minimum_image only for |d| ~ L/2, far beyond any cut-off (same list).
            double dx = mj.x - xi, dy = mj.y - yi, dz = mj.z - zi;
            if (le) {
              // Box::minimum_image without its divisions where they give the same result: the z
              // image by comparison (it differs only for |dz| ~ lz/2, far beyond any cut-off), and
              // the general x wrap only for pairs through z = 0 / lz (x shifted by the image
              // offset); otherwise the plain x image, as above.
              const double kz = dz > hlz ? 1.0 : (dz < -hlz ? -1.0 : 0.0);
              dy = dy > hly ? dy - box.ly : (dy < -hly ? dy + box.ly : dy);
              if (kz != 0) {
                dz -= box.lz * kz;
                dx -= kz * box.le_offset;
                dx -= box.lx * std::floor(dx / box.lx + 0.5);
              } else {
                dx = dx > hlx ? dx - box.lx : (dx < -hlx ? dx + box.lx : dx);
              }
            } else {
              dx = dx > hlx ? dx - box.lx : (dx < -hlx ? dx + box.lx : dx);
              dy = dy > hly ? dy - box.ly : (dy < -hly ? dy + box.ly : dy);
              if (box.periodic_z) dz = dz > hlz ? dz - box.lz : (dz < -hlz ? dz + box.lz : dz);
            }
            const double cut = ri + mj.r + skin;
            if (dx * dx + dy * dy + dz * dz < cut * cut)
              pairs.emplace_back(std::min<int>(static_cast<int>(i), j), std::max<int>(static_cast<int>(i), j));
          }
        });
      }
    }
  }
  pairs.insert(pairs.end(), buf.begin(), buf.begin() + static_cast<std::ptrdiff_t>(nb));
  };
  on_threads(nt, run, search);
  finish_csr(n, found, out, nt, run, &w.row_fill);
}

void build_pairs_brute_force(const Particles& p, const Box& box, double skin, PairList& out) {
  const std::size_t n = p.size();
  std::vector<std::pair<int, int>> pairs;
  for (std::size_t i = 0; i < n; ++i)
    for (std::size_t j = i + 1; j < n; ++j) {
      double dx = p.x[j] - p.x[i], dy = p.y[j] - p.y[i], dz = p.z[j] - p.z[i];
      box.minimum_image(dx, dy, dz);
      const double cut = p.radius[i] + p.radius[j] + skin;
      if (dx * dx + dy * dy + dz * dz < cut * cut) pairs.emplace_back(int(i), int(j));
    }
  finish_csr(n, pairs, out);
}

}  // namespace polyshear::dem

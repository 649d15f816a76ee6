// SPDX-License-Identifier: GPL-3.0-or-later
#include "dem/neighbours.hpp"

#include <fmt/format.h>
#include <omp.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdlib>
#include <limits>
#include <numbers>
#include <new>
#include <stdexcept>
#include <string_view>

#include "dem/region_errors.hpp"

namespace ws::dem {

namespace {

/// Canonical orientation of "b's image rotated by s is near a": smaller id first.
Pair canonical(const Particles& p, std::uint32_t a, std::uint32_t b, int s) {
  if (a == b) return {a, a, static_cast<std::int8_t>(std::abs(s))};  // images s and -s of a are one pair
  if (p.id[a] < p.id[b]) return {a, b, static_cast<std::int8_t>(s)};
  return {b, a, static_cast<std::int8_t>(-s)};
}


/// Images 1..m this build needs (docs/physics.md §4.1), from the particles' smallest distance to the
/// axis; throws where the wedge is too narrow for them, or where an id is not below kMaxIds.
int images_for_build(const Particles& p, const Periodicity& per, double cut) {
  double r2_min = std::numeric_limits<double>::infinity();
  std::uint32_t id_max = 0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    r2_min = std::min(r2_min, p.pos[i].x * p.pos[i].x + p.pos[i].y * p.pos[i].y);
    id_max = std::max(id_max, p.id[i]);
  }
  if (p.size() > 0 && id_max >= kMaxIds)
    throw std::length_error(fmt::format("neighbour list: particle id {} is beyond the list's limit (at most {} ids)",
                                        id_max, kMaxIds));
  const double r_min = std::sqrt(r2_min);
  const int m = per.images_needed(r_min, cut);
  if (m > per.max_images())
    throw std::runtime_error(fmt::format(
        "neighbour list: a {:.4g} deg periodic wedge needs images up to +-{} for a particle {:.4g} m from the axis "
        "(cut {:.4g} m), but at most +-{} are valid (m Phi < 180 deg, §4.1); use a wider wedge or keep particles "
        "further from the axis",
        per.angle() * 180.0 / std::numbers::pi, m, r_min, cut, per.max_images()));
  return m;
}

}  // namespace

struct NeighbourList::CellGrid {
  Vec3 lo;
  std::array<double, 3> inv{0, 0, 0};  ///< cells per metre in each direction
  std::array<int, 3> n{1, 1, 1};

  /// Cells at least `size` wide in every direction, over the particles' bounding box.
  void setup(const Particles& p, double size) {
    Vec3 hi{-1e300, -1e300, -1e300};
    lo = {1e300, 1e300, 1e300};
    for (const auto& x : p.pos) {
      lo = {std::min(lo.x, x.x), std::min(lo.y, x.y), std::min(lo.z, x.z)};
      hi = {std::max(hi.x, x.x), std::max(hi.y, x.y), std::max(hi.z, x.z)};
    }
    if (p.size() == 0) lo = hi = Vec3{};
    const double ext[3] = {hi.x - lo.x, hi.y - lo.y, hi.z - lo.z};
    double cs = size;
    for (;;) {  // cap the number of cells: a pathological spread would exhaust memory
      std::size_t total = 1;
      for (int d = 0; d < 3; ++d) {
        n[d] = std::max(1, static_cast<int>(std::floor(ext[d] / cs)));
        total *= static_cast<std::size_t>(n[d]);
      }
      if (total <= 4 * p.size() + 64) break;
      cs *= 1.26;
    }
    for (int d = 0; d < 3; ++d) inv[d] = ext[d] > 0 ? n[d] / ext[d] : 0.0;
  }
  std::array<int, 3> coords(const Vec3& x) const {
    auto c = [](double v, double l, double iv, int nn) {
      return std::clamp(static_cast<int>(std::floor((v - l) * iv)), 0, nn - 1);
    };
    return {c(x.x, lo.x, inv[0], n[0]), c(x.y, lo.y, inv[1], n[1]), c(x.z, lo.z, inv[2], n[2])};
  }
  std::uint32_t index(const std::array<int, 3>& c) const {
    return static_cast<std::uint32_t>((c[2] * n[1] + c[1]) * n[0] + c[0]);
  }
  std::size_t count() const { return static_cast<std::size_t>(n[0]) * n[1] * n[2]; }
  bool inside(const std::array<int, 3>& c) const {
    return c[0] >= 0 && c[1] >= 0 && c[2] >= 0 && c[0] < n[0] && c[1] < n[1] && c[2] < n[2];
  }

  /// Visit the particles of the 27 cells around point x (order[start[c] .. start[c+1]) lists
  /// the particles of cell c).
  template <class F>
  void for_each_near(const Vec3& x, const std::vector<std::uint32_t>& start, const std::vector<std::uint32_t>& order,
                     F&& visit) const {
    const auto c = coords(x);
    for (int dz = -1; dz <= 1; ++dz)
      for (int dy = -1; dy <= 1; ++dy)
        for (int dx = -1; dx <= 1; ++dx) {
          const std::array<int, 3> cc{c[0] + dx, c[1] + dy, c[2] + dz};
          if (!inside(cc)) continue;
          const std::uint32_t ci = index(cc);
          for (std::uint32_t k = start[ci]; k < start[ci + 1]; ++k) visit(order[k]);
        }
  }
  /// Visit the particles of a's cell from a on and of the 13 neighbouring cells with a larger
  /// index (particles sorted by cell: every b > a near a), in index order.
  template <class F>
  void for_each_later(std::uint32_t a, const Vec3& xa, const std::vector<std::uint32_t>& start,
                      const std::vector<std::uint32_t>& cell_of, F&& visit) const {
    const auto c = coords(xa);
    for (std::uint32_t k = a; k < start[cell_of[a] + 1]; ++k) visit(k);
    for (int dz = 0; dz <= 1; ++dz)
      for (int dy = dz == 0 ? 0 : -1; dy <= 1; ++dy)
        for (int dx = dz == 0 && dy == 0 ? 1 : -1; dx <= 1; ++dx) {
          const std::array<int, 3> cc{c[0] + dx, c[1] + dy, c[2] + dz};
          if (!inside(cc)) continue;
          const std::uint32_t ci = index(cc);
          for (std::uint32_t k = start[ci]; k < start[ci + 1]; ++k) visit(k);
        }
  }
};


void NeighbourList::build(Particles& p, const Periodicity& per) {
  const double t_start = omp_get_wtime();
  const std::size_t n = p.size();
  const bool par = n > kParallelMin;
  // The last build's list, kept for the history carry-over (step 4): its pairs and gather
  // index refer to the particles' indices before this build's re-sort.
  old_pairs_.swap(pairs);
  old_history_.swap(history);
  old_gather_start_.swap(gather_start);
  old_gather_entry_.swap(gather_entry);
  const bool carry = !old_pairs_.empty();
  wrap_into_wedge(p, per, par);  // 1.
  const double rmax = p.max_radius();
  const double reach = s_.range_max + s_.skin;  // beyond contact
  const double cut_max = 2.0 * rmax + reach;     // largest centre-to-centre cut
  const int m = images_for_build(p, per, cut_max);
  images_ = m;
  CellGrid grid;  // 2.
  grid.setup(p, cut_max);
  sort_and_track(p, grid, par, carry);
  find_pairs(p, per, grid, m, reach, cut_max, par);  // 3.
  history.assign(pairs.size(), PairHistory{});  // 4.
  if (carry) carry_history(per, par);
  build_gather(n);
  build_pos_ = p.pos;
  old_ids_ = p.id;
  ++builds;
  build_seconds += omp_get_wtime() - t_start;
}

void NeighbourList::wrap_into_wedge(Particles& p, const Periodicity& per, bool par) {
  // 1. Wrap moving particles into the wedge; remember the rotation applied (t = -1, 0, 1).
  const std::size_t n = p.size();
  wrap_.assign(n, 0);
  if (!per.periodic()) return;
#pragma omp parallel for schedule(static) if (par)
  for (std::size_t i = 0; i < n; ++i) {
    if (p.kind[i] == Kind::Fixed) continue;
    const int t = per.wrap_sign(p.pos[i]);
    if (t == 0) continue;
    const RotZ R = per.rotation(t);
    p.pos[i] = R(p.pos[i]);
    p.vel[i] = R(p.vel[i]);
    p.omega[i] = R(p.omega[i]);
    p.ref_pos[i] = R(p.ref_pos[i]);
    wrap_[i] = static_cast<std::int8_t>(t);
  }
}

void NeighbourList::sort_and_track(Particles& p, const CellGrid& grid, bool par, bool carry) {
  // 2. Re-sort particles by cell for locality; pre_of_[k]: the index before this build's
  //    re-sort of the particle now at k. order_[cell_start_[c] .. cell_start_[c+1]) lists
  //    the particles of cell c.
  const std::size_t n = p.size();
  cell_of_.resize(n);
#pragma omp parallel for schedule(static) if (par)
  for (std::size_t i = 0; i < n; ++i) cell_of_[i] = grid.index(grid.coords(p.pos[i]));
  sort_by_cell(grid.count());
  pre_of_.resize(n);
  if (s_.sort) {
    p.permute(order_);
    pre_of_.swap(order_);
    order_.resize(n);
#pragma omp parallel for schedule(static) if (par)
    for (std::size_t k = 0; k < n; ++k) {
      order_[k] = static_cast<std::uint32_t>(k);
      cell_of_[k] = grid.index(grid.coords(p.pos[k]));
    }
  } else {
    for (std::size_t k = 0; k < n; ++k) pre_of_[k] = static_cast<std::uint32_t>(k);
  }
  // old_of_[k]: the index at the last build of the particle now at k (by persistent id;
  // kNone for a particle the last build did not see).
  old_of_.assign(n, kNone);
  if (!carry) return;
  std::uint32_t id_max = 0;
  for (std::uint32_t x : old_ids_) id_max = std::max(id_max, x);
  index_of_id_.assign(static_cast<std::size_t>(id_max) + 1, kNone);
  for (std::size_t i = 0; i < old_ids_.size(); ++i) index_of_id_[old_ids_[i]] = static_cast<std::uint32_t>(i);
#pragma omp parallel for schedule(static) if (par)
  for (std::size_t k = 0; k < n; ++k)
    if (p.id[k] <= id_max) old_of_[k] = index_of_id_[p.id[k]];
}

void NeighbourList::find_pairs(const Particles& p, const Periodicity& per, const CellGrid& grid, int m, double reach,
                               double cut_max, bool par) {
  // 3. Pairs: direct neighbours, then images across the seam (b near a's image s = 1..m), in
  //    the order of pair_order_key (its reasons at find_pairs in dem/neighbours.hpp).
  const std::size_t n = p.size();
  auto within = [&](std::uint32_t a, const Vec3& xb, std::uint32_t b) {
    const double cut = p.radius[a] + p.radius[b] + reach;
    return norm2(p.pos[a] - xb) < cut * cut;
  };
  const int nthreads = par ? omp_get_max_threads() : 1;
  if (thread_pairs_.size() < static_cast<std::size_t>(nthreads)) thread_pairs_.resize(static_cast<std::size_t>(nthreads));
  if (thread_seam_.size() < static_cast<std::size_t>(nthreads)) thread_seam_.resize(static_cast<std::size_t>(nthreads));
  std::vector<std::size_t> offset(static_cast<std::size_t>(nthreads) + 1, 0);
  std::vector<std::size_t> seam_offset(static_cast<std::size_t>(nthreads) + 1, 0);
  const auto earlier = [](const Pair& x, const Pair& y) { return pair_order_key(x) < pair_order_key(y); };
  // The region can run out of memory (the lists grow): an exception may not leave it, so
  // each thread's work runs through `errors` and the first exception is thrown after it.
  RegionErrors errors;
  static const bool inject_bad_alloc = [] {  // the regression test's failing allocation
    const char* v = std::getenv("WETSHEAR_TEST_BAD_ALLOC");
    return v != nullptr && std::string_view(v) == "neighbours";
  }();
#pragma omp parallel num_threads(nthreads)
  {
    const auto id = static_cast<std::size_t>(omp_get_thread_num());
    std::vector<Pair>& mine = thread_pairs_[id];
    std::vector<Pair>& seam = thread_seam_[id];
    mine.clear();
    seam.clear();
#pragma omp for schedule(static) nowait
    for (std::uint32_t a = 0; a < n; ++a) errors.run([&] {
      if (inject_bad_alloc && a + 1 == n) throw std::bad_alloc();
      const std::size_t first = mine.size();
      auto direct = [&](std::uint32_t b) {
        if (b <= a || (!p.is_free(a) && !p.is_free(b))) return;
        if (within(a, p.pos[b], b)) mine.push_back(canonical(p, a, b, 0));
      };
      if (s_.sort) grid.for_each_later(a, p.pos[a], cell_start_, cell_of_, direct);  // b > a: a's cell or a later one
      else grid.for_each_near(p.pos[a], cell_start_, order_, direct);
      std::sort(mine.begin() + static_cast<std::ptrdiff_t>(first), mine.end(), earlier);  // a handful
      // Every ordered (a, b) with s > 0 covers the images +-s of an unordered pair, and a's
      // own images once each (b == a).
      Vec3 prev = p.pos[a];  // a's image s - 1
      for (int s = 1; s <= m; ++s) {
        const Vec3 y = per.rotation(s)(p.pos[a]);  // a's image s, in the wedge [s Phi, (s+1) Phi)
        // Cheap filter: the image's distance to the wedge, the nearer of its faces Phi (the
        // distance of image s - 1 to the face 0) and 0 (§4.1).
        const double gap = std::min(Periodicity::distance_to_face0(prev), Periodicity::distance_to_face0(y));
        prev = y;
        if (gap >= cut_max) continue;
        grid.for_each_near(y, cell_start_, order_, [&](std::uint32_t b) {
          if (!p.is_free(a) && !p.is_free(b)) return;
          if (within(b, y, a)) seam.push_back(canonical(p, b, a, s));  // (b, a's image s Phi)
        });
      }
    });
    offset[id + 1] = mine.size();
    seam_offset[id + 1] = seam.size();
#pragma omp barrier
#pragma omp single
    errors.run([&] {
      for (int t = 0; t < nthreads; ++t) {
        offset[static_cast<std::size_t>(t) + 1] += offset[static_cast<std::size_t>(t)];
        seam_offset[static_cast<std::size_t>(t) + 1] += seam_offset[static_cast<std::size_t>(t)];
      }
      direct_.resize(offset.back());
      seam_.resize(seam_offset.back());
    });
    if (!errors.failed()) {  // after the single's barrier: every thread sees the same
      std::copy(mine.begin(), mine.end(), direct_.begin() + static_cast<std::ptrdiff_t>(offset[id]));
      std::copy(seam.begin(), seam.end(), seam_.begin() + static_cast<std::ptrdiff_t>(seam_offset[id]));
    }
  }
  errors.rethrow();
  std::sort(seam_.begin(), seam_.end(), earlier);
  pairs.resize(direct_.size() + seam_.size());
  std::merge(direct_.begin(), direct_.end(), seam_.begin(), seam_.end(), pairs.begin(), earlier);
}

void NeighbourList::carry_history(const Periodicity& per, bool par) {
  // 4. History carried over from the last build by the particles' old indices: new pair
  //    (A, B, s) was old pair (old A, old B, s - t_A + t_B) of the last list (the images
  //    follow the wrap t; the orientation, by persistent ids, is the same), its spring
  //    rotated with a's frame. Each pair looks among its earlier partner's few old pairs.
#pragma omp parallel for schedule(static) if (par)
  for (std::size_t k = 0; k < pairs.size(); ++k) {
    const Pair& q = pairs[k];
    const std::uint32_t oa = old_of_[q.a], ob = old_of_[q.b];
    if (oa == kNone || ob == kNone) continue;
    const int ta = wrap_[pre_of_[q.a]];
    const int s_old = q.image - ta + wrap_[pre_of_[q.b]];
    for (std::uint32_t e = old_gather_start_[oa]; e < old_gather_start_[oa + 1]; ++e) {
      const std::uint32_t entry = old_gather_entry_[e];
      if (entry & 2u) continue;  // oa is the old pair's b: not this orientation
      const std::uint32_t ko = entry >> 2;
      const Pair& o = old_pairs_[ko];
      if (o.b != ob || o.image != s_old) continue;
      if (old_history_[ko].empty()) break;
      PairHistory h = old_history_[ko];
      if (ta != 0) h.xi = per.rotation(ta)(h.xi);
      history[k] = h;
      break;
    }
  }
}

void NeighbourList::sort_by_cell(std::size_t ncell) {
  const std::size_t n = cell_of_.size();
  cell_start_.assign(ncell + 1, 0);
  for (std::size_t i = 0; i < n; ++i) ++cell_start_[cell_of_[i] + 1];
  for (std::size_t c = 0; c < ncell; ++c) cell_start_[c + 1] += cell_start_[c];
  order_.resize(n);
  fill_.assign(cell_start_.begin(), cell_start_.end() - 1);
  for (std::size_t i = 0; i < n; ++i) order_[fill_[cell_of_[i]]++] = static_cast<std::uint32_t>(i);
}

void NeighbourList::build_gather(std::size_t n) {
  // Gather index in a fixed order: the force sum per particle is independent of threads.
  if (pairs.size() >= (1u << 30)) throw std::length_error("neighbour list: more than 2^30 pairs");
  gather_start.assign(n + 1, 0);
  for (const auto& q : pairs) {
    ++gather_start[q.a + 1];
    ++gather_start[q.b + 1];
  }
  for (std::size_t i = 0; i < n; ++i) gather_start[i + 1] += gather_start[i];
  gather_entry.resize(2 * pairs.size());
  {
    thread_local std::vector<std::uint32_t> fill;
    fill.assign(gather_start.begin(), gather_start.end() - 1);
    for (std::uint32_t k = 0; k < pairs.size(); ++k) {
      const std::uint32_t seam = pairs[k].image != 0 ? 1u : 0u;
      gather_entry[fill[pairs[k].a]++] = (k << 2) | seam;
      gather_entry[fill[pairs[k].b]++] = (k << 2) | 2u | seam;
    }
  }
}

void NeighbourList::restore(std::vector<Pair> p, std::vector<PairHistory> h, std::vector<Vec3> build_pos,
                            const std::vector<std::uint32_t>& ids) {
  pairs = std::move(p);
  history = std::move(h);
  build_pos_ = std::move(build_pos);
  build_gather(ids.size());
  old_ids_ = ids;  // the saved pairs' indices are the restored particles'

}

std::vector<Pair> NeighbourList::brute_force(const Particles& p, const Periodicity& per, double skin,
                                             double range_max) {
  std::vector<Pair> out;
  const std::uint32_t n = static_cast<std::uint32_t>(p.size());
  const double reach = skin + range_max;
  const int images = per.max_images();  // every valid image, whether the build needs it or not
  for (std::uint32_t a = 0; a < n; ++a)
    for (std::uint32_t b = 0; b < n; ++b) {
      if (!p.is_free(a) && !p.is_free(b)) continue;
      const double cut = p.radius[a] + p.radius[b] + reach;
      if (b > a && norm2(p.pos[a] - p.pos[b]) < cut * cut) out.push_back(canonical(p, a, b, 0));
      for (int s = 1; s <= images; ++s)
        if (norm2(p.pos[b] - per.rotation(s)(p.pos[a])) < cut * cut) out.push_back(canonical(p, b, a, s));
    }
  return out;
}

}  // namespace ws::dem

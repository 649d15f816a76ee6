// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// Neighbour search: linked cells plus a Verlet list with a skin (issue 3). The list is
// rebuilt when the largest displacement since the last build exceeds half the skin. The
// interaction range includes the largest rupture distance, so no bridge is lost at a
// rebuild. Pair history (PairHistory) is carried across rebuilds, re-sorting and seam
// wrapping by the particles' persistent ids.
#include <cstdint>
#include <vector>

#include "dem/contact/pair.hpp"
#include "dem/particles.hpp"
#include "dem/periodicity.hpp"

namespace ws::dem {

class LeesEdwards;  // dem/lees_edwards.hpp

/// A pair in canonical orientation: id[a] < id[b], or a == b for a particle and its own
/// image (then image > 0); b's position, velocity and spin are rotated by image * Phi into
/// a's frame. |image| <= Periodicity::kMaxImage.
struct Pair {
  std::uint32_t a, b;
  std::int8_t image;
};

class NeighbourList {
 public:
  /// Builds of fewer particles run on one thread.
  static constexpr std::size_t kParallelMin = 2048;
  static constexpr std::uint32_t kNone = 0xffffffffu;
  struct Settings {
    double skin = 0.0;       ///< Verlet skin [m]
    double range_max = 0.0;  ///< largest interaction distance beyond contact (rupture) [m]
    bool sort = true;        ///< re-sort particles by cell at each build (locality)
  };

  NeighbourList() = default;
  explicit NeighbourList(Settings s) : s_(s) {}
  const Settings& settings() const { return s_; }
  /// Periodic images 1..m searched by the last build() (0 without a seam).
  int images() const { return images_; }

  /// Wrap particles into the wedge, optionally re-sort by cell, find pairs (direct and with
  /// the images 1..m the particles nearest the axis need), carry history. Runs on the
  /// OpenMP threads above kParallelMin particles; the list (order included) and the
  /// histories do not depend on the thread count. Throws
  /// std::runtime_error where m exceeds Periodicity::max_images().
  void build(Particles& p, const Periodicity& per);
  /// The same for the shear box's Lees–Edwards boundary (dem/lees_edwards.cpp): particles
  /// wrapped into the box with the velocity jump, pairs across the sliding images (Pair::image
  /// is the image code), history carried by the pair's ids; the reach includes
  /// LeesEdwards::drift_allowance. One thread; no re-sort. Throws std::runtime_error where a
  /// box side is below twice the largest centre-to-centre cut (a pair would have two images).
  void build(Particles& p, LeesEdwards& box);
  /// Take over a saved list (checkpoint restart): pairs, histories, positions at the build,
  /// the ids of the particles the pairs index.
  void restore(std::vector<Pair> p, std::vector<PairHistory> h, std::vector<Vec3> build_pos,
               const std::vector<std::uint32_t>& ids);
  const std::vector<Vec3>& build_positions() const { return build_pos_; }
  /// The last build saw n particles (else the list must be rebuilt).
  bool tracks(std::size_t n) const { return build_pos_.size() == n; }
  /// Particle i, now at x, has moved more than skin / 2 since the last build.
  bool moved_too_far(std::size_t i, const Vec3& x) const {
    return norm2(x - build_pos_[i]) > 0.25 * s_.skin * s_.skin;
  }

  std::vector<Pair> pairs;  ///< in the cell order of each pair's earlier partner
  std::vector<PairHistory> history;  ///< parallel to pairs
  /// Per-particle index of its pairs: particle k's pairs are entries [start[k], start[k+1])
  /// of `entry`, in pair order, each (pair_index << 2) | (role << 1) | seam (role 0: k is a,
  /// 1: k is b; seam: the pair uses an image across the seam). The engine's ordered scatter
  /// finds each particle's first pair and its deferred shares here.
  std::vector<std::uint32_t> gather_start, gather_entry;
  std::size_t builds = 0;
  double build_seconds = 0.0;  ///< wall time spent in build() (benchmarks report its share)

  /// Brute-force reference search (O(N^2 max_images), for tests): every valid image checked,
  /// the same pairs as build().
  static std::vector<Pair> brute_force(const Particles& p, const Periodicity& per, double skin, double range_max);
  /// The same for the Lees–Edwards box: every pair and every one of the 26 images, with the
  /// reach of build(Particles&, LeesEdwards&).
  static std::vector<Pair> brute_force(const Particles& p, const LeesEdwards& box, double skin, double range_max);

 private:
  struct CellGrid;  // dem/neighbours.cpp
  Settings s_;
  int images_ = 0;
  // The steps of build(Particles&, const Periodicity&), in order (dem/neighbours.cpp).
  void wrap_into_wedge(Particles& p, const Periodicity& per, bool par);
  void sort_and_track(Particles& p, const CellGrid& grid, bool par, bool carry);
  /// Pairs are listed in the order of the key (earlier partner, later partner, image, a):
  /// a contiguous range of pairs then covers one region of the cell, seam pairs included,
  /// which the pair loop's threads need for balance and locality. The key is unique (a pair
  /// is (a, b, image)), so the order is defined and does not depend on the threads: each
  /// thread lists the direct pairs of a contiguous range of particles (all with the earlier
  /// partner a, sorted per particle), the ranges are joined in order, and the few seam pairs,
  /// sorted apart, are merged in.
  void find_pairs(const Particles& p, const Periodicity& per, const CellGrid& grid, int m, double reach,
                  double cut_max, bool par);
  void carry_history(const Periodicity& per, bool par);
  // The steps of build(Particles&, LeesEdwards&) (dem/lees_edwards.cpp).
  void find_box_pairs(const Particles& p, const LeesEdwards& box, double reach, double cut_max);
  void carry_box_history(const Particles& p);
  void build_gather(std::size_t n);
  /// Counting sort of the particles by cell_of_ (ncell cells) into cell_start_ and order_.
  void sort_by_cell(std::size_t ncell);
  std::vector<Vec3> build_pos_;
  // scratch, reused between builds (no allocation in steady state)
  std::vector<std::uint32_t> cell_of_, cell_start_, order_, fill_;
  std::vector<std::int8_t> wrap_;
  /// The last build's list, its gather index and its particles' ids (history carry-over).
  std::vector<Pair> old_pairs_;
  std::vector<PairHistory> old_history_;
  std::vector<std::uint32_t> old_gather_start_, old_gather_entry_, old_ids_;
  /// Per particle after the re-sort: index before it (wrap_'s), index at the last build.
  std::vector<std::uint32_t> pre_of_, old_of_, index_of_id_;
  std::vector<std::vector<Pair>> thread_pairs_, thread_seam_;  ///< per-thread search results
  std::vector<Pair> direct_, seam_;
};

/// Persistent ids below this (build(Particles&, const Periodicity&) throws std::length_error
/// beyond): the history carry-over's table from id to index has an entry per id up to the
/// largest, and as ids are distinct there are fewer particles, whose indices pair_order_key
/// packs in 28 bits.
inline constexpr std::uint32_t kMaxIds = 1u << 28;

/// The list's order: (earlier partner, later partner, image, a) by index, packed in one
/// integer (indices below 2^28, |image| <= kMaxImage). Unique per pair.
inline std::uint64_t pair_order_key(const Pair& q) {
  const std::uint64_t lo = q.a < q.b ? q.a : q.b, hi = q.a < q.b ? q.b : q.a;
  return (lo << 36) | (hi << 8) | static_cast<std::uint64_t>(q.image + Periodicity::kMaxImage);
}

}  // namespace ws::dem

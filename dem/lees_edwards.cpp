// SPDX-License-Identifier: GPL-3.0-or-later
// Neighbour search across the Lees–Edwards boundary of the shear box (docs/physics.md E54).
#include "dem/lees_edwards.hpp"

#include <fmt/format.h>
#include <omp.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <stdexcept>
#include <utility>

#include "dem/neighbours.hpp"

namespace ws::dem {
namespace {

/// "b's image c is near a" in canonical orientation (smaller id first; the other way round
/// the image of a near b is -c).
Pair oriented(const Particles& p, std::uint32_t a, std::uint32_t b, int c) {
  if (p.id[a] < p.id[b]) return {a, b, static_cast<std::int8_t>(c)};
  return {b, a, static_cast<std::int8_t>(-c)};
}


/// The reach beyond contact of the box's list: interaction range, skin, image drift.
double box_reach(double skin, double range_max) { return range_max + skin + LeesEdwards::drift_allowance(skin); }

std::uint64_t id_key(std::uint32_t a, std::uint32_t b) { return (static_cast<std::uint64_t>(a) << 32) | b; }

}  // namespace

void NeighbourList::build(Particles& p, LeesEdwards& box) {
  const double t_start = omp_get_wtime();
  const std::size_t n = p.size();
  old_pairs_.swap(pairs);
  old_history_.swap(history);
  const bool carry = !old_pairs_.empty();  // the last build's indices: no re-sort here, old_ids_ name them
  // 1. delta into [-Lx/2, Lx/2), particles into the box (E54).
  box.mark_built();
  for (std::size_t i = 0; i < n; ++i)
    if (p.kind[i] != Kind::Fixed) box.wrap(p.pos[i], p.vel[i]);
  const double reach = box_reach(s_.skin, s_.range_max);
  const double cut_max = 2.0 * p.max_radius() + reach;
  const std::array<double, 3> len{box.lx(), box.ly(), box.lz()};
  for (int d = 0; d < 3; ++d)
    if (len[static_cast<std::size_t>(d)] <= 2.0 * cut_max)
      throw std::runtime_error(fmt::format(
          "neighbour list: the shear box's side {} = {:.4g} m is not above twice the largest centre-to-centre cut "
          "{:.4g} m (a pair would see two images); use more particles",
          "xyz"[d], len[static_cast<std::size_t>(d)], cut_max));
  images_ = 1;
  find_box_pairs(p, box, reach, cut_max);  // 2. and 3.
  history.assign(pairs.size(), PairHistory{});  // 4.
  if (carry) carry_box_history(p);
  build_gather(n);
  build_pos_ = p.pos;
  old_ids_ = p.id;
  ++builds;
  build_seconds += omp_get_wtime() - t_start;
}

namespace {
/// The box's cells for the neighbour search: at least cut_max / kSpan wide, periodic in x and
/// y; z is crossed by the images iz, not by the cells.
struct BoxCells {
  /// Cells per cut: the (2 kSpan + 1)^3 cells around a point cover every particle within
  /// cut_max of it. 2: about half the volume (and candidates) of 3^3 cells at least cut_max wide.
  static constexpr int kSpan = 2;
  std::array<double, 3> len{};
  std::array<int, 3> n{};
  BoxCells(const LeesEdwards& box, double cut_max) : len{box.lx(), box.ly(), box.lz()} {
    for (std::size_t d = 0; d < 3; ++d) n[d] = std::max(1, static_cast<int>(std::floor(len[d] * kSpan / cut_max)));
  }
  int coord(double v, std::size_t d) const {
    return std::clamp(static_cast<int>(std::floor((v / len[d] + 0.5) * n[d])), 0, n[d] - 1);
  }
  std::uint32_t index(int cx, int cy, int cz) const { return static_cast<std::uint32_t>((cz * n[1] + cy) * n[0] + cx); }
  std::size_t count() const { return static_cast<std::size_t>(n[0]) * n[1] * n[2]; }
  /// The cells c - kSpan .. c + kSpan modulo n[d], each once, as at most two runs of
  /// consecutive cells [lo, hi] (a run along x is one range of the sorted particles); returns how many.
  using Runs = std::array<std::array<int, 2>, 2>;
  int runs(int c, std::size_t d, Runs& out) const {
    const int nn = n[d], lo = c - kSpan, hi = c + kSpan;
    if (nn <= 2 * kSpan + 1) {  // the whole row
      out[0] = {0, nn - 1};
      return 1;
    }
    if (lo < 0 || hi >= nn) {
      out[0] = {std::max(lo, 0), std::min(hi, nn - 1)};
      out[1] = lo < 0 ? std::array<int, 2>{lo + nn, nn - 1} : std::array<int, 2>{0, hi - nn};
      return 2;
    }
    out[0] = {lo, hi};
    return 1;
  }
};
}  // namespace

void NeighbourList::find_box_pairs(const Particles& p, const LeesEdwards& box, double reach, double cut_max) {
  // 2. The particles sorted by cell (BoxCells).
  const std::size_t n = p.size();
  const BoxCells cells(box, cut_max);
  const auto& len = cells.len;
  cell_of_.resize(n);
  for (std::size_t i = 0; i < n; ++i)
    cell_of_[i] = cells.index(cells.coord(p.pos[i].x, 0), cells.coord(p.pos[i].y, 1), cells.coord(p.pos[i].z, 2));
  sort_by_cell(cells.count());

  // 3. Pairs: for each a and each iz, the point q = x_a - (iz delta, 0, iz Lz) is searched
  //    among the particles of the box; b near q means b's image (ix, iy, iz) near a. Each
  //    pair is found from both partners and kept from the one with the smaller index. The
  //    test of a candidate b is norm2(x_a - image_point(c, x_b)) < cut^2, c's shift from a
  //    table; before it, the branch's z and y components alone (those of image c, whatever
  //    ix): norm2 is at least each one's square (rounding is monotone), so a square at or
  //    above cut^2 rejects exactly the pairs the whole test would, before the divisions.
  pairs.clear();
  const LeesEdwards::Table shift = box.shifts();
  constexpr int span = BoxCells::kSpan;
  for (std::uint32_t a = 0; a < n; ++a) {
    const Vec3 xa = p.pos[a];
    const bool a_free = p.is_free(a);
    for (int iz = -1; iz <= 1; ++iz) {
      Vec3 q = xa;
      q.x -= iz * box.offset();
      q.z -= iz * box.lz();
      if (q.z < -0.5 * len[2] - cut_max || q.z >= 0.5 * len[2] + cut_max) continue;
      const double qx = q.x - len[0] * std::floor(q.x / len[0] + 0.5);
      BoxCells::Runs xs{}, ys{};
      const int mx = cells.runs(cells.coord(qx, 0), 0, xs), my = cells.runs(cells.coord(q.y, 1), 1, ys);
      const int cz = cells.coord(q.z, 2);
      const double sz = shift[static_cast<std::size_t>(LeesEdwards::code(0, 0, iz) + LeesEdwards::kMaxCode)].z;
      for (int z = std::max(0, cz - span); z <= std::min(cells.n[2] - 1, cz + span); ++z)
        for (int j = 0; j < my; ++j)
          for (int y = ys[static_cast<std::size_t>(j)][0]; y <= ys[static_cast<std::size_t>(j)][1]; ++y)
            for (int i = 0; i < mx; ++i) {
              const auto& run = xs[static_cast<std::size_t>(i)];
              const std::uint32_t end = cell_start_[cells.index(run[1], y, z) + 1];
              for (std::uint32_t k = cell_start_[cells.index(run[0], y, z)]; k < end; ++k) {
                const std::uint32_t b = order_[k];
                if (b <= a || (!a_free && !p.is_free(b))) continue;
                const Vec3 xb = p.pos[b];
                const double cut = p.radius[a] + p.radius[b] + reach, cut2 = cut * cut;
                const double dz = xa.z - (xb.z + sz);
                if (dz * dz >= cut2) continue;
                const double ky = std::round((q.y - xb.y) / len[1]);
                if (std::abs(ky) > 1.0) continue;
                const int c0 = LeesEdwards::code(0, static_cast<int>(ky), iz);
                const double dy = xa.y - (xb.y + shift[static_cast<std::size_t>(c0 + LeesEdwards::kMaxCode)].y);
                if (dy * dy >= cut2) continue;
                const double kx = std::round((q.x - xb.x) / len[0]);
                if (std::abs(kx) > 1.0) continue;
                const int c = c0 + static_cast<int>(kx);
                if (norm2(xa - (xb + shift[static_cast<std::size_t>(c + LeesEdwards::kMaxCode)])) < cut2)
                  pairs.push_back(oriented(p, a, b, c));
              }
            }
    }
  }
  std::sort(pairs.begin(), pairs.end(),
            [](const Pair& x, const Pair& y) { return pair_order_key(x) < pair_order_key(y); });
}

void NeighbourList::carry_box_history(const Particles& p) {
  // 4. History by the pair's ids (a pair has one image: the sides exceed twice the cut), the
  //    spring unchanged (translations turn nothing).
  std::vector<std::pair<std::uint64_t, std::uint32_t>> old;
  old.reserve(old_pairs_.size());
  for (std::uint32_t k = 0; k < old_pairs_.size(); ++k)
    if (!old_history_[k].empty()) old.emplace_back(id_key(old_ids_[old_pairs_[k].a], old_ids_[old_pairs_[k].b]), k);
  std::sort(old.begin(), old.end());
  for (std::size_t k = 0; k < pairs.size(); ++k) {
    const std::uint64_t key = id_key(p.id[pairs[k].a], p.id[pairs[k].b]);
    const auto it = std::lower_bound(old.begin(), old.end(), std::pair{key, std::uint32_t{0}});
    if (it != old.end() && it->first == key) history[k] = old_history_[it->second];
  }
}

std::vector<Pair> NeighbourList::brute_force(const Particles& p, const LeesEdwards& box, double skin,
                                             double range_max) {
  std::vector<Pair> out;
  const auto n = static_cast<std::uint32_t>(p.size());
  const double reach = box_reach(skin, range_max);
  for (std::uint32_t a = 0; a < n; ++a)
    for (std::uint32_t b = a + 1; b < n; ++b) {
      if (!p.is_free(a) && !p.is_free(b)) continue;
      const double cut = p.radius[a] + p.radius[b] + reach;
      for (int c = -LeesEdwards::kMaxCode; c <= LeesEdwards::kMaxCode; ++c)
        if (norm2(p.pos[a] - box.image_point(c, p.pos[b])) < cut * cut) out.push_back(oriented(p, a, b, c));
    }
  return out;
}

}  // namespace ws::dem

// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// The pairs of a neighbour list as keys by the particles' ids and the image, for comparing two
// lists whatever their order and the particles' storage order: a build against its brute-force
// reference, the histories before and after a rebuild. (The list itself carries history by the
// particles' indices at the last build, dem/neighbours.cpp, or by an id key of its own in the
// shear box, dem/lees_edwards.cpp.)
#include <algorithm>
#include <cstdint>
#include <vector>

#include "dem/neighbours.hpp"
#include "dem/particles.hpp"

namespace ws::dem::test {

/// The key of the pair (id_a, id_b, image): 28 bits per id (ids below kMaxIds), 8 bits for
/// image + kMaxImage in [0, 254].
inline std::uint64_t pair_key(std::uint32_t id_a, std::uint32_t id_b, int image) {
  return (static_cast<std::uint64_t>(id_a) << 36) | (static_cast<std::uint64_t>(id_b) << 8) |
         static_cast<std::uint64_t>(image + Periodicity::kMaxImage);
}

inline std::vector<std::uint64_t> sorted_pair_keys(const Particles& p, const std::vector<Pair>& pairs) {
  std::vector<std::uint64_t> k;
  k.reserve(pairs.size());
  for (const auto& q : pairs) k.push_back(pair_key(p.id[q.a], p.id[q.b], q.image));
  std::sort(k.begin(), k.end());
  return k;
}

}  // namespace ws::dem::test

// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// The pairs of a neighbour list as sorted keys (ids and image), for comparing two lists whatever
// their order: a build against its brute-force reference.
#include <algorithm>
#include <cstdint>
#include <vector>

#include "dem/neighbours.hpp"
#include "dem/particles.hpp"

namespace ws::dem::test {

inline std::vector<std::uint64_t> sorted_pair_keys(const Particles& p, const std::vector<Pair>& pairs) {
  std::vector<std::uint64_t> k;
  k.reserve(pairs.size());
  for (const auto& q : pairs) k.push_back(pair_key(p.id[q.a], p.id[q.b], q.image));
  std::sort(k.begin(), k.end());
  return k;
}

}  // namespace ws::dem::test

// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// Which pair loop runs: the scalar reference path, or the pair law on vector lanes
// (dem/contact/kernel.hpp) for one instruction set, chosen once at run time. The default
// build is portable x86-64; the lane kernels for SSE2 (2 lanes), AVX2 (4) and AVX-512F (8)
// are each compiled for their instruction set in their own file (kernel_*.cpp) and only
// called where the CPU has it. Every level gives the scalar path's result bit for bit.
#include <cstddef>
#include <cstdint>
#include <string>

#include "dem/contact/pair.hpp"
#include "dem/vec3.hpp"

namespace ws::dem {
struct Pair;
}

namespace ws::dem::simd {

enum class Level : std::uint8_t {
  Auto,    ///< WETSHEAR_SIMD if set, else default_level()
  Scalar,  ///< one pair at a time (the reference path)
  SSE2,    ///< 2 lanes
  AVX2,    ///< 4 lanes
  AVX512,  ///< 8 lanes (AVX-512F)
};

/// What Auto runs without WETSHEAR_SIMD: AVX2 where the CPU has it (measured 1.5-1.8x faster
/// than the scalar path on the paper wedge, docs/performance.md, issue 29), else the scalar path
/// (SSE2's two lanes measured slower). AVX-512 runs on request only: untimed so far.
Level default_level();

/// Name as WETSHEAR_SIMD spells it: scalar, sse2, avx2, avx512, auto.
const char* name(Level level);
/// Whether this CPU (and its operating system) runs `level`.
bool supported(Level level);
/// The widest level this CPU runs.
Level widest();
/// The concrete level a request runs on: Auto becomes WETSHEAR_SIMD when that is set (auto
/// there: widest()), else default_level(); a level the CPU lacks, or an unknown WETSHEAR_SIMD, is an InputError (exit 2).
Level resolve(Level requested);
/// Parse a level name (WETSHEAR_SIMD, --simd); InputError naming `key` on anything else.
Level parse(const std::string& text, const std::string& key);

/// How a lane kernel maps b to its image in a's frame (pairs with Pair::image != 0), as the
/// boundary's map_image does: rotated by the wedge's table (Periodicity: position, velocity
/// and spin), or translated with the sliding images' velocity jump (LeesEdwards: the spin
/// unchanged). rotation is set, or shift and velocity are.
struct ImageMaps {
  const RotZ* rotation = nullptr;  ///< rotation[s]: by s Phi, s in [-Periodicity::kMaxImage, kMaxImage]
  const Vec3* shift = nullptr;     ///< shift[c]: LeesEdwards::shift(c), c in [-LeesEdwards::kMaxCode, kMaxCode]
  const Vec3* velocity = nullptr;  ///< velocity[c]: LeesEdwards::velocity_jump(c)
};

/// The particle and pair arrays a lane kernel reads (and the histories it updates).
struct PairArrays {
  const Vec3* pos;
  const Vec3* vel;
  const Vec3* omega;
  const double* radius;
  const Pair* pairs;
  PairHistory* history;
  ImageMaps images;
  Vec3* force = nullptr;   ///< Output::Sums: the force sums the pairs' shares are added to
  Vec3* torque = nullptr;  ///< Output::Sums: the torque sums
  /// Output::Sums in one range of the engine's ordered scatter (else nullptr): particle i is
  /// the range's where first_pair[i] >= owned_from. A share for a particle that is not is
  /// left out, and the pair's result (force, torques, interacting; interacting = false for a
  /// pair that is apart) goes to deferred[k] for the engine to add after the barrier.
  const std::uint32_t* first_pair = nullptr;
  std::uint32_t owned_from = 0;
  PairResult* deferred = nullptr;
};

/// What the lane kernel makes of the live pairs' results.
enum class Output : std::uint8_t {
  Full,  ///< every field of res[c] (steps that keep their results or visit the pairs)
  Sums,  ///< no res: each interacting pair's shares for a and b added straight to
         ///< PairArrays::force and torque, in pair order, as the engine's scatter adds them
         ///< (in an ordered scatter's range: its own particles' shares, the rest deferred)
};

/// Pairs [j0, j1) in two passes. Pass 1 classifies them N at a time: a pair that is apart
/// without a bridge (the law's first return) gets its spring cleared, the others' indices
/// go to live[0..m) in pair order. Pass 2 evaluates the law (Contact::evaluate, the one
/// body) on the live pairs N at a time, gathering from the arrays, into res[0..m), and
/// updates their histories. Returns m. Bitwise what the scalar path computes for each pair.
/// O: what becomes of the results (Output; Sums does not touch res). Measured on the peers'
/// bed, one thread: Sums took 0.84x the CPU time of a round trip through res of the force and
/// torques alone, which took 0.94x Full's (docs/performance.md, issue 29).
template <class Law, int N, Output O>
std::size_t evaluate_block(const Law& law, const PairArrays& a, double dt, std::uint32_t j0, std::uint32_t j1,
                           std::uint32_t* live, PairResult* res);

template <class Law>
using BlockFn = std::size_t (*)(const Law&, const PairArrays&, double, std::uint32_t, std::uint32_t,
                                std::uint32_t*, PairResult*);

/// The lane kernel of a resolved vector level (nullptr for Scalar) and output O.
template <class Law, Output O>
BlockFn<Law> block_kernel(Level level) {
  switch (level) {
    case Level::SSE2: return &evaluate_block<Law, 2, O>;
    case Level::AVX2: return &evaluate_block<Law, 4, O>;
    case Level::AVX512: return &evaluate_block<Law, 8, O>;
    default: return nullptr;
  }
}

}  // namespace ws::dem::simd

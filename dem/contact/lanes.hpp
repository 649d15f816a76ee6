// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// Several pairs at once: the contact law evaluated on SIMD lanes (std::experimental::simd of
// GCC 12), one pair per lane, branches as masks. The lane type is the machine's native
// width (2 doubles on baseline x86-64, 4 with AVX2, 8 with AVX-512: WETSHEAR_NATIVE).
// Every lane computes what the scalar law computes, in the same order of operations, so
// without contraction into fused multiply-adds (baseline x86-64 has none) the vector path
// gives the scalar path's numbers bit for bit; with them, round-off differences.
#include <experimental/simd>

#include "dem/vec3.hpp"

namespace ws::dem {

namespace stdx = std::experimental;
using Lane = stdx::native_simd<double>;
using LaneMask = Lane::mask_type;
inline constexpr int kLanes = static_cast<int>(Lane::size());

/// Lane l's value of a where m, else b's: select(m, a, b).
WS_HOT_INLINE Lane select(const LaneMask& m, const Lane& a, const Lane& b) {
  Lane r = b;
  stdx::where(m, r) = a;
  return r;
}

/// A 3-vector per lane.
struct Vec3L {
  Lane x, y, z;
};
WS_HOT_INLINE Vec3L operator+(const Vec3L& a, const Vec3L& b) { return {a.x + b.x, a.y + b.y, a.z + b.z}; }
WS_HOT_INLINE Vec3L operator-(const Vec3L& a, const Vec3L& b) { return {a.x - b.x, a.y - b.y, a.z - b.z}; }
WS_HOT_INLINE Vec3L operator-(const Vec3L& a) { return {-a.x, -a.y, -a.z}; }
WS_HOT_INLINE Vec3L operator*(const Lane& s, const Vec3L& a) { return {s * a.x, s * a.y, s * a.z}; }
WS_HOT_INLINE Lane dot(const Vec3L& a, const Vec3L& b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
WS_HOT_INLINE Lane norm2(const Vec3L& a) { return dot(a, a); }
WS_HOT_INLINE Vec3L cross(const Vec3L& a, const Vec3L& b) {
  return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x};
}
WS_HOT_INLINE Vec3L select(const LaneMask& m, const Vec3L& a, const Vec3L& b) {
  return {select(m, a.x, b.x), select(m, a.y, b.y), select(m, a.z, b.z)};
}

/// Lanes from kLanes scalars of a struct array: lanes(p, &T::member) for doubles; vec3 for Vec3.
template <class F>
WS_HOT_INLINE Lane gather(F&& f) {
  return Lane([&](auto l) { return f(static_cast<int>(l)); });
}
template <class F>
WS_HOT_INLINE Vec3L gather3(F&& f) {
  alignas(64) double x[kLanes], y[kLanes], z[kLanes];
  for (int l = 0; l < kLanes; ++l) {
    const Vec3 v = f(l);
    x[l] = v.x;
    y[l] = v.y;
    z[l] = v.z;
  }
  return {Lane(x, stdx::vector_aligned), Lane(y, stdx::vector_aligned), Lane(z, stdx::vector_aligned)};
}
WS_HOT_INLINE Vec3 lane(const Vec3L& v, int l) { return {v.x[l], v.y[l], v.z[l]}; }

}  // namespace ws::dem

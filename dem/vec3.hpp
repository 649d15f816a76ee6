// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// Minimal 3-vector for the inner loops (plain struct: trivially copyable, no aliasing surprises).
#include <cmath>

/// Inner-loop functions that must be inlined into the pair loop (GCC's size heuristics
/// otherwise keep some out of line once several loops instantiate them).
#define WS_HOT_INLINE [[gnu::always_inline]] inline

namespace ws::dem {

struct Vec3 {
  double x = 0, y = 0, z = 0;
  constexpr Vec3() = default;
  constexpr Vec3(double a, double b, double c) : x(a), y(b), z(c) {}
  // += and -= always inlined: the lane kernels add the pairs' shares with them
  // (dem/contact/kernel.hpp), and no copy of them may be compiled there with their instruction set
  WS_HOT_INLINE constexpr Vec3& operator+=(const Vec3& o) { x += o.x; y += o.y; z += o.z; return *this; }
  WS_HOT_INLINE constexpr Vec3& operator-=(const Vec3& o) { x -= o.x; y -= o.y; z -= o.z; return *this; }
  constexpr Vec3& operator*=(double s) { x *= s; y *= s; z *= s; return *this; }
};
constexpr Vec3 operator+(Vec3 a, const Vec3& b) { return a += b; }
constexpr Vec3 operator-(Vec3 a, const Vec3& b) { return a -= b; }
constexpr Vec3 operator-(const Vec3& a) { return {-a.x, -a.y, -a.z}; }
constexpr Vec3 operator*(double s, Vec3 a) { return a *= s; }
constexpr Vec3 operator*(Vec3 a, double s) { return a *= s; }
constexpr double dot(const Vec3& a, const Vec3& b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
constexpr Vec3 cross(const Vec3& a, const Vec3& b) {
  return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x};
}
inline double norm(const Vec3& a) { return std::sqrt(dot(a, a)); }
constexpr double norm2(const Vec3& a) { return dot(a, a); }

/// Rotation about the z axis by a precomputed (cos, sin).
struct RotZ {
  double c = 1, s = 0;
  static RotZ angle(double phi) { return {std::cos(phi), std::sin(phi)}; }
  // always inlined: the lane kernels call it (dem/contact/kernel.hpp), and no copy of it may be
  // compiled there with their instruction set
  WS_HOT_INLINE constexpr Vec3 operator()(const Vec3& v) const { return {c * v.x - s * v.y, s * v.x + c * v.y, v.z}; }
  constexpr RotZ inverse() const { return {c, -s}; }
};

}  // namespace ws::dem

// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// The value types the contact laws are written on (each law once, dem/contact/*.hpp):
//  - double (mask bool, 3-vector Vec3): the scalar reference path, one pair at a time;
//  - Lanes<N>, N doubles in one vector register (mask LaneMask<N>, 3-vector Vec3L<N>): N
//    pairs at once, branches as masks. N = 2 (SSE2), 4 (AVX2), 8 (AVX-512); each N is
//    instantiated only in its own translation unit, compiled for that instruction set
//    (dem/contact/kernel_*.cpp), and the engine picks one at run time (dispatch.hpp).
// A law's body uses only what both provide: + - * / and unary minus (IEEE, exact), sqrt
// (exact), comparisons giving a mask, && || ! on masks, select(m, a, b) (a where m, else
// b), any(m) and all(m) (which guard the work no pair needs: on double they are plain
// branches). Every lane then computes the scalar operations in the scalar order, and, with
// no contraction into fused multiply-adds (-ffp-contract=off, CMakeLists.txt), bit for bit
// the scalar result.
#include <immintrin.h>

#include <cmath>

#include "dem/vec3.hpp"

namespace ws::dem {

// ---- double: the scalar value type ----
WS_HOT_INLINE double sqrt(double x) { return std::sqrt(x); }
WS_HOT_INLINE double select(bool m, double a, double b) { return m ? a : b; }
WS_HOT_INLINE Vec3 select(bool m, const Vec3& a, const Vec3& b) { return m ? a : b; }
WS_HOT_INLINE bool select(bool m, bool a, bool b) { return m ? a : b; }
WS_HOT_INLINE bool any(bool m) { return m; }
WS_HOT_INLINE bool all(bool m) { return m; }

template <int N>
struct Lanes;

/// GCC vector types of N doubles and N 64-bit integers (the masks).
template <int N>
struct vector_types;
template <>
struct vector_types<2> {
  typedef double d __attribute__((vector_size(16)));
  typedef long long i __attribute__((vector_size(16)));
  typedef int i32 __attribute__((vector_size(8)));
};
template <>
struct vector_types<4> {
  typedef double d __attribute__((vector_size(32)));
  typedef long long i __attribute__((vector_size(32)));
  typedef int i32 __attribute__((vector_size(16)));
};
template <>
struct vector_types<8> {
  typedef double d __attribute__((vector_size(64)));
  typedef long long i __attribute__((vector_size(64)));
  typedef int i32 __attribute__((vector_size(32)));
};

/// N lane flags (all bits set: true).
template <int N>
struct LaneMask {
  using V = typename vector_types<N>::i;
  V m;
  WS_HOT_INLINE LaneMask() : m(V{}) {}
  WS_HOT_INLINE explicit LaneMask(V v) : m(v) {}
  WS_HOT_INLINE explicit LaneMask(bool b) : m(V{} - static_cast<long long>(b)) {}
  WS_HOT_INLINE friend LaneMask operator&&(const LaneMask& a, const LaneMask& b) { return LaneMask(a.m & b.m); }
  WS_HOT_INLINE friend LaneMask operator||(const LaneMask& a, const LaneMask& b) { return LaneMask(a.m | b.m); }
  WS_HOT_INLINE friend LaneMask operator!(const LaneMask& a) { return LaneMask(~a.m); }
  WS_HOT_INLINE bool operator[](int l) const { return m[l] != 0; }
  WS_HOT_INLINE friend bool any(const LaneMask& m) {
    if constexpr (N == 2) return _mm_movemask_pd(reinterpret_cast<__m128d>(m.m)) != 0;
    else if constexpr (N == 4) return _mm256_movemask_pd(reinterpret_cast<__m256d>(m.m)) != 0;
    else return _mm512_test_epi64_mask(reinterpret_cast<__m512i>(m.m), reinterpret_cast<__m512i>(m.m)) != 0;
  }
  /// Bit l set where lane l is true.
  WS_HOT_INLINE friend unsigned bits(const LaneMask& m) {
    if constexpr (N == 2) return static_cast<unsigned>(_mm_movemask_pd(reinterpret_cast<__m128d>(m.m)));
    else if constexpr (N == 4) return static_cast<unsigned>(_mm256_movemask_pd(reinterpret_cast<__m256d>(m.m)));
    else return _mm512_test_epi64_mask(reinterpret_cast<__m512i>(m.m), reinterpret_cast<__m512i>(m.m));
  }
  WS_HOT_INLINE friend bool all(const LaneMask& m) { return bits(m) == (1u << N) - 1u; }
  WS_HOT_INLINE friend LaneMask select(const LaneMask& c, const LaneMask& a, const LaneMask& b) {
    return LaneMask((c.m & a.m) | (~c.m & b.m));
  }
};

/// N doubles, one per lane.
template <int N>
struct Lanes {
  static_assert(N == 2 || N == 4 || N == 8);
  using V = typename vector_types<N>::d;
  V v;
  WS_HOT_INLINE Lanes() : v(V{}) {}
  WS_HOT_INLINE explicit Lanes(V x) : v(x) {}
  WS_HOT_INLINE Lanes(double x) {  // NOLINT: the laws' constants broadcast implicitly
    if constexpr (N == 2) v = _mm_set1_pd(x);
    else if constexpr (N == 4) v = _mm256_set1_pd(x);
    else v = _mm512_set1_pd(x);
  }
  WS_HOT_INLINE double operator[](int l) const { return v[l]; }

  /// N 32-bit indices.
  using Index = typename vector_types<N>::i32;
  /// Lane l = base[idx[l]]: on 2 and 4 lanes loaded one by one (on the AMD Zen 3, AVX2's
  /// hardware gather took 1.05x the CPU time on the peers' bed), on 8 the AVX-512 gather.
  WS_HOT_INLINE static Lanes gather(const double* base, const Index& idx) {
    if constexpr (N == 2) {
      return Lanes(_mm_loadh_pd(_mm_load_sd(base + idx[0]), base + idx[1]));
    } else if constexpr (N == 4) {
      const __m128d lo = _mm_loadh_pd(_mm_load_sd(base + idx[0]), base + idx[1]);
      const __m128d hi = _mm_loadh_pd(_mm_load_sd(base + idx[2]), base + idx[3]);
      return Lanes(_mm256_insertf128_pd(_mm256_castpd128_pd256(lo), hi, 1));
    } else {
      return Lanes(_mm512_mask_i32gather_pd(_mm512_setzero_pd(), __mmask8(0xff), reinterpret_cast<__m256i>(idx), base, 8));
    }
  }

  WS_HOT_INLINE friend Lanes operator+(const Lanes& a, const Lanes& b) { return Lanes(a.v + b.v); }
  WS_HOT_INLINE friend Lanes operator-(const Lanes& a, const Lanes& b) { return Lanes(a.v - b.v); }
  WS_HOT_INLINE friend Lanes operator*(const Lanes& a, const Lanes& b) { return Lanes(a.v * b.v); }
  WS_HOT_INLINE friend Lanes operator/(const Lanes& a, const Lanes& b) { return Lanes(a.v / b.v); }
  WS_HOT_INLINE friend Lanes operator-(const Lanes& a) { return Lanes(-a.v); }
  WS_HOT_INLINE friend LaneMask<N> operator<(const Lanes& a, const Lanes& b) { return LaneMask<N>(a.v < b.v); }
  WS_HOT_INLINE friend LaneMask<N> operator>(const Lanes& a, const Lanes& b) { return LaneMask<N>(a.v > b.v); }
  WS_HOT_INLINE friend LaneMask<N> operator<=(const Lanes& a, const Lanes& b) { return LaneMask<N>(a.v <= b.v); }
  WS_HOT_INLINE friend LaneMask<N> operator>=(const Lanes& a, const Lanes& b) { return LaneMask<N>(a.v >= b.v); }
  WS_HOT_INLINE friend LaneMask<N> operator==(const Lanes& a, const Lanes& b) { return LaneMask<N>(a.v == b.v); }
  WS_HOT_INLINE friend LaneMask<N> operator!=(const Lanes& a, const Lanes& b) { return LaneMask<N>(a.v != b.v); }
  // A double on either side: broadcast first (the same IEEE operation on every lane).
  WS_HOT_INLINE friend Lanes operator+(double a, const Lanes& b) { return Lanes(a) + b; }
  WS_HOT_INLINE friend Lanes operator+(const Lanes& a, double b) { return a + Lanes(b); }
  WS_HOT_INLINE friend Lanes operator-(double a, const Lanes& b) { return Lanes(a) - b; }
  WS_HOT_INLINE friend Lanes operator-(const Lanes& a, double b) { return a - Lanes(b); }
  WS_HOT_INLINE friend Lanes operator*(double a, const Lanes& b) { return Lanes(a) * b; }
  WS_HOT_INLINE friend Lanes operator*(const Lanes& a, double b) { return a * Lanes(b); }
  WS_HOT_INLINE friend Lanes operator/(double a, const Lanes& b) { return Lanes(a) / b; }
  WS_HOT_INLINE friend Lanes operator/(const Lanes& a, double b) { return a / Lanes(b); }
  WS_HOT_INLINE friend LaneMask<N> operator<(const Lanes& a, double b) { return a < Lanes(b); }
  WS_HOT_INLINE friend LaneMask<N> operator>(const Lanes& a, double b) { return a > Lanes(b); }
  WS_HOT_INLINE friend LaneMask<N> operator>=(const Lanes& a, double b) { return a >= Lanes(b); }
  WS_HOT_INLINE friend LaneMask<N> operator==(const Lanes& a, double b) { return a == Lanes(b); }
  WS_HOT_INLINE friend LaneMask<N> operator!=(const Lanes& a, double b) { return a != Lanes(b); }

  WS_HOT_INLINE friend Lanes sqrt(const Lanes& a) {
    if constexpr (N == 2) return Lanes(_mm_sqrt_pd(a.v));
    else if constexpr (N == 4) return Lanes(_mm256_sqrt_pd(a.v));
    else return Lanes(_mm512_mask_sqrt_pd(a.v, __mmask8(0xff), a.v));  // as gather: no undefined operand
  }
  WS_HOT_INLINE friend Lanes select(const LaneMask<N>& m, const Lanes& a, const Lanes& b) {
    return Lanes(m.m ? a.v : b.v);
  }
};

/// A 3-vector per lane.
template <int N>
struct Vec3L {
  Lanes<N> x, y, z;
};
template <int N>
WS_HOT_INLINE Vec3L<N> operator+(const Vec3L<N>& a, const Vec3L<N>& b) { return {a.x + b.x, a.y + b.y, a.z + b.z}; }
template <int N>
WS_HOT_INLINE Vec3L<N> operator-(const Vec3L<N>& a, const Vec3L<N>& b) { return {a.x - b.x, a.y - b.y, a.z - b.z}; }
template <int N>
WS_HOT_INLINE Vec3L<N> operator-(const Vec3L<N>& a) { return {-a.x, -a.y, -a.z}; }
template <int N>
WS_HOT_INLINE Vec3L<N> operator*(const Lanes<N>& s, const Vec3L<N>& a) { return {s * a.x, s * a.y, s * a.z}; }
template <int N>
WS_HOT_INLINE Vec3L<N> operator*(double s, const Vec3L<N>& a) { return Lanes<N>(s) * a; }
template <int N>
WS_HOT_INLINE Lanes<N> dot(const Vec3L<N>& a, const Vec3L<N>& b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
template <int N>
WS_HOT_INLINE Lanes<N> norm2(const Vec3L<N>& a) { return dot(a, a); }
template <int N>
WS_HOT_INLINE Vec3L<N> cross(const Vec3L<N>& a, const Vec3L<N>& b) {
  return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x};
}
template <int N>
WS_HOT_INLINE Vec3L<N> select(const LaneMask<N>& m, const Vec3L<N>& a, const Vec3L<N>& b) {
  return {select(m, a.x, b.x), select(m, a.y, b.y), select(m, a.z, b.z)};
}

/// The mask and 3-vector of a value type: value<double>, value<Lanes<N>>.
template <class T>
struct value;
template <>
struct value<double> {
  using mask = bool;
  using vec = Vec3;
};
template <int N>
struct value<Lanes<N>> {
  using mask = LaneMask<N>;
  using vec = Vec3L<N>;
};
template <class T>
using mask_t = typename value<T>::mask;
template <class T>
using vec_t = typename value<T>::vec;

}  // namespace ws::dem

// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// The lane kernel (simd::evaluate_block, dispatch.hpp): included only by kernel_sse2.cpp,
// kernel_avx2.cpp and kernel_avx512.cpp, each compiled for its instruction set and
// instantiating it for its lane count N alone. Everything it instantiates is therefore
// particular to N (templates on Lanes<N>), and no inline function of the portable code is
// emitted from here with the wider instructions (the ctest kernel_objects checks both:
// only ws::dem::simd symbols on Lanes<N>, no fused multiply-adds).
#include <cstddef>
#include <cstdint>
#include <cstring>

#include "dem/contact/dispatch.hpp"
#include "dem/contact/pair.hpp"
#include "dem/neighbours.hpp"

namespace ws::dem::simd {

static_assert(sizeof(Vec3) == 3 * sizeof(double) && sizeof(RotZ) == 2 * sizeof(double));
static_assert(sizeof(PairHistory) == 4 * sizeof(double) && offsetof(PairHistory, xi) == 0);

/// Lane l = the 3 doubles at p + S i[l] (S = 3: a Vec3 array; 4: the springs of a
/// PairHistory array). On 2 and 4 lanes each vector is loaded whole and the lanes
/// transposed (cheaper than three hardware gathers on the AMD Zen 3 measured); on 8, the
/// AVX-512 gathers.
template <int N, int S = 3>
WS_HOT_INLINE Vec3L<N> gather3(const double* p, const typename Lanes<N>::Index& i) {
  if constexpr (N == 2) {
    const __m128d p0 = _mm_loadu_pd(p + S * i[0]), p1 = _mm_loadu_pd(p + S * i[1]);
    return {Lanes<2>(_mm_unpacklo_pd(p0, p1)), Lanes<2>(_mm_unpackhi_pd(p0, p1)),
            Lanes<2>(_mm_loadh_pd(_mm_load_sd(p + S * i[0] + 2), p + S * i[1] + 2))};
  } else if constexpr (N == 4) {
    const __m256d t02 = _mm256_insertf128_pd(_mm256_castpd128_pd256(_mm_loadu_pd(p + S * i[0])),
                                             _mm_loadu_pd(p + S * i[2]), 1);
    const __m256d t13 = _mm256_insertf128_pd(_mm256_castpd128_pd256(_mm_loadu_pd(p + S * i[1])),
                                             _mm_loadu_pd(p + S * i[3]), 1);
    const __m128d z01 = _mm_loadh_pd(_mm_load_sd(p + S * i[0] + 2), p + S * i[1] + 2);
    const __m128d z23 = _mm_loadh_pd(_mm_load_sd(p + S * i[2] + 2), p + S * i[3] + 2);
    return {Lanes<4>(_mm256_unpacklo_pd(t02, t13)), Lanes<4>(_mm256_unpackhi_pd(t02, t13)),
            Lanes<4>(_mm256_insertf128_pd(_mm256_castpd128_pd256(z01), z23, 1))};
  } else {
    const typename Lanes<N>::Index i3 = i * S;
    return {Lanes<N>::gather(p, i3), Lanes<N>::gather(p + 1, i3), Lanes<N>::gather(p + 2, i3)};
  }
}

/// The indices of N pairs (the last repeated where fewer than N are left), built in
/// registers (element by element, no store and reload).
template <int N>
struct LaneIndices {
  using I = typename Lanes<N>::Index;
  using Wide = typename vector_types<N>::i;
  I a, b, image, k, bridge;
  WS_HOT_INLINE LaneIndices(const PairArrays& arr, const std::uint32_t* ks) {
    for (int l = 0; l < N; ++l) {
      const Pair& q = arr.pairs[ks[l]];
      a[l] = static_cast<int>(q.a);
      b[l] = static_cast<int>(q.b);
      image[l] = q.image;
      k[l] = static_cast<int>(ks[l]);
      bridge[l] = arr.history[ks[l]].bridge;
    }
  }
  WS_HOT_INLINE bool any_seam() const { return any(LaneMask<N>(__builtin_convertvector(image != 0, Wide))); }
  WS_HOT_INLINE LaneMask<N> bridges() const { return LaneMask<N>(__builtin_convertvector(bridge != 0, Wide)); }
};

/// b's image in a's frame on the lanes whose pair has one (Pair::image != 0), as the
/// boundary's map_image (ImageMaps): rotated by the wedge's table, or translated with the
/// sliding images' velocity jump (the spin unchanged). The other lanes are left bit for bit
/// (neither multiplied by the identity nor added a zero).
template <int N>
class LaneImage {
 public:
  WS_HOT_INLINE LaneImage(const ImageMaps& maps, const LaneIndices<N>& ix)
      : maps_(maps), image_(ix.image), seam_(__builtin_convertvector(ix.image != 0, typename LaneIndices<N>::Wide)) {}
  /// b's position.
  WS_HOT_INLINE Vec3L<N> position(const Vec3L<N>& x) const {
    if (maps_.rotation != nullptr) return Rotation(maps_.rotation, image_)(seam_, x);
    return translated(maps_.shift, x);
  }
  /// b's position, velocity and spin.
  WS_HOT_INLINE void state(Vec3L<N>& x, Vec3L<N>& v, Vec3L<N>& w) const {
    if (maps_.rotation != nullptr) {
      const Rotation R(maps_.rotation, image_);
      x = R(seam_, x);
      v = R(seam_, v);
      w = R(seam_, w);
    } else {
      x = translated(maps_.shift, x);
      v = translated(maps_.velocity, v);
    }
  }

 private:
  using Index = typename Lanes<N>::Index;
  /// RotZ::operator() on the lanes of `seam`.
  struct Rotation {
    Lanes<N> c, s;
    WS_HOT_INLINE Rotation(const RotZ* rot, const Index& image) {
      const double* p = reinterpret_cast<const double*>(rot);
      const Index two = image * 2;
      c = Lanes<N>::gather(p, two);
      s = Lanes<N>::gather(p + 1, two);
    }
    WS_HOT_INLINE Vec3L<N> operator()(const LaneMask<N>& seam, const Vec3L<N>& v) const {
      return select(seam, Vec3L<N>{c * v.x - s * v.y, s * v.x + c * v.y, v.z}, v);
    }
  };
  /// Vec3's operator+ with table[image] on the seam lanes.
  WS_HOT_INLINE Vec3L<N> translated(const Vec3* table, const Vec3L<N>& x) const {
    return select(seam_, x + gather3<N>(&table->x, image_), x);
  }
  const ImageMaps& maps_;
  Index image_;
  LaneMask<N> seam_;
};

template <class Law, int N, Output O>
std::size_t evaluate_block(const Law& law, const PairArrays& a, double dt, std::uint32_t j0, std::uint32_t j1,
                           std::uint32_t* live, PairResult* res) {
  using L = Lanes<N>;
  std::size_t m = 0;
  // Pass 1: the law's first return (apart, no bridge) for N pairs at a time.
  for (std::uint32_t j = j0; j < j1; j += N) {
    const int count = j1 - j < static_cast<std::uint32_t>(N) ? static_cast<int>(j1 - j) : N;
    std::uint32_t ks[N];
    for (int l = 0; l < N; ++l) ks[l] = j + static_cast<std::uint32_t>(l < count ? l : count - 1);
    const LaneIndices<N> ix(a, ks);
    const Vec3L<N> xa = gather3<N>(&a.pos->x, ix.a);
    Vec3L<N> xb = gather3<N>(&a.pos->x, ix.b);
    if (ix.any_seam()) xb = LaneImage<N>(a.images, ix).position(xb);
    const L rsum = L::gather(a.radius, ix.a) + L::gather(a.radius, ix.b);
    LaneMask<N> apart = norm2(xa - xb) > rsum * rsum;
    if constexpr (Law::AdhesionLaw::kActive) apart = apart && !ix.bridges();
    const unsigned lanes = (1u << count) - 1u;
    const unsigned out = bits(apart) & lanes;
    for (unsigned b = out; b != 0; b &= b - 1) {
      const unsigned l = static_cast<unsigned>(__builtin_ctz(b));
      double* xi = reinterpret_cast<double*>(&a.history[j + l]);
      xi[0] = xi[1] = xi[2] = 0.0;  // the spring deleted (the law's first return)
      if constexpr (O == Output::Sums) {
        if (a.first_pair != nullptr &&
            (a.first_pair[ix.a[l]] < a.owned_from || a.first_pair[ix.b[l]] < a.owned_from))
          a.deferred[j + l].interacting = false;  // what the ordered scatter's deferral reads
      }
    }
    for (unsigned b = ~out & lanes; b != 0; b &= b - 1) live[m++] = j + static_cast<unsigned>(__builtin_ctz(b));
  }
  // Pass 2: the law on the live pairs, N at a time.
  double* hist = reinterpret_cast<double*>(a.history);
  for (std::size_t c = 0; c < m; c += N) {
    const int count = m - c < static_cast<std::size_t>(N) ? static_cast<int>(m - c) : N;
    std::uint32_t ks[N];
    for (int l = 0; l < N; ++l) ks[l] = live[c + static_cast<std::size_t>(l < count ? l : count - 1)];
    const LaneIndices<N> ix(a, ks);
    PairStateT<L> st{gather3<N>(&a.pos->x, ix.a),   gather3<N>(&a.vel->x, ix.a), gather3<N>(&a.omega->x, ix.a),
                     L::gather(a.radius, ix.a), gather3<N>(&a.pos->x, ix.b), gather3<N>(&a.vel->x, ix.b),
                     gather3<N>(&a.omega->x, ix.b), L::gather(a.radius, ix.b)};
    if (ix.any_seam()) LaneImage<N>(a.images, ix).state(st.xb, st.vb, st.wb);  // b's image in a's frame
    Vec3L<N> xi = gather3<N, 4>(hist, ix.k);
    LaneMask<N> bridge = ix.bridges();
    PairResultT<L> r;
    law.evaluate(st, xi, bridge, dt, r);
    const unsigned br = bits(bridge), touching = bits(r.touching), interacting = bits(r.interacting);
    for (int l = 0; l < count; ++l) {
      const std::uint32_t k = live[c + static_cast<std::size_t>(l)];
      double* h = hist + 4 * static_cast<std::size_t>(k);
      h[0] = xi.x[l];
      h[1] = xi.y[l];
      h[2] = xi.z[l];
      a.history[k].bridge = static_cast<std::uint8_t>((br >> l) & 1u);
      if constexpr (O == Output::Sums) {
        const bool on = ((interacting >> l) & 1u) != 0;
        bool own_a = true, own_b = true;
        if (a.first_pair != nullptr) {  // a range of the ordered scatter: defer the others' shares
          own_a = a.first_pair[ix.a[l]] >= a.owned_from;
          own_b = a.first_pair[ix.b[l]] >= a.owned_from;
          if (!own_a || !own_b) {
            PairResult& d = a.deferred[k];
            d.interacting = on;
            d.force = {r.force.x[l], r.force.y[l], r.force.z[l]};
            d.torque_a = {r.torque_a.x[l], r.torque_a.y[l], r.torque_a.z[l]};
            d.torque_b = {r.torque_b.x[l], r.torque_b.y[l], r.torque_b.z[l]};
          }
        }
        if (!on) continue;
        // Engine::add_a, then add_b with the boundary's to_b: the same operations in the same
        // order (a pair of a particle with its own image adds both shares to it, a's first)
        const Vec3 fo{r.force.x[l], r.force.y[l], r.force.z[l]};
        const Vec3 ta{r.torque_a.x[l], r.torque_a.y[l], r.torque_a.z[l]};
        Vec3 fb = fo, tb{r.torque_b.x[l], r.torque_b.y[l], r.torque_b.z[l]};
        if (ix.image[l] != 0 && a.images.rotation != nullptr) {  // the wedge's seam: rotation(-s)
          const RotZ& back = a.images.rotation[-ix.image[l]];
          fb = back(fb);
          tb = back(tb);
        }  // (the box's to_b is the identity)
        if (own_a) {
          a.force[ix.a[l]] += fo;
          a.torque[ix.a[l]] += ta;
        }
        if (own_b) {
          a.force[ix.b[l]] -= fb;
          a.torque[ix.b[l]] += tb;
        }
        continue;
      }
      PairResult& o = res[c + static_cast<std::size_t>(l)];
      double* f = reinterpret_cast<double*>(&o.force);  // force, torque_a, torque_b, contact_point
      const Vec3L<N>* v[4] = {&r.force, &r.torque_a, &r.torque_b, &r.contact_point};
      for (int q = 0; q < 4; ++q) {
        f[3 * q] = v[q]->x[l];
        f[3 * q + 1] = v[q]->y[l];
        f[3 * q + 2] = v[q]->z[l];
      }
      o.delta = r.delta[l];
      o.f_normal = r.f_normal[l];
      o.f_adhesive = r.f_adhesive[l];
      o.touching = ((touching >> l) & 1u) != 0;
      o.interacting = ((interacting >> l) & 1u) != 0;
    }
  }
  return m;
}

}  // namespace ws::dem::simd

/// Instantiates the kernel for lane count N, one contact law (a Contact<Adhesion>) and output O.
#define WS_DEM_LANE_KERNEL_O(LAW, N, O)                                                                           \
  template std::size_t ws::dem::simd::evaluate_block<LAW, N, ws::dem::simd::Output::O>(                        \
      const LAW&, const ws::dem::simd::PairArrays&, double, std::uint32_t, std::uint32_t, std::uint32_t*,       \
      ws::dem::PairResult*)
/// Instantiates the kernel for lane count N and one contact law, for both outputs.
#define WS_DEM_LANE_KERNEL(LAW, N)    \
  WS_DEM_LANE_KERNEL_O(LAW, N, Full); \
  WS_DEM_LANE_KERNEL_O(LAW, N, Sums)

/// Instantiates the kernel for lane count N and the three contact laws.
#define WS_DEM_LANE_KERNELS(N)                 \
  WS_DEM_LANE_KERNEL(ws::dem::DryContact, N);    \
  WS_DEM_LANE_KERNEL(ws::dem::LiquidContact, N); \
  WS_DEM_LANE_KERNEL(ws::dem::LinearContact, N)

// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// Coarse-graining kernels in the (r, z) plane (docs/physics.md §6), as pure value types so a
// unit test can call the formulas directly.
//
// The toroidal average (§6, "averaged over phi") uses an axisymmetric 2-D kernel
// W(dr, dz) normalised in the plane, ∫∫ W dr dz = 1; a particle of mass m at (r_k, z_k)
// then contributes m W(r - r_k, z - z_k) / (Phi r) to the density, so that
// ∫∫ rho Phi r dr dz = m (docs/coarse-graining.md §2). The division by Phi r happens
// where the fields are finished, not here.
#include <cmath>
#include <numbers>

namespace ws::dem::cg {

/// One kernel evaluation: value W [1/m^2] and the gradient with respect to the field
/// point, ∂W/∂r = grad_factor * dr, ∂W/∂z = grad_factor * dz [1/m^4 * m].
struct KernelValue {
  double w = 0;
  double grad_factor = 0;
};

/// Gaussian of standard deviation w in each of r and z, cut at s = sqrt(dr^2 + dz^2) = 3w,
/// with a correction quadratic in s^2 so that both the value and the slope vanish at the cut:
/// W = N (g(s) - e (1 + (c^2 - s^2) / 2w^2)), g = exp(-s^2 / 2w^2), e = g(c) = exp(-9/2),
/// N = 1 / (2 pi w^2 (1 - 15.625 e)) (the integral over the disc).
/// A plain truncation jumps by 1.1 % of the peak at the cut, and a C0 shift still leaves a
/// jump in the gradient: then the analytic-gradient strain rate on a layered packing is off
/// by ~1 % (measured), and nodes entering and leaving the support add noise. This C1 form
/// is within 6 % of the normalised Gaussian at the centre and the same beyond s = w.
/// (§6; Weinhart et al., Granular Matter 14 (2012) 289, eq. 4, for the Gaussian.)
struct GaussianKernel {
  static constexpr double kCutoffWidths = 3.0;
  static constexpr bool kSeparable = true;  // the exp part is norm * g(dr) g(dz)
  double width = 0, cutoff = 0, cutoff2 = 0, inv_2w2 = 0, shift = 0, norm = 0;

  explicit GaussianKernel(double w)
      : width(w),
        cutoff(kCutoffWidths * w),
        cutoff2(cutoff * cutoff),
        inv_2w2(1.0 / (2.0 * w * w)),
        shift(std::exp(-0.5 * kCutoffWidths * kCutoffWidths)),
        // ∫ over the disc: 2 pi w^2 [(1 - e) - e c^2/2w^2 - e c^4/8w^4] with c = 3w.
        norm(1.0 / (2.0 * std::numbers::pi * w * w *
                    (1.0 - shift * (1.0 + 0.5 * kCutoffWidths * kCutoffWidths +
                                    0.125 * kCutoffWidths * kCutoffWidths * kCutoffWidths * kCutoffWidths)))) {}

  /// 1-D factor g(d) = exp(-d^2 / 2w^2) of the separable exp part.
  double factor(double d) const { return std::exp(-d * d * inv_2w2); }
  /// W and grad factor from the exp part ng = norm * g(s) and s^2.
  KernelValue finish(double ng, double s2) const {
    const double ne = norm * shift;
    return {ng - ne * (1.0 + (cutoff2 - s2) * inv_2w2), -2.0 * inv_2w2 * (ng - ne)};
  }
  KernelValue eval(double dr, double dz) const {
    const double s2 = dr * dr + dz * dz;
    if (s2 >= cutoff2) return {};
    return finish(norm * std::exp(-s2 * inv_2w2), s2);
  }
};

/// Lucy polynomial with cut-off c = 3w (the same support as the Gaussian; its profile
/// at s = w is within 3 % of the Gaussian's):
/// W = 5 / (pi c^2) (1 + 3q)(1 - q)^3, q = s / c < 1 (normalised in 2-D: ∫ = pi c^2 / 5).
/// It is C^2 at the cut-off. (Lucy, Astron. J. 82 (1977) 1013; §6.)
struct LucyKernel {
  static constexpr double kCutoffWidths = 3.0;
  static constexpr bool kSeparable = false;
  double width = 0, cutoff = 0, cutoff2 = 0, inv_c = 0, norm = 0;

  explicit LucyKernel(double w)
      : width(w),
        cutoff(kCutoffWidths * w),
        cutoff2(cutoff * cutoff),
        inv_c(1.0 / cutoff),
        norm(5.0 / (std::numbers::pi * cutoff * cutoff)) {}

  double factor(double) const { return 1.0; }  // not separable; unused
  KernelValue finish(double, double) const { return {}; }  // unused
  KernelValue eval(double dr, double dz) const {
    const double s2 = dr * dr + dz * dz;
    if (s2 >= cutoff2) return {};
    const double q = std::sqrt(s2) * inv_c;
    const double omq = 1.0 - q;
    // dW/ds = norm * (-12 q (1-q)^2) / c, so dW/d(dr) = dW/ds * dr / s = -12 norm (1-q)^2 / c^2 * dr.
    return {norm * (1.0 + 3.0 * q) * omq * omq * omq, -12.0 * norm * omq * omq * inv_c * inv_c};
  }
};

}  // namespace ws::dem::cg

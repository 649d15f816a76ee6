#pragma once
// Coarse-graining kernels in the (r, z) plane (SPEC §6), as pure value types so a
// unit test can call the formulas directly (STYLE.md point 2).
//
// The toroidal average (SPEC §6, "averaged over phi") uses an axisymmetric 2-D kernel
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

/// Gaussian of standard deviation w in each of r and z, cut at s = sqrt(dr^2 + dz^2) = 3w and
/// shifted down by its value there so that it is continuous at the cut (a plain truncation
/// jumps by 1.1 % of the peak: nodes entering and leaving the support add noise, and a
/// grid sum of the fields converges only like the node spacing):
/// W = N (exp(-s^2 / 2w^2) - exp(-9/2)), N = 1 / (2 pi w^2 (1 - 11/2 exp(-9/2))) over the disc.
/// (SPEC §6; Weinhart et al., Granular Matter 14 (2012) 289, eq. 4, for the Gaussian.)
struct GaussianKernel {
  static constexpr double kCutoffWidths = 3.0;
  static constexpr bool kSeparable = true;  // W = norm * (g(dr) g(dz) - shift) inside the disc
  double width = 0, cutoff = 0, cutoff2 = 0, inv_2w2 = 0, shift = 0, norm = 0;

  explicit GaussianKernel(double w)
      : width(w),
        cutoff(kCutoffWidths * w),
        cutoff2(cutoff * cutoff),
        inv_2w2(1.0 / (2.0 * w * w)),
        shift(std::exp(-0.5 * kCutoffWidths * kCutoffWidths)),
        norm(1.0 / (2.0 * std::numbers::pi * w * w * (1.0 - (1.0 + 0.5 * kCutoffWidths * kCutoffWidths) * shift))) {}

  /// 1-D factor g(d) = exp(-d^2 / 2w^2) of the separable form.
  double factor(double d) const { return std::exp(-d * d * inv_2w2); }
  KernelValue eval(double dr, double dz) const {
    const double s2 = dr * dr + dz * dz;
    if (s2 >= cutoff2) return {};
    const double g = norm * std::exp(-s2 * inv_2w2);
    return {g - norm * shift, -2.0 * inv_2w2 * g};
  }
};

/// Lucy polynomial with cut-off c = 3w (the same support as the Gaussian; its profile
/// at s = w is within 3 % of the Gaussian's):
/// W = 5 / (pi c^2) (1 + 3q)(1 - q)^3, q = s / c < 1 (normalised in 2-D: ∫ = pi c^2 / 5).
/// It is C^2 at the cut-off. (Lucy, Astron. J. 82 (1977) 1013; SPEC §6.)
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

// Several periodic images (SPEC §4.1): wedges narrower than the interaction reach near the
// axis. The rotation table and the image count.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "dem/periodicity.hpp"

using namespace ws::dem;

namespace {
constexpr double kPi = std::numbers::pi;
constexpr double kDeg = kPi / 180.0;
}  // namespace

TEST(PeriodicImages, RotationTableAndImagesNeeded) {
  const double phi = 10 * kDeg;
  const Periodicity per(phi);
  // The table: rotation(s) turns by s Phi; +-1 exactly as the one-image code computed them.
  EXPECT_EQ(per.rotation(1).c, RotZ::angle(phi).c);
  EXPECT_EQ(per.rotation(1).s, RotZ::angle(phi).s);
  EXPECT_EQ(per.rotation(-1).s, -RotZ::angle(phi).s);
  EXPECT_EQ(per.rotation(0).c, 1.0);
  EXPECT_EQ(per.rotation(0).s, 0.0);
  for (int s = -Periodicity::kMaxImage; s <= Periodicity::kMaxImage; ++s) {
    const Vec3 x = per.rotation(s)(Vec3{1, 0, 0.5});
    EXPECT_NEAR(std::remainder(std::atan2(x.y, x.x) - s * phi, 2 * kPi), 0.0, 1e-13) << s;
    EXPECT_EQ(x.z, 0.5);
  }
  // The validity limit m Phi < pi: 17 images for 10 deg, 5 for 30 deg (6 x 30 = 180 is out),
  // 1 for 120 deg, none for 180 deg and for the full ring.
  EXPECT_EQ(per.max_images(), 17);
  EXPECT_EQ(Periodicity(30 * kDeg).max_images(), 5);
  EXPECT_EQ(Periodicity(120 * kDeg).max_images(), 1);
  EXPECT_EQ(Periodicity(180 * kDeg).max_images(), 0);
  EXPECT_EQ(Periodicity(2 * kPi).max_images(), 0);
  EXPECT_FALSE(Periodicity(2 * kPi).periodic());
  // Image s is needed while 2 r_min sin((s-1) Phi/2) < cut: with r_min = 10 mm the gaps are
  // 0, 1.743, 3.473, 5.176 mm for s = 1..4.
  const double r = 0.01, gap3 = 2 * r * std::sin(phi), gap4 = 2 * r * std::sin(1.5 * phi);
  EXPECT_EQ(per.images_needed(r, 1e-6), 1);
  EXPECT_EQ(per.images_needed(r, 4e-3), 3);
  EXPECT_EQ(per.images_needed(r, gap3 * (1 - 1e-9)), 2);
  EXPECT_EQ(per.images_needed(r, gap3 * (1 + 1e-9)), 3);
  EXPECT_EQ(per.images_needed(r, gap4 * (1 + 1e-9)), 4);
  // On the axis, or with a cut wider than the ring's diameter there: beyond the limit.
  EXPECT_GT(per.images_needed(0.0, 1e-3), per.max_images());
  EXPECT_GT(per.images_needed(1e-3, 2.5e-3), per.max_images());
  EXPECT_EQ(Periodicity(2 * kPi).images_needed(0.0, 1.0), 0);
  EXPECT_GT(Periodicity(180 * kDeg).images_needed(1.0, 1e-3), 0) << "180 deg: images +1 and -1 coincide";
}

// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// A contact law added from ARCHITECTURE.md's "How to add a contact law" alone, outside the
// library (test_new_law.cpp): step 1's value type with what the list names and nothing more,
// step 2's Contact and its lane kernels (new_law_kernel_*.cpp, as dem/contact/kernel_*.cpp).
#include "dem/contact/pair.hpp"

namespace ws::dem::test {

/// A constant pull f0 while the spheres touch, none apart (range 0: the bridge forms on touch
/// and ruptures at once on separation), i.e. the linear law E6 with k_c = inf written anew.
struct ConstantPull {
  static constexpr bool kActive = true;
  double f0 = 1e-4;  ///< [N]

  template <class T>
  T range(const T&) const {
    return T(0.0);
  }
  double contact_force(double) const { return f0; }
  template <class T, class M>
  WS_HOT_INLINE T force(const T& delta, const T& r, M& bridge) const {
    const M on = law::update_bridge(delta, range(r), bridge);
    return select(on, T(f0), T(0.0));
  }
};

using PullContact = Contact<ConstantPull>;

}  // namespace ws::dem::test

// SPDX-License-Identifier: GPL-3.0-or-later
#include "dem/particles.hpp"

#include <numbers>

namespace ws::dem {

std::size_t Particles::add(const Vec3& x, double r, double rho, Kind k, std::uint8_t g) {
  const double m = rho * 4.0 / 3.0 * std::numbers::pi * r * r * r;
  const double I = 0.4 * m * r * r;  // solid sphere
  pos.push_back(x);
  ref_pos.push_back(x);
  vel.push_back({});
  omega.push_back({});
  force.push_back({});
  torque.push_back({});
  radius.push_back(r);
  mass.push_back(m);
  inv_mass.push_back(k == Kind::Free ? 1.0 / m : 0.0);
  inertia.push_back(I);
  inv_inertia.push_back(k == Kind::Free ? 1.0 / I : 0.0);
  kind.push_back(k);
  group.push_back(g);
  id.push_back(static_cast<std::uint32_t>(id.size()));
  return pos.size() - 1;
}

void Particles::reserve(std::size_t n) {
  pos.reserve(n); ref_pos.reserve(n); vel.reserve(n); omega.reserve(n); force.reserve(n); torque.reserve(n);
  radius.reserve(n); mass.reserve(n); inv_mass.reserve(n); inertia.reserve(n); inv_inertia.reserve(n);
  kind.reserve(n); group.reserve(n); id.reserve(n);
}

namespace {
template <class T>
void apply(std::vector<T>& v, const std::vector<std::uint32_t>& order, std::vector<T>& scratch) {
  scratch.resize(order.size());
  for (std::size_t k = 0; k < order.size(); ++k) scratch[k] = v[order[k]];
  v.swap(scratch);
}
template <class T>
void keep(std::vector<T>& v, const std::vector<bool>& drop) {
  std::size_t w = 0;
  for (std::size_t i = 0; i < v.size(); ++i)
    if (!drop[i]) v[w++] = v[i];
  v.resize(w);
}
}  // namespace

void Particles::permute(const std::vector<std::uint32_t>& order) {
  thread_local std::vector<Vec3> sv;
  thread_local std::vector<double> sd;
  thread_local std::vector<Kind> sk;
  thread_local std::vector<std::uint8_t> sg;
  thread_local std::vector<std::uint32_t> si;
  for (auto* v : {&pos, &vel, &omega, &force, &torque, &ref_pos}) apply(*v, order, sv);
  for (auto* v : {&radius, &mass, &inv_mass, &inertia, &inv_inertia}) apply(*v, order, sd);
  apply(kind, order, sk);
  apply(group, order, sg);
  apply(id, order, si);
}

void Particles::remove_if(const std::vector<bool>& drop) {
  for (auto* v : {&pos, &vel, &omega, &force, &torque, &ref_pos}) keep(*v, drop);
  for (auto* v : {&radius, &mass, &inv_mass, &inertia, &inv_inertia}) keep(*v, drop);
  keep(kind, drop);
  keep(group, drop);
  keep(id, drop);
}

}  // namespace ws::dem

#include "vibrheo/dem/particles.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace vibrheo::dem {

double PeriodicBox::fold_x(double px) const {
  const double f = px - Lx * std::floor(px / Lx);
  return f >= Lx ? f - Lx : f;
}

double PeriodicBox::fold_y(double py) const {
  const double f = py - Ly * std::floor(py / Ly);
  return f >= Ly ? f - Ly : f;
}

std::size_t ParticleSystem::add(double px, double py, double pz, double r, double m, std::int32_t body_index) {
  if (body_index < 0 && n_free != x.size())
    throw std::logic_error("ParticleSystem::add: free particles must be added before wall particles");
  x.push_back(px);
  y.push_back(py);
  z.push_back(pz);
  for (auto* v : {&vx, &vy, &vz, &fx, &fy, &fz}) v->push_back(0.0);
  if (has_rotation())
    for (auto* v : {&wx, &wy, &wz, &tx, &ty, &tz}) v->push_back(0.0);
  radius.push_back(r);
  mass.push_back(m);
  contact_inv_mass.push_back(body_index < 0 ? 1.0 / m : 0.0);
  body.push_back(body_index);
  id.push_back(static_cast<std::uint32_t>(x.size() - 1));
  if (body_index < 0) n_free = x.size();
  return x.size() - 1;
}

void ParticleSystem::permute_free(const std::vector<std::uint32_t>& order) {
  if (order.size() != n_free) throw std::logic_error("ParticleSystem::permute_free: order must cover the free particles");
  std::vector<double> tmp(n_free);
  for (auto* v : {&x, &y, &z, &vx, &vy, &vz, &fx, &fy, &fz, &wx, &wy, &wz, &tx, &ty, &tz, &radius, &mass,
                  &contact_inv_mass}) {
    if (v->empty()) continue;
    for (std::size_t k = 0; k < n_free; ++k) tmp[k] = (*v)[order[k]];
    std::copy(tmp.begin(), tmp.end(), v->begin());
  }
  std::vector<std::uint32_t> ids(n_free);
  for (std::size_t k = 0; k < n_free; ++k) ids[k] = id[order[k]];
  std::copy(ids.begin(), ids.end(), id.begin());
  // body[] of free particles is -1 throughout: nothing to move.
}

void ParticleSystem::enable_rotation() {
  for (auto* v : {&wx, &wy, &wz, &tx, &ty, &tz}) v->assign(size(), 0.0);
}

}  // namespace vibrheo::dem

#include "segdem/particles.hpp"

#include <algorithm>

namespace segdem {

void Particles::push_back(ParticleId pid, SpeciesIndex sp, double r, double m, const Vec3& pos,
                          const Vec3& vel, const Vec3& w) {
  id.push_back(pid);
  species.push_back(sp);
  radius.push_back(r);
  mass.push_back(m);
  inertia.push_back(0.4 * m * r * r);
  x.push_back(pos);
  v.push_back(vel);
  omega.push_back(w);
  f.push_back(Vec3::Zero());
  torque.push_back(Vec3::Zero());
  x_rebuild.push_back(pos);
  contacts.push_back(0);
}

void Particles::resize(std::size_t n) {
  id.resize(n);
  species.resize(n);
  radius.resize(n);
  mass.resize(n);
  inertia.resize(n);
  x.resize(n);
  v.resize(n);
  omega.resize(n);
  f.resize(n, Vec3::Zero());
  torque.resize(n, Vec3::Zero());
  x_rebuild.resize(n);
  contacts.resize(n, 0);
  if (n_owned > n) n_owned = n;
}

namespace {
template <class T>
void permute_array(std::vector<T>& a, const std::vector<std::size_t>& order) {
  std::vector<T> out(order.size());
  for (std::size_t k = 0; k < order.size(); ++k) out[k] = a[order[k]];
  std::copy(out.begin(), out.end(), a.begin());
}
} // namespace

void Particles::permute(const std::vector<std::size_t>& order) {
  permute_array(id, order);
  permute_array(species, order);
  permute_array(radius, order);
  permute_array(mass, order);
  permute_array(inertia, order);
  permute_array(x, order);
  permute_array(v, order);
  permute_array(omega, order);
  permute_array(f, order);
  permute_array(torque, order);
  permute_array(x_rebuild, order);
  permute_array(contacts, order);
}

namespace {
template <class T>
void rotate_tail(std::vector<T>& a, std::size_t from, std::size_t k) {
  std::rotate(a.begin() + static_cast<long>(from), a.end() - static_cast<long>(k), a.end());
}
} // namespace

void Particles::own_last(std::size_t k) {
  rotate_tail(id, n_owned, k);
  rotate_tail(species, n_owned, k);
  rotate_tail(radius, n_owned, k);
  rotate_tail(mass, n_owned, k);
  rotate_tail(inertia, n_owned, k);
  rotate_tail(x, n_owned, k);
  rotate_tail(v, n_owned, k);
  rotate_tail(omega, n_owned, k);
  rotate_tail(f, n_owned, k);
  rotate_tail(torque, n_owned, k);
  rotate_tail(x_rebuild, n_owned, k);
  rotate_tail(contacts, n_owned, k);
  n_owned += k;
}

void Particles::move_slot(std::size_t from, std::size_t to) {
  id[to] = id[from];
  species[to] = species[from];
  radius[to] = radius[from];
  mass[to] = mass[from];
  inertia[to] = inertia[from];
  x[to] = x[from];
  v[to] = v[from];
  omega[to] = omega[from];
  f[to] = f[from];
  torque[to] = torque[from];
  x_rebuild[to] = x_rebuild[from];
  contacts[to] = contacts[from];
}

} // namespace segdem

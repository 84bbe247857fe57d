#include "segdem/particles.hpp"

#include "segdem/particle_fields.hpp"

#include <algorithm>

namespace segdem {

void Particles::push_back(ParticleId pid, SpeciesIndex sp, double r, double m, const Vec3& pos,
                          const Vec3& vel, const Vec3& w) {
  const std::size_t k = size();
  resize(k + 1); // every field blank (zero), then the given ones
  id[k] = pid;
  species[k] = sp;
  radius[k] = r;
  mass[k] = m;
  inertia[k] = 0.4 * m * r * r;
  x[k] = pos;
  v[k] = vel;
  omega[k] = w;
  x_rebuild[k] = pos;
}

void Particles::resize(std::size_t n) {
  for_each_field([&](const auto& e) { (this->*(e.member)).resize(n, e.blank()); });
  if (n_owned > n) n_owned = n;
}

void Particles::permute(const std::vector<std::size_t>& order) {
  for_each_field(*this, [&](const FieldInfo&, auto& a) {
    std::remove_cvref_t<decltype(a)> out(order.size());
    for (std::size_t k = 0; k < order.size(); ++k) out[k] = a[order[k]];
    std::copy(out.begin(), out.end(), a.begin());
  });
}

void Particles::own_last(std::size_t k) {
  for_each_field(*this, [&](const FieldInfo&, auto& a) {
    std::rotate(a.begin() + static_cast<long>(n_owned), a.end() - static_cast<long>(k), a.end());
  });
  n_owned += k;
}

void Particles::move_slot(std::size_t from, std::size_t to) {
  for_each_field(*this, [&](const FieldInfo&, auto& a) { a[to] = a[from]; });
}

std::size_t Particles::bytes() const {
  std::size_t b = 0;
  for_each_field(*this, [&](const FieldInfo&, const auto& a) { b += a.capacity() * sizeof(a[0]); });
  return b;
}

} // namespace segdem

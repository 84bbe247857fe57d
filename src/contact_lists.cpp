#include "segdem/contact_lists.hpp"

namespace segdem {

void PairList::clear() {
  resize(0);
}

void PairList::resize(std::size_t n) {
  a.resize(n);
  b.resize(n);
  type.resize(n);
  history.assign(n * static_cast<std::size_t>(history_stride), 0.0);
  touching.assign(n, 0);
  force_a.assign(n, Vec3::Zero());
  torque_a.assign(n, Vec3::Zero());
  torque_b.assign(n, Vec3::Zero());
}

} // namespace segdem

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
  slot.assign(n, kNoHistory);
  force_a.clear();
  torque_a.clear();
  torque_b.clear();
}

} // namespace segdem

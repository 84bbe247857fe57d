#include "segdem/handover.hpp"

#include <algorithm>
#include <stdexcept>

namespace segdem {

bool SlotOrder::identity() const {
  if (old_of_new.size() != old_size || n_owned != old_n_owned) return false;
  for (std::size_t k = 0; k < old_of_new.size(); ++k)
    if (old_of_new[k] != k) return false;
  return true;
}

SlotOrder handover_order(const Particles& p, const std::vector<std::int32_t>& leaving,
                         const std::vector<std::int32_t>& arriving,
                         const std::vector<std::int32_t>& removed) {
  std::vector<std::uint8_t> moves(p.size(), 0);
  for (std::int32_t s : removed) moves[static_cast<std::size_t>(s)] = 1;
  for (std::int32_t s : leaving) moves[static_cast<std::size_t>(s)] = 1;
  for (std::int32_t s : arriving) moves[static_cast<std::size_t>(s)] = 1;
  const auto by_id = [&](std::vector<std::int32_t> slots) {
    std::sort(slots.begin(), slots.end(), [&](std::int32_t a, std::int32_t b) {
      return p.id[static_cast<std::size_t>(a)] < p.id[static_cast<std::size_t>(b)];
    });
    return slots;
  };
  SlotOrder o;
  o.old_size = p.size();
  o.old_n_owned = p.n_owned;
  o.old_of_new.reserve(p.size());
  for (std::size_t s = 0; s < p.n_owned; ++s)
    if (!moves[s]) o.old_of_new.push_back(s);
  for (std::int32_t s : by_id(arriving)) o.old_of_new.push_back(static_cast<std::size_t>(s));
  o.n_owned = o.old_of_new.size();
  for (std::size_t s = p.n_owned; s < p.size(); ++s)
    if (!moves[s]) o.old_of_new.push_back(s);
  for (std::int32_t s : by_id(leaving)) o.old_of_new.push_back(static_cast<std::size_t>(s));
  o.new_of_old.assign(p.size(), -1);
  for (std::size_t k = 0; k < o.old_of_new.size(); ++k)
    o.new_of_old[o.old_of_new[k]] = static_cast<std::int32_t>(k);
  return o;
}

void reorder_particles(const SlotOrder& order, Particles& p) {
  p.permute(order.old_of_new);
  p.resize(order.old_of_new.size());
  p.n_owned = order.n_owned;
}

void renumber_pairs(const SlotOrder& order, PairList& pairs) {
  for (std::size_t k = 0; k < pairs.size(); ++k) {
    pairs.a[k] = order.new_of_old[static_cast<std::size_t>(pairs.a[k])];
    pairs.b[k] = order.new_of_old[static_cast<std::size_t>(pairs.b[k])];
    if (pairs.a[k] < 0 || pairs.b[k] < 0)
      throw std::logic_error("handover: a removed copy still has candidates");
  }
}

void reorder_gather_rows(const SlotOrder& order, GatherList& gather) {
  const std::size_t n_old = gather.offset.size() - 1;
  for (std::size_t s = 0; s < n_old; ++s) {
    const bool leaves = static_cast<std::size_t>(order.new_of_old[s]) >= order.n_owned;
    if (leaves && gather.offset[s + 1] != gather.offset[s])
      throw std::logic_error("handover: a particle that leaves still has gather entries");
  }
  // The kept rows keep their order, so the entries stay where they are.
  std::vector<std::int32_t> offset(order.n_owned + 1, 0);
  for (std::size_t k = 0; k < order.n_owned; ++k) {
    const std::size_t s = order.old_of_new[k];
    const std::int32_t len = s < n_old ? gather.offset[s + 1] - gather.offset[s] : 0;
    offset[k + 1] = offset[k] + len;
  }
  gather.offset = std::move(offset);
}

std::vector<std::int32_t> reorder_wall_rows(const SlotOrder& order, WallList& walls) {
  const std::size_t n_old = walls.offset.size() - 1;
  WallList out;
  for (auto* v : {&out.particle, &out.wall, &out.element}) v->reserve(walls.size() + 8);
  out.offset.assign(order.n_owned + 1, 0);
  std::vector<std::int32_t> old_of_new;
  old_of_new.reserve(walls.size());
  for (std::size_t k = 0; k < order.n_owned; ++k) {
    const std::size_t s = order.old_of_new[k];
    if (s < n_old)
      for (std::int32_t q = walls.offset[s]; q < walls.offset[s + 1]; ++q) {
        const auto u = static_cast<std::size_t>(q);
        out.particle.push_back(static_cast<std::int32_t>(k));
        out.wall.push_back(walls.wall[u]);
        out.element.push_back(walls.element[u]);
        old_of_new.push_back(q);
      }
    out.offset[k + 1] = static_cast<std::int32_t>(out.size());
  }
  out.slot.assign(out.size(), -1);
  walls = std::move(out);
  return old_of_new;
}

} // namespace segdem

#include "segdem/relist.hpp"

#include "segdem/neighbor.hpp"

namespace segdem {

std::vector<std::int32_t> kept_pairs(const std::vector<std::uint8_t>& is_mover,
                                     const PairList& pairs) {
  std::vector<std::int32_t> new_of_old(pairs.size(), -1);
  std::int32_t n = 0;
  for (std::size_t k = 0; k < pairs.size(); ++k)
    if (!is_mover[static_cast<std::size_t>(pairs.a[k])] &&
        !is_mover[static_cast<std::size_t>(pairs.b[k])])
      new_of_old[k] = n++;
  return new_of_old;
}

void drop_pairs(const std::vector<std::int32_t>& new_of_old, PairList& pairs) {
  std::size_t n = 0, sorted = 0;
  for (std::size_t k = 0; k < pairs.size(); ++k) {
    if (new_of_old[k] < 0) continue;
    pairs.a[n] = pairs.a[k];
    pairs.b[n] = pairs.b[k];
    pairs.type[n] = pairs.type[k];
    if (k < pairs.by_lower_slot) ++sorted;
    ++n;
  }
  pairs.a.resize(n);
  pairs.b.resize(n);
  pairs.type.resize(n);
  pairs.by_lower_slot = sorted;
}

void remap_gather_list(const std::vector<std::int32_t>& new_of_old, GatherList& gather) {
  std::int32_t n = 0;
  std::int32_t from = gather.offset.empty() ? 0 : gather.offset[0];
  for (std::size_t i = 0; i + 1 < gather.offset.size(); ++i) {
    const std::int32_t to = gather.offset[i + 1];
    for (std::int32_t s = from; s < to; ++s) {
      const std::int32_t e = gather.entry[static_cast<std::size_t>(s)];
      const std::int32_t k = new_of_old[static_cast<std::size_t>(GatherList::candidate_of(e))];
      if (k < 0) continue;
      gather.entry[static_cast<std::size_t>(n++)] = 2 * k + (e & 1);
    }
    from = to;
    gather.offset[i + 1] = n;
  }
  gather.entry.resize(static_cast<std::size_t>(n));
}

void relist_walls(const Particles& p, const std::vector<WallSpec>& walls,
                  const std::vector<double>& allow, const std::vector<std::uint8_t>& is_mover,
                  WallList& list, std::vector<std::int32_t>& old_of_new) {
  WallList out; // about as long as the old list: room for it and an eighth more
  for (auto* v : {&out.particle, &out.wall, &out.element})
    v->reserve(list.size() + list.size() / 8 + 8);
  out.offset.assign(p.n_owned + 1, 0);
  old_of_new.clear();
  for (std::size_t i = 0; i < p.n_owned; ++i) {
    const std::int32_t lo = list.offset[i], hi = list.offset[i + 1];
    if (is_mover[i]) {
      const std::size_t first = out.size();
      append_wall_candidates(p, i, walls, 2 * allow[i], out);
      for (std::size_t k = first; k < out.size(); ++k) {
        std::int32_t old = -1;
        for (std::int32_t q = lo; q < hi; ++q)
          if (list.wall[static_cast<std::size_t>(q)] == out.wall[k] &&
              list.element[static_cast<std::size_t>(q)] == out.element[k])
            old = q;
        old_of_new.push_back(old);
      }
    } else {
      for (std::int32_t q = lo; q < hi; ++q) {
        const auto u = static_cast<std::size_t>(q);
        out.particle.push_back(list.particle[u]);
        out.wall.push_back(list.wall[u]);
        out.element.push_back(list.element[u]);
        old_of_new.push_back(q);
      }
    }
    out.offset[i + 1] = static_cast<std::int32_t>(out.size());
  }
  out.slot.assign(out.size(), -1);
  list = std::move(out);
}

} // namespace segdem

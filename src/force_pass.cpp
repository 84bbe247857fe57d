#include "segdem/force_pass.hpp"

namespace segdem {

void gather_forces(Particles& p, const PairList& pairs, const GatherList& gather,
                   const WallList& walls, const Vec3& gravity) {
  for (std::size_t i = 0; i < p.n_owned; ++i) {
    Vec3 f = Vec3::Zero(), t = Vec3::Zero();
    int n = 0;
    for (auto s = gather.offset[i]; s < gather.offset[i + 1]; ++s) {
      const std::int32_t e = gather.entry[s];
      const std::int32_t slot = pairs.slot[GatherList::pair_of(e)];
      if (slot < 0) continue;
      if (GatherList::is_a(e)) {
        f += pairs.force_a[slot];
        t += pairs.torque_a[slot];
      } else {
        f -= pairs.force_a[slot];
        t += pairs.torque_b[slot];
      }
      ++n;
    }
    for (auto k = walls.offset[i]; k < walls.offset[i + 1]; ++k) {
      if (!walls.touching[k]) continue;
      f += walls.force[k];
      t += walls.torque[k];
      ++n;
    }
    f += p.mass[i] * gravity;
    p.f[i] = f;
    p.torque[i] = t;
    p.contacts[i] = n;
  }
}

} // namespace segdem

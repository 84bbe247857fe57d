#include "segdem/force_pass.hpp"

#include "segdem/contact/law_registry.hpp"

namespace segdem {

// Branch-free: which side a particle is and whether the candidate touches vary from entry to
// entry without pattern. The side's sign is a multiplication by +-1 (exact, so f + (-1 * F) is
// bitwise f - F), a candidate that does not touch reads the zero record.
void gather_forces(Particles& p, const TouchingPairs& touch, const GatherList& gather,
                   const WallList& walls, const Vec3& gravity, std::size_t i0, std::size_t i1) {
  static constexpr double kSign[2] = {-1.0, 1.0}; // by side: b receives -F, a receives +F
  const PairResult* result = touch.result.data();
  for (std::size_t i = i0; i < i1; ++i) {
    Vec3 f = Vec3::Zero(), t = Vec3::Zero();
    int n = 0;
    for (auto s = gather.offset[i]; s < gather.offset[i + 1]; ++s) {
      const std::int32_t e = gather.entry[static_cast<std::size_t>(s)];
      const std::int32_t slot = touch.slot[static_cast<std::size_t>(GatherList::candidate_of(e))];
      const PairResult& r = result[slot]; // slot 0: the zero record
      const int side = e & 1;
      f += kSign[side] * r.force_a;
      t += r.torque[static_cast<std::size_t>(1 - side)];
      n += slot > 0 ? 1 : 0;
    }
    for (auto k = walls.offset[i]; k < walls.offset[i + 1]; ++k) {
      const std::int32_t c = walls.slot[static_cast<std::size_t>(k)];
      if (c < 0) continue;
      f += walls.force[static_cast<std::size_t>(c)];
      t += walls.torque[static_cast<std::size_t>(c)];
      ++n;
    }
    f += p.mass[i] * gravity;
    p.f[i] = f;
    p.torque[i] = t;
    p.contacts[i] = n;
  }
}

const char* pair_kernel_name(PairKernel k) {
  return k == PairKernel::Simd4 ? "simd4 (AVX2, 4 doubles)" : "scalar";
}

PairKernel choose_pair_kernel(bool prefer_simd, std::string& note) {
  note.clear();
  if (!prefer_simd) return PairKernel::Scalar;
#ifdef SEGDEM_HAVE_SIMD4
  __builtin_cpu_init();
  if (__builtin_cpu_supports("avx2")) return PairKernel::Simd4;
  note = "this CPU has no AVX2: the scalar pair pass runs instead (bitwise the same results)";
  return PairKernel::Scalar;
#else
  note = "this build has no SIMD pair pass (configured with -DSEGDEM_SIMD=OFF)";
  return PairKernel::Scalar;
#endif
}

void evaluate_pairs_scalar(const AnyContactLaw& law, PairPassData& d) {
  std::visit([&](const auto& l) { evaluate_touching_pairs<double>(l, d); }, law);
}

#ifndef SEGDEM_HAVE_SIMD4
void evaluate_pairs_simd4(const AnyContactLaw& law, PairPassData& d) {
  evaluate_pairs_scalar(law, d); // never chosen: choose_pair_kernel says Scalar
}
#endif

} // namespace segdem

// The 4-wide pair pass: pair_kernel.hpp instantiated with Pack4 for every law of the registry.
// This file alone is compiled with -mavx2 (CMakeLists.txt), and the binary only calls into it
// after checking that the CPU has AVX2 (choose_pair_kernel).
#include "segdem/contact/lanes_simd.hpp"
#include "segdem/force_pass.hpp"

namespace segdem {

// One visit per pass: the lambda makes every instantiation unique to this file.
void evaluate_pairs_simd4(const AnyContactLaw& law, PairPassData& d) {
  std::visit([&](const auto& l) { evaluate_touching_pairs<Pack4>(l, d); }, law);
}

} // namespace segdem

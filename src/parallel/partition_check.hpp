// Argument checks shared by the partition functions: each throws std::invalid_argument with a
// message naming the function, the argument and the offending value.
#pragma once

#include <cmath>
#include <cstddef>
#include <stdexcept>
#include <string>
#include <vector>

namespace segdem::detail {

inline void check_parts(int n_parts, const char* where) {
  if (n_parts < 1)
    throw std::invalid_argument(std::string(where) + ": n_parts = " + std::to_string(n_parts) +
                                ", expected >= 1");
}

inline void check_same_size(std::size_t a, std::size_t b, const char* a_name, const char* b_name) {
  if (a != b)
    throw std::invalid_argument(std::string(a_name) + " has " + std::to_string(a) +
                                " entries but " + b_name + " has " + std::to_string(b));
}

inline void check_map(const std::vector<int>& owner, int n_parts, const char* what) {
  for (std::size_t c = 0; c < owner.size(); ++c)
    if (owner[c] < 0 || owner[c] >= n_parts)
      throw std::invalid_argument(std::string(what) + "[" + std::to_string(c) +
                                  "] = " + std::to_string(owner[c]) + ", expected a part in [0, " +
                                  std::to_string(n_parts) + ")");
}

// The index of the first weight that is negative or not finite, or w.size() if none.
inline std::size_t first_bad_weight(const std::vector<double>& w) {
  for (std::size_t c = 0; c < w.size(); ++c)
    if (!std::isfinite(w[c]) || w[c] < 0) return c;
  return w.size();
}

inline void check_weights(const std::vector<double>& w, const char* what) {
  const std::size_t c = first_bad_weight(w);
  if (c < w.size())
    throw std::invalid_argument(std::string(what) + "[" + std::to_string(c) +
                                "] = " + std::to_string(w[c]) + ", expected a finite value >= 0");
}

} // namespace segdem::detail

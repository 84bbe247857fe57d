// Relabelling a new map to overlap the old one (ecosystem.md 4.4): an exact assignment problem.
#include "partition_check.hpp"
#include "segdem/parallel/partition.hpp"

#include <algorithm>
#include <limits>

namespace segdem {

namespace {

// Minimum-cost perfect assignment of rows to columns of a square cost matrix (row-major, n x n):
// the Hungarian algorithm with row/column potentials and shortest augmenting paths, O(n^3).
// Returns col_of_row. Scans go in ascending index order, so equal-cost choices always resolve
// the same way.
std::vector<int> min_cost_assignment(const std::vector<double>& cost, int n) {
  const double inf = std::numeric_limits<double>::infinity();
  const auto un = static_cast<std::size_t>(n);
  auto a = [&](std::size_t row1, std::size_t col1) { return cost[(row1 - 1) * un + (col1 - 1)]; };
  // 1-based; column 0 is the virtual start of each augmenting path.
  std::vector<double> u(un + 1, 0.0), v(un + 1, 0.0);
  std::vector<std::size_t> row_of_col(un + 1, 0), way(un + 1, 0);
  // Warm start: u = row minima keeps the potentials feasible, and each row takes its cheapest
  // column if still free (a tight edge). Relabelling maps are mostly near-matchings, so few rows
  // are left to augment; the result is the same optimum, only found faster.
  std::vector<char> row_done(un + 1, 0);
  for (std::size_t i = 1; i <= un; ++i) {
    std::size_t best = 1;
    for (std::size_t j = 2; j <= un; ++j)
      if (a(i, j) < a(i, best)) best = j;
    u[i] = a(i, best);
    if (row_of_col[best] == 0) {
      row_of_col[best] = i;
      row_done[i] = 1;
    }
  }
  std::vector<double> minv(un + 1);
  std::vector<char> used(un + 1);
  for (std::size_t row = 1; row <= un; ++row) {
    if (row_done[row]) continue;
    row_of_col[0] = row;
    std::size_t j0 = 0;
    std::fill(minv.begin(), minv.end(), inf);
    std::fill(used.begin(), used.end(), 0);
    do { // grow the alternating tree until it reaches a free column
      used[j0] = 1;
      const std::size_t i0 = row_of_col[j0];
      double delta = inf;
      std::size_t j1 = 0;
      for (std::size_t j = 1; j <= un; ++j) {
        if (used[j]) continue;
        const double reduced = a(i0, j) - u[i0] - v[j];
        if (reduced < minv[j]) {
          minv[j] = reduced;
          way[j] = j0;
        }
        if (minv[j] < delta) {
          delta = minv[j];
          j1 = j;
        }
      }
      for (std::size_t j = 0; j <= un; ++j) {
        if (used[j]) {
          u[row_of_col[j]] += delta;
          v[j] -= delta;
        } else {
          minv[j] -= delta;
        }
      }
      j0 = j1;
    } while (row_of_col[j0] != 0);
    do { // flip the path
      const std::size_t j1 = way[j0];
      row_of_col[j0] = row_of_col[j1];
      j0 = j1;
    } while (j0 != 0);
  }
  std::vector<int> col_of_row(un, 0);
  for (std::size_t j = 1; j <= un; ++j) col_of_row[row_of_col[j] - 1] = static_cast<int>(j - 1);
  return col_of_row;
}

} // namespace

std::vector<int> relabel_for_overlap(const std::vector<int>& old_owner,
                                     const std::vector<int>& new_owner, int n_parts,
                                     const std::vector<double>& moved_weight) {
  detail::check_parts(n_parts, "relabel_for_overlap");
  detail::check_same_size(new_owner.size(), old_owner.size(), "relabel_for_overlap: new_owner",
                          "old_owner");
  detail::check_same_size(moved_weight.size(), old_owner.size(),
                          "relabel_for_overlap: moved_weight", "old_owner");
  detail::check_map(old_owner, n_parts, "relabel_for_overlap: old_owner");
  detail::check_map(new_owner, n_parts, "relabel_for_overlap: new_owner");
  detail::check_weights(moved_weight, "relabel_for_overlap: moved_weight");

  // overlap[new part][old part]; cost = max - overlap is >= 0, minimising it maximises overlap.
  const auto un = static_cast<std::size_t>(n_parts);
  std::vector<double> overlap(un * un, 0.0);
  for (std::size_t c = 0; c < old_owner.size(); ++c)
    overlap[static_cast<std::size_t>(new_owner[c]) * un + static_cast<std::size_t>(old_owner[c])] +=
        moved_weight[c];
  const double top = *std::max_element(overlap.begin(), overlap.end());
  std::vector<double> cost(overlap.size());
  for (std::size_t k = 0; k < overlap.size(); ++k) cost[k] = top - overlap[k];

  const std::vector<int> label = min_cost_assignment(cost, n_parts);
  std::vector<int> out(new_owner.size());
  for (std::size_t c = 0; c < new_owner.size(); ++c)
    out[c] = label[static_cast<std::size_t>(new_owner[c])];
  return out;
}

double overlap_weight(const std::vector<int>& old_owner, const std::vector<int>& new_owner,
                      const std::vector<double>& moved_weight) {
  detail::check_same_size(new_owner.size(), old_owner.size(), "overlap_weight: new_owner",
                          "old_owner");
  detail::check_same_size(moved_weight.size(), old_owner.size(), "overlap_weight: moved_weight",
                          "old_owner");
  double kept = 0;
  for (std::size_t c = 0; c < old_owner.size(); ++c)
    if (old_owner[c] == new_owner[c]) kept += moved_weight[c];
  return kept;
}

} // namespace segdem

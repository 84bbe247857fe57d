#include "segdem/io/particle_state.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numeric>
#include <optional>
#include <vector>

namespace segdem {

namespace {

std::string num(double x) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.9g", x);
  return buf;
}

std::string vec(const Vec3& v) {
  char buf[100];
  std::snprintf(buf, sizeof buf, "(%.9g, %.9g, %.9g)", v.x(), v.y(), v.z());
  return buf;
}

bool finite(const Vec3& v) {
  return std::isfinite(v.x()) && std::isfinite(v.y()) && std::isfinite(v.z());
}

// The problem with row k, if any: the dataset's name and what is wrong.
struct Problem {
  std::string dataset;
  std::string what;
};

std::optional<Problem> row_problem(const ParticleStateView& s, const ParticleStateLimits& lim,
                                   std::size_t k) {
  if (s.id[k] < 0) return Problem{"id", "id " + std::to_string(s.id[k]) + ", expected >= 0"};
  const SpeciesIndex sp = s.species[k];
  if (sp < 0 || sp >= lim.n_species)
    return Problem{"species", "species index " + std::to_string(sp) + ", expected 0 .. " +
                                  std::to_string(lim.n_species - 1) + " (" + lim.species_source +
                                  ")"};
  const auto vec_field = [&](std::span<const Vec3> col,
                             const char* name) -> std::optional<Problem> {
    if (!finite(col[k])) return Problem{name, "not finite: " + vec(col[k])};
    return std::nullopt;
  };
  if (auto p = vec_field(s.position, "position")) return p;
  if (auto p = vec_field(s.velocity, "velocity")) return p;
  if (auto p = vec_field(s.omega, "omega")) return p;
  const auto positive = [&](std::span<const double> col,
                            const char* name) -> std::optional<Problem> {
    if (col.empty() || (std::isfinite(col[k]) && col[k] > 0)) return std::nullopt;
    return Problem{name, num(col[k]) + ", expected a finite value > 0"};
  };
  if (auto p = positive(s.radius, "radius")) return p;
  if (auto p = positive(s.mass, "mass")) return p;
  if (auto p = positive(s.inertia, "inertia")) return p;
  if (!s.contacts.empty() && s.contacts[k] < 0)
    return Problem{"contacts", std::to_string(s.contacts[k]) + ", expected >= 0"};
  const Vec3& x = s.position[k];
  if ((x.array() < lim.domain_lo.array()).any() || (x.array() >= lim.domain_hi.array()).any())
    return Problem{"position", vec(x) + " is outside the domain box " + vec(lim.domain_lo) +
                                   " .. " + vec(lim.domain_hi)};
  return std::nullopt;
}

} // namespace

void validate_particle_state(const ParticleStateView& s, const ParticleStateLimits& lim) {
  const std::size_t n = s.id.size();
  const auto same_length = [&](std::size_t m, bool optional, const char* name) {
    if (m == n || (optional && m == 0)) return;
    throw ParticleStateError("'" + s.file + "' " + s.group + "/" + name + ": " + std::to_string(m) +
                             " rows, /id has " + std::to_string(n));
  };
  same_length(s.species.size(), false, "species");
  same_length(s.position.size(), false, "position");
  same_length(s.velocity.size(), false, "velocity");
  same_length(s.omega.size(), false, "omega");
  same_length(s.radius.size(), true, "radius");
  same_length(s.mass.size(), true, "mass");
  same_length(s.inertia.size(), true, "inertia");
  same_length(s.contacts.size(), true, "contacts");

  if (std::optional<StateProblem> p = first_row_problem(s, lim))
    throw ParticleStateError(state_problem_message(s.file, s.group, *p));

  // Unique ids: the first row (in file order) whose id an earlier row already has.
  std::vector<std::size_t> order(n);
  std::iota(order.begin(), order.end(), std::size_t{0});
  std::stable_sort(order.begin(), order.end(),
                   [&](std::size_t a, std::size_t b) { return s.id[a] < s.id[b]; });
  std::optional<std::size_t> dup, original;
  std::size_t dups = 0;
  for (std::size_t q = 1; q < n; ++q) {
    if (s.id[order[q]] != s.id[order[q - 1]]) continue;
    ++dups;
    if (!dup || order[q] < *dup) {
      dup = order[q];
      std::size_t r = q; // the first row with this id
      while (r > 0 && s.id[order[r - 1]] == s.id[order[q]]) --r;
      original = order[r];
    }
  }
  if (dup)
    throw ParticleStateError(state_problem_message(
        s.file, s.group, duplicate_id_problem(*dup, s.id[*dup], *original, dups)));
}

std::optional<StateProblem> first_row_problem(const ParticleStateView& s,
                                              const ParticleStateLimits& lim,
                                              std::size_t first_row) {
  std::optional<StateProblem> first;
  std::size_t bad = 0;
  for (std::size_t k = 0; k < s.id.size(); ++k) {
    if (std::optional<Problem> p = row_problem(s, lim, k)) {
      if (!first) first = StateProblem{first_row + k, s.id[k], p->dataset, p->what, 0};
      ++bad;
    }
  }
  if (first) first->bad_rows = bad;
  return first;
}

StateProblem duplicate_id_problem(std::size_t row, ParticleId id, std::size_t earlier_row,
                                  std::size_t bad_rows) {
  return {row, id, "id", "duplicate id: row " + std::to_string(earlier_row) + " has it too",
          bad_rows};
}

std::string state_problem_message(const std::string& file, const std::string& group,
                                  const StateProblem& p) {
  std::string msg = "'" + file + "' " + group + "/" + p.dataset + " row " + std::to_string(p.row) +
                    " (id " + std::to_string(p.id) + "): " + p.what;
  if (p.bad_rows > 1) msg += " (and " + std::to_string(p.bad_rows - 1) + " more bad rows)";
  return msg;
}

} // namespace segdem

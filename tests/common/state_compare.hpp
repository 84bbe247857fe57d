// Bitwise comparison of particle states across runs (design.md 2.3): every rank contributes its
// owned particles as POD records, all ranks receive the concatenation, sorted by id, and two such
// lists are compared field by field with memcmp, reporting the first difference in id order.
#pragma once

#include "segdem/parallel/comm.hpp"
#include "segdem/particles.hpp"

#include <algorithm>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <string>
#include <type_traits>
#include <vector>

namespace segdem::test {

// One owned particle. All members are 8 bytes wide, so the struct has no padding and travels as
// bytes. `rank` (who owned it) is diagnostic only and never compared.
struct StateRecord {
  std::int64_t id;
  std::int64_t species;
  std::int64_t contacts;
  std::int64_t rank;
  double x[3], v[3], omega[3], f[3], torque[3];
};
static_assert(std::is_trivially_copyable_v<StateRecord>);
static_assert(sizeof(StateRecord) == 4 * 8 + 15 * 8, "StateRecord must have no padding");

inline std::vector<StateRecord> local_records(const Particles& p, int rank) {
  std::vector<StateRecord> out(p.n_owned);
  for (std::size_t i = 0; i < p.n_owned; ++i) {
    StateRecord& r = out[i];
    std::memset(&r, 0, sizeof r);
    r.id = p.id[i];
    r.species = p.species[i];
    r.contacts = p.contacts[i];
    r.rank = rank;
    for (int d = 0; d < 3; ++d) {
      r.x[d] = p.x[i][d];
      r.v[d] = p.v[i][d];
      r.omega[d] = p.omega[i][d];
      r.f[d] = p.f[i][d];
      r.torque[d] = p.torque[i][d];
    }
  }
  return out;
}

// Collective: every rank gets every rank's owned particles, sorted by id.
inline std::vector<StateRecord> gather_sorted(const Comm& comm, const Particles& p) {
  std::vector<StateRecord> all = comm.all_gather_v(local_records(p, comm.rank()));
  std::sort(all.begin(), all.end(),
            [](const StateRecord& a, const StateRecord& b) { return a.id < b.id; });
  return all;
}

// Empty when the ids of a sorted list are unique; otherwise names the first duplicate.
inline std::string duplicate_ids(const std::vector<StateRecord>& sorted) {
  for (std::size_t k = 1; k < sorted.size(); ++k) {
    if (sorted[k].id == sorted[k - 1].id) {
      return "particle id " + std::to_string(sorted[k].id) + " is owned twice (ranks " +
             std::to_string(sorted[k - 1].rank) + " and " + std::to_string(sorted[k].rank) + ")";
    }
  }
  return {};
}

inline std::string format_double(double v) {
  char buf[96];
  std::snprintf(buf, sizeof buf, "%.17g (%a)", v, v);
  return buf;
}

// Empty when `got` equals `ref` to the bit (ids, species, contact counts and every double);
// otherwise a description of the first differing particle and field, plus how many particles
// differ in total.
inline std::string first_difference(const std::vector<StateRecord>& ref,
                                    const std::vector<StateRecord>& got) {
  if (ref.size() != got.size()) {
    return "particle count differs: reference " + std::to_string(ref.size()) + ", run " +
           std::to_string(got.size());
  }
  std::string first;
  std::size_t n_diff = 0;
  for (std::size_t k = 0; k < ref.size(); ++k) {
    const StateRecord& a = ref[k];
    const StateRecord& b = got[k];
    std::string what;
    if (a.id != b.id) {
      what = "id at sorted position " + std::to_string(k) + ": reference " + std::to_string(a.id) +
             ", run " + std::to_string(b.id);
    } else if (a.species != b.species) {
      what =
          "species: reference " + std::to_string(a.species) + ", run " + std::to_string(b.species);
    } else {
      const struct {
        const char* name;
        const double* ra;
        const double* rb;
      } fields[] = {{"x", a.x, b.x},
                    {"v", a.v, b.v},
                    {"omega", a.omega, b.omega},
                    {"f", a.f, b.f},
                    {"torque", a.torque, b.torque}};
      for (const auto& fd : fields) {
        for (int d = 0; d < 3 && what.empty(); ++d) {
          if (std::memcmp(&fd.ra[d], &fd.rb[d], sizeof(double)) != 0) {
            what = std::string(fd.name) + "[" + std::to_string(d) + "]: reference " +
                   format_double(fd.ra[d]) + ", run " + format_double(fd.rb[d]);
          }
        }
        if (!what.empty()) break;
      }
      if (what.empty() && a.contacts != b.contacts) {
        what = "contacts: reference " + std::to_string(a.contacts) + ", run " +
               std::to_string(b.contacts);
      }
    }
    if (what.empty()) continue;
    ++n_diff;
    if (first.empty()) {
      first = "first difference: particle id " + std::to_string(b.id) + " (owned by rank " +
              std::to_string(b.rank) + " in the run), field " + what;
    }
  }
  if (n_diff == 0) return {};
  return first + "; " + std::to_string(n_diff) + " of " + std::to_string(ref.size()) +
         " particles differ";
}

} // namespace segdem::test

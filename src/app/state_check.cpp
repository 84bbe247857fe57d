#include "segdem/app/state_check.hpp"

#include <cmath>
#include <cstring>
#include <limits>
#include <sstream>
#include <string>

namespace segdem {

namespace {

// NaN prints as "nan" whatever its sign bit (which says nothing to a user).
std::string shown(double v) {
  if (std::isnan(v)) return "nan";
  std::ostringstream o;
  o << v;
  return o.str();
}

// True when any component is NaN or infinite: the exponent bits are all ones. Integer tests
// vectorise (a floating-point reduction may not, without reassociation).
bool non_finite(const Vec3* v, std::size_t n) {
  // e = the exponent bits; e + 2^52 reaches bit 63 exactly when e is all ones. Only and, add
  // and or: this vectorises even with plain SSE2 (no 64-bit compare needed).
  constexpr std::uint64_t kExp = 0x7ff0000000000000ULL, kOne = 0x0010000000000000ULL;
  std::uint64_t bad = 0;
  const double* d = v->data();
  for (std::size_t k = 0; k < 3 * n; ++k) {
    std::uint64_t bits;
    std::memcpy(&bits, d + k, sizeof bits);
    bad |= (bits & kExp) + kOne;
  }
  return (bad >> 63) != 0;
}

struct Field {
  const char* name;
  const std::vector<Vec3>* values;
};

} // namespace

std::optional<NonFiniteParticle> find_non_finite(const Particles& p, const Comm& comm) {
  const std::size_t n = p.n_owned;
  const Field fields[] = {
      {"position", &p.x}, {"velocity", &p.v},    {"omega", &p.omega},
      {"force", &p.f},    {"torque", &p.torque},
  };
  bool any = false;
  for (const Field& f : fields) any = any || (n > 0 && non_finite(f.values->data(), n));
  // The slow path only when something is wrong: find the lowest bad id on this rank.
  struct Local {
    std::int64_t id = std::numeric_limits<std::int64_t>::max();
    std::int64_t count = 0;
  } local;
  std::size_t slot = 0;
  int field = -1;
  if (any) {
    for (std::size_t i = 0; i < n; ++i) {
      int first = -1;
      for (int k = 0; k < 5 && first < 0; ++k)
        if (non_finite(&(*fields[k].values)[i], 1)) first = k;
      if (first < 0) continue;
      ++local.count;
      if (static_cast<std::int64_t>(p.id[i]) < local.id) {
        local.id = static_cast<std::int64_t>(p.id[i]);
        slot = i;
        field = first;
      }
    }
  }
  std::int64_t lowest = 0;
  MPI_Allreduce(&local.id, &lowest, 1, MPI_INT64_T, MPI_MIN, comm.raw());
  if (lowest == std::numeric_limits<std::int64_t>::max()) return std::nullopt;
  // Something is wrong somewhere: every rank learns the details from the owner of that id.
  struct Row {
    std::int64_t id, count;
    std::int32_t species, field;
    double value[3];
  } row{local.id, local.count, 0, field, {0, 0, 0}};
  if (field >= 0) {
    row.species = static_cast<std::int32_t>(p.species[slot]);
    const Vec3& v = (*fields[field].values)[slot];
    for (int d = 0; d < 3; ++d) row.value[d] = v[d];
  }
  const std::vector<Row> rows = comm.all_gather(row);
  NonFiniteParticle out;
  for (std::size_t r = 0; r < rows.size(); ++r) {
    out.count += rows[r].count;
    if (rows[r].id != lowest) continue;
    out.id = static_cast<ParticleId>(rows[r].id);
    out.species = static_cast<SpeciesIndex>(rows[r].species);
    out.rank = static_cast<int>(r);
    out.field = fields[rows[r].field].name;
    out.value = Vec3(rows[r].value[0], rows[r].value[1], rows[r].value[2]);
  }
  return out;
}

std::string describe(const NonFiniteParticle& bad, const std::vector<std::string>& species_names) {
  std::ostringstream s;
  s.precision(17);
  const auto sp = static_cast<std::size_t>(bad.species);
  s << "particle " << bad.id << " (species '"
    << (sp < species_names.size() ? species_names[sp] : std::to_string(bad.species)) << "', rank "
    << bad.rank << "): non-finite " << bad.field << " [" << shown(bad.value.x()) << ", "
    << shown(bad.value.y()) << ", " << shown(bad.value.z()) << "]";
  if (bad.count > 1) s << "; " << bad.count << " particles have non-finite values";
  return s.str();
}

} // namespace segdem

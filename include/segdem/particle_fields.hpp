// The particle-field registry: one described list of the per-particle arrays of `Particles`.
// Storage (resize / permute / move_slot), the halo build and migration packing, checkpoint and
// snapshot columns, the XDMF attributes, the merged time series and the memory count all iterate
// over it, so a new per-particle field is one line here plus its std::vector member.
//
// Each entry names the member, its dataset names, its unit and what it takes part in. The element
// type and the component count follow from the member's type (Vec3: 3 doubles). Hot loops keep
// indexing the members directly (p.x[i]); only the bulk operations go through the registry, and
// those unroll at compile time (a tuple, visited with a fold), so they cost what the hand-written
// lists cost. No MPI or HDF5 here: the parallel and io rooms map the element types themselves.
#pragma once

#include "segdem/particles.hpp"

#include <array>
#include <cstddef>
#include <cstring>
#include <string_view>
#include <tuple>
#include <type_traits>
#include <vector>

namespace segdem {

// What a field takes part in.
enum FieldFlag : unsigned {
  kGhosted = 1u << 0,      // copied into a ghost when the halo is built (Halo::rebuild)
  kMigrated = 1u << 1,     // travels with a particle that changes owner (migrate)
  kCheckpointed = 1u << 2, // a checkpoint column /particles/<name>, read back on --resume
  kSnapshotted = 1u << 3,  // a snapshot column /particles/all/<snapshot_name>
  kForcesOnly = 1u << 4,   // with kSnapshotted: written only with SnapshotOptions::forces
  kPerParticle = 1u << 5,  // constant over a particle's life: merge keeps one value per id
};

enum class ElementType { Int32, Int64, Float64 };

constexpr std::size_t element_bytes(ElementType t) {
  return t == ElementType::Int32 ? 4 : 8;
}

// The element type and component count of a member's value type.
template <class T>
struct FieldElement;
template <>
struct FieldElement<std::int32_t> {
  static constexpr ElementType type = ElementType::Int32;
  static constexpr int components = 1;
};
template <>
struct FieldElement<std::int64_t> {
  static constexpr ElementType type = ElementType::Int64;
  static constexpr int components = 1;
};
template <>
struct FieldElement<double> {
  static constexpr ElementType type = ElementType::Float64;
  static constexpr int components = 1;
};
template <>
struct FieldElement<Vec3> {
  static constexpr ElementType type = ElementType::Float64;
  static constexpr int components = 3;
};
static_assert(sizeof(Vec3) == 3 * sizeof(double), "Vec3 must be three packed doubles");

// The description of one field, without its member (usable at run time, e.g. by tools).
struct FieldInfo {
  std::string_view name;          // the member's meaning; also the checkpoint dataset name
  std::string_view snapshot_name; // the snapshot / merge / XDMF dataset name
  const char* unit;               // SI unit as written in the "unit" attribute; nullptr: none
  int components;                 // 1 ([N]) or 3 ([N,3])
  ElementType type;
  unsigned flags;

  constexpr bool has(unsigned f) const { return (flags & f) == f; }
  constexpr std::size_t bytes() const { return element_bytes(type) * std::size_t(components); }
};

// One registry entry: the description plus the member it describes.
template <class T>
struct Field {
  FieldInfo info;
  std::vector<T> Particles::*member;
  using value_type = T;
  // The value a new slot gets when the field is not filled (resize, a ghost's unsent fields).
  static T blank() {
    if constexpr (std::is_same_v<T, Vec3>)
      return Vec3::Zero();
    else
      return T{};
  }
};

template <class T>
constexpr Field<T> field(std::string_view name, std::string_view snapshot_name, const char* unit,
                         unsigned flags, std::vector<T> Particles::*member) {
  return {{name, snapshot_name, unit, FieldElement<T>::components, FieldElement<T>::type, flags},
          member};
}

namespace field_flags {
inline constexpr unsigned kState = kGhosted | kMigrated | kCheckpointed;
} // namespace field_flags

// The registry. Order = checkpoint / snapshot column order and packed-record order.
// (Ghosts do not carry force, torque or x_rebuild: the force pass writes owned particles only,
// and each rank sets a ghost's x_rebuild itself, to its position when the halo is built and at
// a re-listing, the same bits as its owner's.)
inline constexpr auto kParticleFields = std::make_tuple(
    field("id", "id", nullptr, field_flags::kState | kSnapshotted | kPerParticle, &Particles::id),
    field("species", "species", nullptr, field_flags::kState | kSnapshotted | kPerParticle,
          &Particles::species),
    field("radius", "radius", "m", field_flags::kState | kSnapshotted | kPerParticle,
          &Particles::radius),
    field("mass", "", "kg", field_flags::kState, &Particles::mass),
    field("inertia", "", "kg m2", field_flags::kState, &Particles::inertia),
    field("position", "position", "m", field_flags::kState | kSnapshotted, &Particles::x),
    field("velocity", "velocity", "m s-1", field_flags::kState | kSnapshotted, &Particles::v),
    field("omega", "omega", "s-1", field_flags::kState | kSnapshotted, &Particles::omega),
    field("contacts", "coordination", nullptr, field_flags::kState | kSnapshotted,
          &Particles::contacts),
    field("force", "force", "N", kMigrated | kCheckpointed | kSnapshotted | kForcesOnly,
          &Particles::f),
    field("torque", "torque", "N m", kMigrated | kCheckpointed | kSnapshotted | kForcesOnly,
          &Particles::torque),
    // Not in files: a resume sets it to the position (and rebuilds at once).
    field("x_rebuild", "", "m", kMigrated, &Particles::x_rebuild));

inline constexpr std::size_t kParticleFieldCount =
    std::tuple_size_v<std::remove_cvref_t<decltype(kParticleFields)>>;

// Every member of Particles except n_owned is a std::vector (all of one size) and is registered:
// a member added without its registry line fails here.
static_assert(sizeof(Particles) ==
                  kParticleFieldCount * sizeof(std::vector<double>) + sizeof(std::size_t),
              "every std::vector member of Particles must have a line in kParticleFields");

// Calls f(entry) for every registry entry, in order.
template <class F>
void for_each_field(F&& f) {
  std::apply([&](const auto&... e) { (f(e), ...); }, kParticleFields);
}

// Calls f(info, column) for every field of p, in order (column: the std::vector member).
template <class P, class F>
requires std::is_same_v<std::remove_const_t<P>, Particles>
void for_each_field(P& p, F&& f) {
  for_each_field([&](const auto& e) { f(e.info, p.*(e.member)); });
}

// The descriptions alone, in registry order.
inline constexpr std::array<FieldInfo, kParticleFieldCount> kParticleFieldInfo = std::apply(
    [](const auto&... e) { return std::array<FieldInfo, kParticleFieldCount>{e.info...}; },
    kParticleFields);

// The bytes of one value (a Vec3's three doubles).
template <class T>
auto* field_bytes(T& v) {
  if constexpr (std::is_same_v<std::remove_const_t<T>, Vec3>)
    return v.data();
  else
    return &v;
}

// Bytes of one packed record of the fields that have every flag in `flags`.
constexpr std::size_t packed_bytes(unsigned flags) {
  std::size_t n = 0;
  for (const FieldInfo& f : kParticleFieldInfo)
    if (f.has(flags)) n += f.bytes();
  return n;
}

// Writes particle i's fields that have `flags` to out (packed_bytes(flags) bytes, native
// representation, registry order).
inline void pack_particle(const Particles& p, std::size_t i, unsigned flags, char* out) {
  for_each_field([&](const auto& e) {
    if (!e.info.has(flags)) return;
    const auto& v = (p.*(e.member))[i];
    std::memcpy(out, field_bytes(v), e.info.bytes());
    out += e.info.bytes();
  });
}

// Reads one record written by pack_particle(..., flags, ...) into slot i (which must exist);
// the fields without `flags` are left as they are. Returns the bytes read.
inline std::size_t unpack_particle(Particles& p, std::size_t i, unsigned flags, const char* in) {
  const char* start = in;
  for_each_field([&](const auto& e) {
    if (!e.info.has(flags)) return;
    std::memcpy(field_bytes((p.*(e.member))[i]), in, e.info.bytes());
    in += e.info.bytes();
  });
  return std::size_t(in - start);
}

} // namespace segdem

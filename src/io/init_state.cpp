#include "segdem/io/init_state.hpp"

#include "segdem/io/checkpoint.hpp"
#include "segdem/io/h5_file.hpp"
#include "segdem/io/particle_state.hpp"
#include "segdem/io/sha256.hpp"
#include "segdem/io/snapshot.hpp"
#include "segdem/walls.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <toml++/toml.h>

namespace segdem {

namespace {

std::string num(double x) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.6g", x);
  return buf;
}

std::string vec(const Vec3& v) {
  return "(" + num(v.x()) + ", " + num(v.y()) + ", " + num(v.z()) + ")";
}

std::string file_sha256(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream bytes;
  bytes << in.rdbuf();
  if (!in) throw InitStateError("'" + path + "': cannot read the file to hash it");
  return sha256_hex(bytes.str());
}

// The particle columns of either kind of file, in file order, and the file's species names.
struct Loaded {
  std::string group;
  std::vector<std::string> species_names;
  std::int64_t step = 0;
  std::vector<ParticleId> id;
  std::vector<SpeciesIndex> species;
  std::vector<double> radius;
  std::vector<Vec3> x, v, omega;
};

Loaded load_snapshot(const std::string& path) {
  SnapshotData d = read_snapshot(path);
  Loaded l;
  l.group = "/particles/all";
  l.species_names = d.meta.species_names;
  l.step = d.meta.step;
  l.id = std::move(d.id);
  l.species = std::move(d.species);
  l.radius = std::move(d.radius);
  l.x = std::move(d.position);
  l.v = std::move(d.velocity);
  l.omega = std::move(d.omega);
  return l;
}

// A checkpoint names its species only in the deck it stores.
std::vector<std::string> checkpoint_species(const std::string& path, const std::string& deck) {
  std::vector<std::string> names;
  try {
    const toml::table t = toml::parse(deck);
    if (const toml::array* a = t["species"].as_array())
      for (const toml::node& n : *a)
        if (const toml::table* sp = n.as_table())
          names.push_back((*sp)["name"].value_or(std::string()));
  } catch (const toml::parse_error& e) {
    throw InitStateError(
        "'" + path + "' /deck: the stored deck does not parse: " + std::string(e.description()));
  }
  if (names.empty()) throw InitStateError("'" + path + "' /deck: the stored deck has no species");
  return names;
}

Loaded load_checkpoint(const std::string& path) {
  CheckpointData c = read_checkpoint(path);
  Loaded l;
  l.group = "/particles";
  l.species_names = checkpoint_species(path, c.header.deck_text);
  l.step = c.header.step;
  Particles& p = c.particles;
  l.id = std::move(p.id);
  l.species = std::move(p.species);
  l.radius = std::move(p.radius);
  l.x = std::move(p.x);
  l.v = std::move(p.v);
  l.omega = std::move(p.omega);
  return l;
}

std::string quoted_list(const std::vector<std::string>& names) {
  std::string s;
  for (std::size_t k = 0; k < names.size(); ++k)
    s += (k == 0 ? "" : k + 1 == names.size() ? " and " : ", ") + ("\"" + names[k] + "\"");
  return s;
}

// File species index -> deck species index, by name; every file species that holds particles
// must be in the deck.
std::vector<int> match_species(const std::string& path, const Loaded& l, const Scene& s) {
  std::vector<std::string> deck_names;
  for (const SpeciesSpec& sp : s.species) deck_names.push_back(sp.name);
  std::vector<std::int64_t> count(l.species_names.size(), 0);
  for (const SpeciesIndex k : l.species) ++count[static_cast<std::size_t>(k)];
  std::vector<int> map(l.species_names.size(), -1);
  for (std::size_t k = 0; k < l.species_names.size(); ++k) {
    const auto it = std::find(deck_names.begin(), deck_names.end(), l.species_names[k]);
    if (it != deck_names.end()) {
      map[k] = static_cast<int>(it - deck_names.begin());
      continue;
    }
    if (count[k] == 0) continue; // named in the file but unused: nothing to match
    throw InitStateError("'" + path + "': species \"" + l.species_names[k] + "\" (" +
                         std::to_string(count[k]) + " particles) is not in the deck: the file " +
                         "has species " + quoted_list(l.species_names) + ", the deck has " +
                         quoted_list(deck_names) +
                         " (species are matched by name; rename the deck's [[species]] or add "
                         "the missing one)");
  }
  return map;
}

} // namespace

double wall_penetration(const WallShape& wall, const Vec3& x, double r) {
  if (const std::optional<WallContact> c = wall_contact(wall, x, r)) return c->delta;
  const double clearance = wall_clearance(wall, x);
  if (clearance > -r) return 0; // clear of the wall (or beside it)
  if (const auto* p = std::get_if<PlaneWall>(&wall)) {
    const Vec3 rel = x - p->point;
    const double rho = (rel - rel.dot(p->normal) * p->normal).norm();
    return rho >= p->inner_radius && rho <= p->outer_radius ? r - clearance : 0.0;
  }
  // Cone or cylinder: wholly outside the face, between its ends.
  const auto [base, axis, height] = std::visit(
      [](const auto& w) -> std::tuple<Vec3, Vec3, double> {
        if constexpr (std::is_same_v<std::decay_t<decltype(w)>, PlaneWall>)
          return {w.point, w.normal, 0.0};
        else
          return {w.bottom_center, w.axis, w.height};
      },
      wall);
  const double z = (x - base).dot(axis);
  return z >= 0 && z <= height ? r - clearance : 0.0;
}

InitSpec read_init_state(const std::string& path, const Scene& s) {
  std::string format;
  {
    h5::Object file = h5::open_read(path);
    if (h5::has_attr(file, "format")) format = h5::read_attr_string(file, "format");
  }
  Loaded l;
  if (format == kSnapshotFormat)
    l = load_snapshot(path);
  else if (format == kCheckpointFormat)
    l = load_checkpoint(path);
  else
    throw InitStateError("'" + path + "' is not a segdem state: its format attribute is " +
                         (format.empty() ? std::string("missing") : "'" + format + "'") +
                         ", expected '" + kSnapshotFormat + "' (final.h5, snap_NNNNNN.h5) or '" +
                         kCheckpointFormat + "' (checkpoint_a.h5, checkpoint_b.h5)");

  ParticleStateView view{path, l.group, l.id, l.species, l.x, l.v, l.omega, l.radius, {}, {}, {}};
  ParticleStateLimits limits{static_cast<int>(l.species_names.size()), s.domain_lo, s.domain_hi,
                             "the file names " + std::to_string(l.species_names.size()) +
                                 " species"};
  try {
    validate_particle_state(view, limits);
  } catch (const ParticleStateError& e) {
    throw InitStateError(e.what());
  }
  const std::vector<int> map = match_species(path, l, s);

  InitSpec init;
  init.path = path;
  init.format = format;
  init.step = l.step;
  init.sha256 = file_sha256(path);
  init.particles.reserve(l.id.size());
  for (std::size_t k = 0; k < l.id.size(); ++k) {
    const int sp = map[static_cast<std::size_t>(l.species[k])];
    const SpeciesSpec& spec = s.species[static_cast<std::size_t>(sp)];
    const double r = 0.5 * spec.diameter;
    const std::string who = "'" + path + "' " + l.group + "/position row " + std::to_string(k) +
                            ": particle id " + std::to_string(l.id[k]) + " at " + vec(l.x[k]);
    if (std::abs(l.radius[k] - r) > 1e-9 * r)
      throw InitStateError(who + ": radius " + num(l.radius[k]) + " m in the file, but species \"" +
                           spec.name + "\" has diameter " + num(spec.diameter) +
                           " m in the deck (radius " + num(r) + " m)");
    for (const WallSpec& w : s.walls) {
      const double depth = wall_penetration(w.shape, l.x[k], r);
      if (depth > kInitWallTolerance * spec.diameter)
        throw InitStateError(
            who + " (species \"" + spec.name + "\", d = " + num(spec.diameter) +
            " m) penetrates wall '" + w.name + "' by " + num(depth) +
            " m = " + num(100 * depth / spec.diameter) + " % of its diameter: expected at most " +
            num(100 * kInitWallTolerance) + " % (was the file written with other walls?)");
    }
    init.particles.push_back(InitParticle{l.id[k], sp, l.x[k], l.v[k], l.omega[k]});
  }
  return init;
}

} // namespace segdem

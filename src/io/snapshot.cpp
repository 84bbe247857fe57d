#include "segdem/io/snapshot.hpp"

#include "segdem/io/h5_file.hpp"
#include "segdem/io/write_error.hpp"
#include "segdem/parallel/comm.hpp"
#include "segdem/version.hpp"

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <set>
#include <type_traits>

namespace segdem {

static_assert(sizeof(Vec3) == 3 * sizeof(double), "Vec3 must be three packed doubles");
static_assert(sizeof(int) == sizeof(std::int32_t), "contacts are stored as int32");

namespace {

constexpr const char* kAll = "particles/all";

// The column the writer derives: the rank that owned each particle.
const SnapshotColumn kOwnerColumn{"owner_rank", nullptr, 1, ElementType::Int32, false, false};

const SnapshotColumn& column_named(std::string_view name) {
  for (const SnapshotColumn& c : snapshot_columns())
    if (c.name == name) return c;
  throw std::logic_error("no snapshot column '" + std::string(name) + "'");
}

std::vector<hsize_t> shape(const SnapshotColumn& c, hsize_t n) {
  return c.components == 1 ? std::vector<hsize_t>{n}
                           : std::vector<hsize_t>{n, hsize_t(c.components)};
}

// Every rank must reach the same verdict before the first collective call.
void check_inputs(const Comm& comm, const std::string& path, const Particles& p,
                  const SnapshotMeta& meta) {
  std::string problem;
  const std::size_t n = p.n_owned;
  bool short_array = n > p.size();
  for_each_field(p, [&](const FieldInfo&, const auto& column) {
    short_array = short_array || column.size() < n;
  });
  if (short_array) problem = "particle arrays shorter than n_owned";
  std::set<std::string> seen;
  for (const auto& [name, value] : meta.observables)
    if (name.empty() || name.find('/') != std::string::npos || !seen.insert(name).second)
      problem = "observable name '" + name + "' is empty, contains '/' or is repeated";
  if (comm.any(!problem.empty()))
    throw std::runtime_error("cannot write snapshot '" + path +
                             "': " + (problem.empty() ? "bad input on another rank" : problem));
}

std::string author_name(const Comm& comm) {
  std::vector<char> buf;
  if (comm.is_root()) {
    const char* user = std::getenv("USER");
    const std::string s = user && *user ? user : "unknown";
    buf.assign(s.begin(), s.end());
  }
  comm.broadcast_bytes(buf, 0); // attributes must be identical on every rank
  return std::string(buf.begin(), buf.end());
}

void write_header(const h5::Object& file, const SnapshotMeta& meta, const Comm& comm,
                  std::int64_t n_total) {
  h5::write_attr(file, "format", std::string(kSnapshotFormat));
  h5::write_attr(file, "format_version", kSnapshotFormatVersion);
  h5::write_attr(file, "segdem_version", std::string(kVersion));
  h5::write_attr(file, "git_sha", std::string(kGitSha));
  h5::write_attr(file, "deck_sha256", meta.deck_sha256);
  h5::write_attr(file, "step", meta.step);
  h5::write_attr(file, "time", meta.time);
  h5::write_attr(file, "n_ranks", std::int64_t(comm.size()));
  h5::write_attr(file, "n_particles", n_total);
  h5::write_attr(file, "units", std::string("SI"));

  h5::Object h5md = h5::create_group(file, "h5md");
  h5::write_attr(h5md, "version", std::vector<std::int32_t>{1, 1});
  h5::write_attr(h5::create_group(h5md, "author"), "name", author_name(comm));
  h5::Object creator = h5::create_group(h5md, "creator");
  h5::write_attr(creator, "name", std::string("segdem"));
  h5::write_attr(creator, "version", std::string(kVersion));

  h5::Object box = h5::create_group(file, std::string(kAll) + "/box");
  h5::write_attr(box, "dimension", std::int64_t(3));
  h5::write_attr(box, "boundary", std::vector<std::string>{"none", "none", "none"});
  const Vec3 edges = meta.box_hi - meta.box_lo;
  h5::write_attr(box, "edges", std::vector<double>{edges.x(), edges.y(), edges.z()});
  h5::write_attr(box, "lo", std::vector<double>{meta.box_lo.x(), meta.box_lo.y(), meta.box_lo.z()});
  h5::write_attr(box, "hi", std::vector<double>{meta.box_hi.x(), meta.box_hi.y(), meta.box_hi.z()});
}

// Small datasets written by rank 0 alone; the other ranks join the collective write with an
// empty selection.
void write_root_only(const Comm& comm, const h5::Object& file, const SnapshotMeta& meta,
                     hid_t dxpl) {
  h5::Handle type = h5::string_type(meta.deck_text.size());
  h5::Object deck = h5::create_dataset(file, "parameters/deck", type.get(), {});
  std::string text = meta.deck_text; // string_type is one byte longer: the terminator
  text.push_back('\0');
  h5::write_rows(deck, type.get(), 0, comm.is_root() ? 1 : 0, text.data(), dxpl);

  h5::Object obs = h5::create_group(file, "observables");
  for (const auto& [name, value] : meta.observables) {
    h5::Object ds = h5::create_dataset(obs, name, H5T_NATIVE_DOUBLE, {});
    h5::write_rows(ds, H5T_NATIVE_DOUBLE, 0, comm.is_root() ? 1 : 0, &value, dxpl);
  }
}

h5::Object create_column(const h5::Object& group, const SnapshotColumn& c, std::int64_t n_total) {
  h5::Object ds =
      h5::create_dataset(group, c.name, h5::file_type(c.type), shape(c, hsize_t(n_total)));
  if (c.unit) h5::write_attr(ds, "unit", std::string(c.unit));
  return ds;
}

void write_file(const Comm& comm, const std::string& file_path, const Particles& p,
                const SnapshotMeta& meta, const SnapshotOptions& opt) {
  const std::size_t n = p.n_owned;
  const std::int64_t offset = comm.exclusive_scan(std::int64_t(n));
  const std::int64_t n_total = comm.sum(std::int64_t(n));

  h5::Object file = h5::create_parallel(file_path, comm.raw());
  write_header(file, meta, comm, n_total);
  h5::Handle dxpl = h5::collective_transfer();
  const hid_t x = dxpl.get();
  write_root_only(comm, file, meta, x);

  h5::Object all = h5::open_group(file, kAll);
  // The registry's columns (particle_fields.hpp) in its order, owner_rank after the ones always
  // written, force and torque last.
  const auto write_columns = [&](bool forces) {
    for_each_field(p, [&](const FieldInfo& f, const auto& column) {
      if (!f.has(kSnapshotted) || f.has(kForcesOnly) != forces) return;
      const SnapshotColumn& c = column_named(f.snapshot_name);
      h5::Object ds = create_column(all, c, n_total);
      if (c.name == "species" && !meta.species_names.empty())
        h5::write_attr(ds, "names", meta.species_names);
      h5::write_rows(ds, h5::native_type(c.type), hsize_t(offset), n, column.data(), x);
    });
  };
  write_columns(false);
  const std::vector<std::int32_t> owner(n, comm.rank());
  h5::write_rows(create_column(all, kOwnerColumn, n_total), H5T_NATIVE_INT32, hsize_t(offset), n,
                 owner.data(), x);
  if (opt.forces) write_columns(true);
  all = h5::Object();
  h5::close_file(file);
}

} // namespace

std::string snapshot_file_name(std::int64_t index) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "snap_%06lld.h5", static_cast<long long>(index));
  return buf;
}

void write_snapshot(const Comm& comm, const std::string& path, const Particles& p,
                    const SnapshotMeta& meta, const SnapshotOptions& opt) {
  check_inputs(comm, path, p, meta);
  const std::string part = path + ".part";
  try {
    write_file(comm, part, p, meta, opt); // every handle is closed when this returns
  } catch (const h5::H5Error& e) {
    if (!e.collective()) throw; // not agreed: never reached by the ranks as one (see h5_file.hpp)
    if (comm.is_root()) {       // every rank has left the file; what was written of it goes
      std::error_code ec;
      std::filesystem::remove(part, ec);
    }
    throw WriteError("snapshot '" + path + "' was not written: " + e.what() +
                     "; nothing was renamed, the files written before are kept");
  }
  comm.barrier();
  std::string problem;
  if (comm.is_root()) {
    std::error_code ec;
    std::filesystem::rename(part, path, ec);
    if (ec) problem = ec.message();
  }
  if (comm.any(!problem.empty()))
    throw WriteError("cannot rename '" + part + "' to '" + path +
                     "': " + (problem.empty() ? "failed on rank 0" : problem));
}

// ---- reader --------------------------------------------------------------------------------

namespace {

h5::Object open_field(const h5::Object& all, const SnapshotColumn& f, hsize_t n) {
  h5::Object ds = h5::open_dataset(all, f.name);
  const std::vector<hsize_t> d = h5::dims(ds);
  if (d != shape(f, n))
    throw std::runtime_error(ds.where() + ": shape " + h5::dims_string(d) + ", expected " +
                             h5::dims_string(shape(f, n)) + " (N = " + std::to_string(n) +
                             " from /particles/all/id); the file is inconsistent");
  const H5T_class_t c = h5::type_info(ds).first;
  const bool integer = f.type != ElementType::Float64;
  if (c != (integer ? H5T_INTEGER : H5T_FLOAT))
    throw std::runtime_error(ds.where() + ": expected " + (integer ? "integer" : "floating-point") +
                             " data");
  return ds;
}

template <class T>
void read_field(const h5::Object& all, std::string_view name, hsize_t n, std::vector<T>& out) {
  h5::Object ds = open_field(all, column_named(name), n);
  out.resize(n);
  if constexpr (std::is_same_v<T, Vec3>)
    h5::read_rows(ds, H5T_NATIVE_DOUBLE, 0, n, out.data());
  else
    h5::read_rows(ds, h5::native_type<T>(), 0, n, out.data());
}

void read_header(const h5::Object& file, SnapshotData& s) {
  const std::string name = "'" + file.file() + "'";
  if (!h5::has_attr(file, "format"))
    throw std::runtime_error(name + " is not a segdem snapshot (format attribute missing)");
  const std::string format = h5::read_attr_string(file, "format");
  if (format != kSnapshotFormat)
    throw std::runtime_error(name + " is not a segdem snapshot (format is '" + format + "')");
  s.format_version = h5::read_attr_int(file, "format_version");
  if (s.format_version != kSnapshotFormatVersion)
    throw std::runtime_error(name + ": snapshot format_version " +
                             std::to_string(s.format_version) + " is not supported (this build " +
                             "reads " + std::to_string(kSnapshotFormatVersion) + ")");
  s.segdem_version = h5::read_attr_string(file, "segdem_version");
  s.git_sha = h5::read_attr_string(file, "git_sha");
  s.meta.deck_sha256 = h5::read_attr_string(file, "deck_sha256");
  s.meta.step = h5::read_attr_int(file, "step");
  s.meta.time = h5::read_attr_double(file, "time");
  s.meta.n_ranks = static_cast<int>(h5::read_attr_int(file, "n_ranks"));

  h5::Object box = h5::open_group(file, std::string(kAll) + "/box");
  const std::vector<double> lo = h5::read_attr_doubles(box, "lo");
  const std::vector<double> hi = h5::read_attr_doubles(box, "hi");
  if (lo.size() != 3 || hi.size() != 3)
    throw std::runtime_error(box.where() + ": lo and hi must hold three values");
  s.meta.box_lo = Vec3(lo[0], lo[1], lo[2]);
  s.meta.box_hi = Vec3(hi[0], hi[1], hi[2]);

  s.meta.deck_text = h5::read_string_dataset(h5::open_dataset(file, "parameters/deck"));
  h5::Object obs = h5::open_group(file, "observables");
  for (const std::string& o : h5::children(obs)) {
    h5::Object ds = h5::open_dataset(obs, o);
    const std::vector<double> v = h5::read_all<double>(ds);
    if (v.size() != 1 || !h5::dims(ds).empty())
      throw std::runtime_error(ds.where() + ": an observable must be a scalar");
    s.meta.observables.emplace_back(o, v[0]);
  }
}

} // namespace

SnapshotData read_snapshot(const std::string& path, SnapshotFields fields) {
  h5::Object file = h5::open_read(path);
  SnapshotData s;
  read_header(file, s);
  h5::Object all = h5::open_group(file, kAll);
  h5::Object ids = h5::open_dataset(all, "id");
  const std::vector<hsize_t> d = h5::dims(ids);
  if (d.size() != 1)
    throw std::runtime_error(ids.where() + ": shape " + h5::dims_string(d) + ", expected [N]");
  const hsize_t n = d[0];
  s.n = static_cast<std::int64_t>(n);

  // Validate every dataset before reading any, so a damaged file fails the same way whichever
  // fields are asked for. The force-only columns (force, torque) are optional, but together.
  std::string optional_names;
  int optional = 0, present = 0;
  for (const SnapshotColumn& c : snapshot_columns()) {
    if (!c.forces_only) {
      open_field(all, c, n);
      continue;
    }
    optional_names += (optional++ ? " and " : "") + c.name;
    if (h5::exists(all, c.name)) ++present;
  }
  if (present != 0 && present != optional)
    throw std::runtime_error("'" + path + "': /particles/all/" + optional_names +
                             " must come together");
  const bool force = optional > 0 && present == optional;
  if (force)
    for (const SnapshotColumn& c : snapshot_columns())
      if (c.forces_only) open_field(all, c, n);
  h5::Object species = h5::open_dataset(all, "species");
  if (h5::has_attr(species, "names"))
    s.meta.species_names = h5::read_attr_strings(species, "names");
  s.has_forces = force;
  if (fields == SnapshotFields::Header) return s;

  read_field(all, "id", n, s.id);
  read_field(all, "species", n, s.species);
  read_field(all, "radius", n, s.radius);
  if (fields == SnapshotFields::Identity) return s;
  read_field(all, "position", n, s.position);
  read_field(all, "velocity", n, s.velocity);
  read_field(all, "omega", n, s.omega);
  read_field(all, "coordination", n, s.coordination);
  read_field(all, "owner_rank", n, s.owner_rank);
  if (force) {
    read_field(all, "force", n, s.force);
    read_field(all, "torque", n, s.torque);
  }
  return s;
}

const std::vector<SnapshotColumn>& snapshot_columns() {
  static const std::vector<SnapshotColumn> columns = [] {
    std::vector<SnapshotColumn> out;
    const auto add = [&](bool forces) {
      for (const FieldInfo& f : kParticleFieldInfo)
        if (f.has(kSnapshotted) && f.has(kForcesOnly) == forces)
          out.push_back({std::string(f.snapshot_name), f.unit, f.components, f.type,
                         f.has(kPerParticle), forces});
    };
    add(false);
    out.push_back(kOwnerColumn);
    add(true);
    return out;
  }();
  return columns;
}

std::vector<std::vector<char>> read_snapshot_columns(const std::string& path,
                                                     const std::vector<SnapshotColumn>& columns) {
  h5::Object file = h5::open_read(path);
  h5::Object all = h5::open_group(file, kAll);
  const std::vector<hsize_t> d = h5::dims(h5::open_dataset(all, "id"));
  if (d.size() != 1)
    throw std::runtime_error("'" + path + "' /particles/all/id: shape " + h5::dims_string(d) +
                             ", expected [N]");
  std::vector<std::vector<char>> out;
  for (const SnapshotColumn& c : columns) {
    h5::Object ds = open_field(all, c, d[0]);
    out.emplace_back(d[0] * std::size_t(c.components) * element_bytes(c.type));
    h5::read_rows(ds, h5::native_type(c.type), 0, d[0], out.back().data());
  }
  return out;
}

} // namespace segdem

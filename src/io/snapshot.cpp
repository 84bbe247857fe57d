#include "segdem/io/snapshot.hpp"

#include "segdem/io/h5_file.hpp"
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

// One dataset of the layout: name, rows of `cols` values (1 = [N], 3 = [N,3]), integer or not.
struct Field {
  const char* name;
  int cols;
  bool integer;
  const char* unit; // nullptr: dimensionless
};
constexpr Field kId{"id", 1, true, nullptr};
constexpr Field kSpecies{"species", 1, true, nullptr};
constexpr Field kRadius{"radius", 1, false, "m"};
constexpr Field kPosition{"position", 3, false, "m"};
constexpr Field kVelocity{"velocity", 3, false, "m s-1"};
constexpr Field kOmega{"omega", 3, false, "s-1"};
constexpr Field kCoordination{"coordination", 1, true, nullptr};
constexpr Field kOwner{"owner_rank", 1, true, nullptr};
constexpr Field kForce{"force", 3, false, "N"};
constexpr Field kTorque{"torque", 3, false, "N m"};

std::vector<hsize_t> shape(const Field& f, hsize_t n) {
  return f.cols == 1 ? std::vector<hsize_t>{n} : std::vector<hsize_t>{n, hsize_t(f.cols)};
}

// Every rank must reach the same verdict before the first collective call.
void check_inputs(const Comm& comm, const std::string& path, const Particles& p,
                  const SnapshotMeta& meta) {
  std::string problem;
  const std::size_t n = p.n_owned;
  if (n > p.size() || p.species.size() < n || p.radius.size() < n || p.x.size() < n ||
      p.v.size() < n || p.omega.size() < n || p.contacts.size() < n || p.f.size() < n ||
      p.torque.size() < n)
    problem = "particle arrays shorter than n_owned";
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

void write_field(const h5::Object& group, const Field& f, hid_t file_type, hid_t mem_type,
                 std::int64_t n_total, std::int64_t offset, std::size_t n_local, const void* data,
                 hid_t dxpl) {
  h5::Object ds = h5::create_dataset(group, f.name, file_type, shape(f, hsize_t(n_total)));
  if (f.unit) h5::write_attr(ds, "unit", std::string(f.unit));
  h5::write_rows(ds, mem_type, hsize_t(offset), n_local, data, dxpl);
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
  const std::vector<std::int32_t> owner(n, comm.rank());
  write_field(all, kId, H5T_STD_I64LE, H5T_NATIVE_INT64, n_total, offset, n, p.id.data(), x);
  {
    h5::Object ds = h5::create_dataset(all, kSpecies.name, H5T_STD_I32LE, {hsize_t(n_total)});
    if (!meta.species_names.empty()) h5::write_attr(ds, "names", meta.species_names);
    h5::write_rows(ds, H5T_NATIVE_INT32, offset, n, p.species.data(), x);
  }
  const hid_t f64 = H5T_IEEE_F64LE, d = H5T_NATIVE_DOUBLE;
  write_field(all, kRadius, f64, d, n_total, offset, n, p.radius.data(), x);
  write_field(all, kPosition, f64, d, n_total, offset, n, p.x.data(), x);
  write_field(all, kVelocity, f64, d, n_total, offset, n, p.v.data(), x);
  write_field(all, kOmega, f64, d, n_total, offset, n, p.omega.data(), x);
  write_field(all, kCoordination, H5T_STD_I32LE, H5T_NATIVE_INT, n_total, offset, n,
              p.contacts.data(), x);
  write_field(all, kOwner, H5T_STD_I32LE, H5T_NATIVE_INT32, n_total, offset, n, owner.data(), x);
  if (opt.forces) {
    write_field(all, kForce, f64, d, n_total, offset, n, p.f.data(), x);
    write_field(all, kTorque, f64, d, n_total, offset, n, p.torque.data(), x);
  }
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
  write_file(comm, part, p, meta, opt); // every handle is closed when this returns
  comm.barrier();
  std::string problem;
  if (comm.is_root()) {
    std::error_code ec;
    std::filesystem::rename(part, path, ec);
    if (ec) problem = ec.message();
  }
  if (comm.any(!problem.empty()))
    throw std::runtime_error("cannot rename '" + part + "' to '" + path +
                             "': " + (problem.empty() ? "failed on rank 0" : problem));
}

// ---- reader --------------------------------------------------------------------------------

namespace {

h5::Object open_field(const h5::Object& all, const Field& f, hsize_t n) {
  h5::Object ds = h5::open_dataset(all, f.name);
  const std::vector<hsize_t> d = h5::dims(ds);
  if (d != shape(f, n))
    throw std::runtime_error(ds.where() + ": shape " + h5::dims_string(d) + ", expected " +
                             h5::dims_string(shape(f, n)) + " (N = " + std::to_string(n) +
                             " from /particles/all/id); the file is inconsistent");
  const H5T_class_t c = h5::type_info(ds).first;
  if (c != (f.integer ? H5T_INTEGER : H5T_FLOAT))
    throw std::runtime_error(ds.where() + ": expected " +
                             (f.integer ? "integer" : "floating-point") + " data");
  return ds;
}

template <class T>
void read_field(const h5::Object& all, const Field& f, hsize_t n, std::vector<T>& out) {
  h5::Object ds = open_field(all, f, n);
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
  h5::Object ids = h5::open_dataset(all, kId.name);
  const std::vector<hsize_t> d = h5::dims(ids);
  if (d.size() != 1)
    throw std::runtime_error(ids.where() + ": shape " + h5::dims_string(d) + ", expected [N]");
  const hsize_t n = d[0];
  s.n = static_cast<std::int64_t>(n);

  // Validate every dataset before reading any, so a damaged file fails the same way whichever
  // fields are asked for.
  for (const Field* f :
       {&kId, &kSpecies, &kRadius, &kPosition, &kVelocity, &kOmega, &kCoordination, &kOwner})
    open_field(all, *f, n);
  const bool force = h5::exists(all, kForce.name), torque = h5::exists(all, kTorque.name);
  if (force != torque)
    throw std::runtime_error("'" + path + "': /particles/all/force and torque must come together");
  if (force) {
    open_field(all, kForce, n);
    open_field(all, kTorque, n);
  }
  h5::Object species = h5::open_dataset(all, kSpecies.name);
  if (h5::has_attr(species, "names"))
    s.meta.species_names = h5::read_attr_strings(species, "names");
  s.has_forces = force;
  if (fields == SnapshotFields::Header) return s;

  read_field(all, kId, n, s.id);
  read_field(all, kSpecies, n, s.species);
  read_field(all, kRadius, n, s.radius);
  if (fields == SnapshotFields::Identity) return s;
  read_field(all, kPosition, n, s.position);
  read_field(all, kVelocity, n, s.velocity);
  read_field(all, kOmega, n, s.omega);
  read_field(all, kCoordination, n, s.coordination);
  read_field(all, kOwner, n, s.owner_rank);
  if (force) {
    read_field(all, kForce, n, s.force);
    read_field(all, kTorque, n, s.torque);
  }
  return s;
}

} // namespace segdem

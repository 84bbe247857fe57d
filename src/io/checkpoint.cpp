#include "segdem/io/checkpoint.hpp"

#include "segdem/io/h5_file.hpp"
#include "segdem/io/particle_state.hpp"
#include "segdem/io/write_error.hpp"
#include "segdem/parallel/comm.hpp"
#include "segdem/particle_fields.hpp"
#include "segdem/version.hpp"

#include <algorithm>
#include <cstring>
#include <filesystem>
#include <type_traits>

namespace segdem {

namespace {

constexpr const char* kMapGroup = "decomposition";
constexpr const char* kMapDataset = "decomposition/owner";

// Runs f on every rank and makes its outcome collective: if it threw anywhere, every rank throws
// the lowest failing rank's exception (a ParticleStateError stays one; an error already agreed
// by the HDF5 layer passes through, every rank has it).
template <class F>
void collectively(const Comm& comm, F&& f) {
  int code = 0;
  std::string msg;
  try {
    f();
  } catch (const h5::H5Error& e) {
    if (e.collective()) throw;
    code = 2;
    msg = e.what();
  } catch (const ParticleStateError& e) {
    code = 1;
    msg = e.what();
  } catch (const std::exception& e) {
    code = 2;
    msg = e.what();
  }
  const Comm::Failure failure = comm.first_failure(code, msg);
  if (failure.code == 1) throw ParticleStateError(failure.message);
  if (failure.code != 0) {
    std::string where; // a failure of every rank is a property of the file: no rank to name
    if (failure.ranks_failed < comm.size())
      where = " (on rank " + std::to_string(failure.rank) + ")";
    throw h5::H5Error(failure.message + where, true);
  }
}

struct Rows {
  hsize_t offset;
  hsize_t count;
  hsize_t total;
};

Rows rows(const Comm& comm, std::size_t local) {
  const auto n = static_cast<std::int64_t>(local);
  return {static_cast<hsize_t>(comm.exclusive_scan(n)), static_cast<hsize_t>(n),
          static_cast<hsize_t>(comm.sum(n))};
}

void write_column(const h5::Object& group, const std::string& name, hid_t file_type, hid_t mem_type,
                  const Rows& r, hsize_t width, const void* data, hid_t dxpl) {
  std::vector<hsize_t> dims{r.total};
  if (width > 1) dims.push_back(width);
  h5::Object ds = h5::create_dataset(group, name, file_type, dims);
  h5::write_rows(ds, mem_type, r.offset, r.count, data, dxpl);
}

void write_scalar_root(const Comm& comm, const h5::Object& parent, const std::string& name,
                       const std::string& text, hid_t dxpl) {
  h5::Handle type = h5::string_type(text.size());
  h5::Object ds = h5::create_dataset(parent, name, type.get(), {});
  std::string buf = text;
  buf.push_back('\0');
  h5::write_rows(ds, type.get(), 0, comm.is_root() ? 1 : 0, buf.data(), dxpl);
}

void write_header(const h5::Object& file, const CheckpointHeader& h) {
  h5::write_attr(file, "format", std::string(kCheckpointFormat));
  h5::write_attr(file, "format_version", kCheckpointFormatVersion);
  h5::write_attr(file, "segdem_version", std::string(kVersion));
  h5::write_attr(file, "git_sha", std::string(kGitSha));
  h5::write_attr(file, "step", h.step);
  h5::write_attr(file, "time", h.time);
  h5::write_attr(file, "dt", h.dt);
  h5::write_attr(file, "next_id", static_cast<std::int64_t>(h.next_id));
  h5::write_attr(file, "expected_particles", h.expected);
  h5::write_attr(file, "snapshot_count", h.snapshot_count);
  h5::write_attr(file, "n_ranks", static_cast<std::int64_t>(h.n_ranks));
  h5::write_attr(file, "deck_sha256", h.deck_sha256);
  h5::write_attr(file, "feed_events", h.feed.events);
  h5::write_attr(file, "feed_inserted", h.feed.inserted);
  h5::write_attr(file, "feed_inserted_mass", h.feed.inserted_mass);
  h5::write_attr(file, "feed_fed_volume", h.feed.fed_volume);
  h5::write_attr(file, "feed_requested", h.feed.requested);
  h5::write_attr(file, "feed_shortfall_events", h.feed.shortfall_events);
  h5::write_attr(file, "feed_consecutive_short", h.feed.consecutive_short);
}

void write_file(const Comm& comm, const std::string& path, const Particles& p,
                const std::vector<HistoryRecord>& records, const CheckpointHeader& h,
                const CellMap& map) {
  // The history columns, before the file exists: nothing rank-local may fail between the
  // collective HDF5 calls below (each of which agrees on its outcome).
  std::vector<std::int64_t> owner, partner, element;
  std::vector<double> value;
  collectively(comm, [&] {
    owner.resize(records.size());
    partner.resize(records.size());
    element.resize(records.size());
    value.resize(records.size() * kMaxHistory);
    for (std::size_t k = 0; k < records.size(); ++k) {
      owner[k] = records[k].owner;
      partner[k] = records[k].partner;
      element[k] = records[k].element;
      for (int c = 0; c < kMaxHistory; ++c) value[k * kMaxHistory + c] = records[k].value[c];
    }
  });
  h5::Object file = h5::create_parallel(path, comm.raw());
  write_header(file, h);
  h5::Handle dxpl = h5::collective_transfer();
  const hid_t x = dxpl.get();
  write_scalar_root(comm, file, "deck", h.deck_text, x);

  const Rows r = rows(comm, p.n_owned);
  h5::Object g = h5::create_group(file, "particles");
  for_each_field(p, [&](const FieldInfo& f, const auto& column) {
    if (f.has(kCheckpointed))
      write_column(g, std::string(f.name), h5::file_type(f.type), h5::native_type(f.type), r,
                   hsize_t(f.components), column.data(), x);
  });

  const Rows hr = rows(comm, records.size());
  h5::Object hg = h5::create_group(file, "history");
  write_column(hg, "owner", H5T_STD_I64LE, H5T_NATIVE_INT64, hr, 1, owner.data(), x);
  write_column(hg, "partner", H5T_STD_I64LE, H5T_NATIVE_INT64, hr, 1, partner.data(), x);
  write_column(hg, "element", H5T_STD_I64LE, H5T_NATIVE_INT64, hr, 1, element.data(), x);
  write_column(hg, "value", H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, hr, kMaxHistory, value.data(), x);
  g = h5::Object();
  hg = h5::Object();
  if (!map.empty()) { // the same map on every rank: rank 0 writes it
    h5::Object mg = h5::create_group(file, kMapGroup);
    h5::Object ds = h5::create_dataset(mg, "owner", H5T_STD_I32LE, {hsize_t(map.owner.size())});
    h5::write_attr(ds, "n_ranks", std::int64_t(map.n_ranks));
    h5::write_attr(ds, "dims", std::vector<std::int32_t>{map.dims[0], map.dims[1], map.dims[2]});
    h5::write_rows(ds, H5T_NATIVE_INT32, 0, comm.is_root() ? map.owner.size() : 0, map.owner.data(),
                   x);
  }
  h5::close_file(file);
}

CheckpointHeader read_header(const h5::Object& file) {
  if (!h5::has_attr(file, "format") || h5::read_attr_string(file, "format") != kCheckpointFormat)
    throw std::runtime_error("'" + file.file() + "' is not a segdem checkpoint (format attribute " +
                             "missing or not '" + kCheckpointFormat + "')");
  const std::int64_t version = h5::read_attr_int(file, "format_version");
  if (version != kCheckpointFormatVersion)
    throw std::runtime_error("'" + file.file() + "': checkpoint format version " +
                             std::to_string(version) + ", this segdem reads version " +
                             std::to_string(kCheckpointFormatVersion));
  CheckpointHeader h;
  h.step = h5::read_attr_int(file, "step");
  h.time = h5::read_attr_double(file, "time");
  h.dt = h5::read_attr_double(file, "dt");
  h.next_id = h5::read_attr_int(file, "next_id");
  h.expected = h5::read_attr_int(file, "expected_particles");
  h.snapshot_count = h5::read_attr_int(file, "snapshot_count");
  h.n_ranks = static_cast<int>(h5::read_attr_int(file, "n_ranks"));
  h.deck_sha256 = h5::read_attr_string(file, "deck_sha256");
  h.feed.events = h5::read_attr_int(file, "feed_events");
  h.feed.inserted = h5::read_attr_int(file, "feed_inserted");
  h.feed.inserted_mass = h5::read_attr_double(file, "feed_inserted_mass");
  h.feed.fed_volume = h5::read_attr_doubles(file, "feed_fed_volume");
  h.feed.requested = h5::read_attr_int(file, "feed_requested");
  h.feed.shortfall_events = h5::read_attr_int(file, "feed_shortfall_events");
  h.feed.consecutive_short = h5::read_attr_int(file, "feed_consecutive_short");
  h.deck_text = h5::read_string_dataset(h5::open_dataset(file, "deck"));
  return h;
}

template <class T>
std::vector<T> column(const h5::Object& g, const std::string& name, hsize_t n, hsize_t width) {
  std::vector<hsize_t> dims{n};
  if (width > 1) dims.push_back(width);
  return h5::read_all<T>(h5::open_dataset(g, name), dims);
}

// Reads a registry column (shape [n] or [n, components] checked) into `out`.
template <class T>
void read_field(const h5::Object& g, const FieldInfo& f, hsize_t n, std::vector<T>& out) {
  using E = std::conditional_t<std::is_same_v<T, Vec3>, double, T>;
  const std::vector<E> flat = column<E>(g, std::string(f.name), n, hsize_t(f.components));
  out.resize(n);
  if (n > 0) std::memcpy(field_bytes(out[0]), flat.data(), flat.size() * sizeof(E));
}

} // namespace

std::string checkpoint_path(const std::string& dir, int slot) {
  return (std::filesystem::path(dir) / (slot == 0 ? "checkpoint_a.h5" : "checkpoint_b.h5"))
      .string();
}

CellMap cell_map(const Decomposition& dec) {
  CellMap m;
  m.owner.assign(dec.owners().begin(), dec.owners().end());
  m.n_ranks = dec.n_ranks();
  m.dims = dec.grid().dims();
  return m;
}

void write_checkpoint(const Comm& comm, const std::string& path, const Particles& owned,
                      const std::vector<HistoryRecord>& records, const CheckpointHeader& header,
                      const CellMap& map) {
  const std::string part = path + ".part";
  try {
    write_file(comm, part, owned, records, header, map);
  } catch (const h5::H5Error& e) {
    if (!e.collective()) throw; // not agreed: never reached by the ranks as one (see h5_file.hpp)
    if (comm.is_root()) {       // every rank has left the file; what was written of it goes
      std::error_code ec;
      std::filesystem::remove(part, ec);
    }
    throw WriteError("checkpoint '" + path + "' was not written: " + e.what() +
                     "; nothing was renamed, the earlier checkpoints and snapshots are kept");
  }
  comm.barrier();
  std::string problem;
  if (comm.is_root()) {
    try { // verify the closed file before it replaces the older one
      const CheckpointHeader back = read_checkpoint_header(part);
      if (back.step != header.step) problem = "re-read step differs";
    } catch (const std::exception& e) {
      problem = e.what();
    }
    std::error_code ec;
    if (problem.empty()) std::filesystem::rename(part, path, ec);
    if (ec) problem = ec.message();
  }
  if (comm.any(!problem.empty())) {
    if (comm.is_root()) {
      std::error_code ec;
      std::filesystem::remove(part, ec);
    }
    throw WriteError("checkpoint '" + path +
                     "' was not written: " + (problem.empty() ? "failed on rank 0" : problem) +
                     "; the earlier checkpoints and snapshots are kept");
  }
}

CheckpointHeader read_checkpoint_header(const std::string& path) {
  h5::Object file = h5::open_read(path);
  return read_header(file);
}

CheckpointData read_checkpoint(const std::string& path) {
  h5::Object file = h5::open_read(path);
  CheckpointData c;
  c.header = read_header(file);
  h5::Object g = h5::open_group(file, "particles");
  const std::vector<hsize_t> d = h5::dims(h5::open_dataset(g, "id"));
  if (d.size() != 1) throw std::runtime_error("'" + path + "' /particles/id is not 1-D");
  const hsize_t n = d[0];
  Particles& p = c.particles;
  for_each_field(p, [&](const FieldInfo& f, auto& column) {
    if (f.has(kCheckpointed)) read_field(g, f, n, column);
  });
  p.resize(n); // the fields a checkpoint does not hold: blank
  p.x_rebuild = p.x;
  p.n_owned = p.id.size();
  if (static_cast<std::int64_t>(n) != c.header.expected)
    throw std::runtime_error("'" + path + "': holds " + std::to_string(n) +
                             " particles, its header says " + std::to_string(c.header.expected));
  h5::Object hg = h5::open_group(file, "history");
  const hsize_t m = h5::dims(h5::open_dataset(hg, "owner"))[0];
  const auto owner = column<std::int64_t>(hg, "owner", m, 1);
  const auto partner = column<std::int64_t>(hg, "partner", m, 1);
  const auto value = column<double>(hg, "value", m, kMaxHistory);
  // The wall element of each record; files written before walls had elements hold only 0.
  const auto element = h5::exists(hg, "element") ? column<std::int64_t>(hg, "element", m, 1)
                                                 : std::vector<std::int64_t>(m, 0);
  c.records.resize(m);
  for (std::size_t k = 0; k < m; ++k) {
    c.records[k].owner = owner[k];
    c.records[k].partner = partner[k];
    c.records[k].element = static_cast<std::int32_t>(element[k]);
    for (int q = 0; q < kMaxHistory; ++q) c.records[k].value[q] = value[k * kMaxHistory + q];
  }
  return c;
}

void validate_checkpoint(const CheckpointData& c, const std::string& path, int n_species,
                         const Vec3& lo, const Vec3& hi) {
  const Particles& p = c.particles;
  ParticleStateView view{path,    "/particles", p.id,   p.species, p.x,       p.v,
                         p.omega, p.radius,     p.mass, p.inertia, p.contacts};
  validate_particle_state(
      view, {n_species, lo, hi, "the deck has " + std::to_string(n_species) + " species"});
  for (std::size_t k = 0; k < p.id.size(); ++k)
    if (p.id[k] >= c.header.next_id)
      throw ParticleStateError("'" + path + "' /particles/id row " + std::to_string(k) + ": id " +
                               std::to_string(p.id[k]) + " is not below the header's next_id " +
                               std::to_string(c.header.next_id));
}

// ---- parallel reader (resume) -----------------------------------------------------------------

namespace {

struct Block {
  hsize_t offset = 0;
  hsize_t count = 0;
};

// Rank r's share of n rows: contiguous, in rank order, sizes differing by at most one.
Block block_of(hsize_t n, int rank, int size) {
  const hsize_t q = n / hsize_t(size), rem = n % hsize_t(size), r = hsize_t(rank);
  return {r * q + std::min(r, rem), q + (r < rem ? 1 : 0)};
}

// One row of the id directory: a particle's id, its row in the file and the rank it goes to.
// Rank d holds the entries of the ids in [d chunk, (d + 1) chunk), so duplicates meet there.
struct IdEntry {
  ParticleId id;
  std::int64_t row;
  std::int32_t dest;
  std::int32_t unused;
};

int directory_rank(ParticleId id, ParticleId chunk, int size) {
  return static_cast<int>(std::clamp<ParticleId>(id / chunk, 0, size - 1));
}

// items grouped by destination rank (stable: each rank's items keep their order) and the count
// for each rank.
template <class T>
std::vector<T> group_by_rank(const std::vector<T>& items, const std::vector<int>& dest, int size,
                             std::vector<std::int64_t>& counts) {
  counts.assign(static_cast<std::size_t>(size), 0);
  for (int d : dest) ++counts[static_cast<std::size_t>(d)];
  std::vector<std::int64_t> at(static_cast<std::size_t>(size), 0);
  for (std::size_t r = 1; r < at.size(); ++r) at[r] = at[r - 1] + counts[r - 1];
  std::vector<T> out(items.size());
  for (std::size_t k = 0; k < items.size(); ++k)
    out[static_cast<std::size_t>(at[static_cast<std::size_t>(dest[k])]++)] = items[k];
  return out;
}

// The place of each item in a buffer grouped by destination rank (stable: each rank's items keep
// their order), into slot (sized like dest), and the count for each rank; an item with dest < 0
// is dropped (slot -1). Returns the items kept.
std::int64_t grouped_slots(const std::vector<int>& dest, int size,
                           std::vector<std::int64_t>& counts, std::vector<std::int64_t>& slot) {
  counts.assign(static_cast<std::size_t>(size), 0);
  for (int d : dest)
    if (d >= 0) ++counts[static_cast<std::size_t>(d)];
  std::vector<std::int64_t> at(static_cast<std::size_t>(size), 0);
  for (std::size_t r = 1; r < at.size(); ++r) at[r] = at[r - 1] + counts[r - 1];
  for (std::size_t k = 0; k < dest.size(); ++k)
    slot[k] = dest[k] < 0 ? -1 : at[static_cast<std::size_t>(dest[k])]++;
  return at.empty() ? 0 : at.back();
}

template <class T>
void release(std::vector<T>& v) {
  std::vector<T>().swap(v);
}

// A bad row found on some rank: the lowest file row over all ranks, with the total count.
struct RowFinding {
  std::int64_t row = -1; // -1: none here
  ParticleId id = 0;
  std::int64_t other = 0; // the earlier row of a duplicate
  std::int64_t count = 0;
};

RowFinding first_finding(const Comm& comm, const RowFinding& mine) {
  RowFinding best;
  std::int64_t count = 0;
  for (const RowFinding& f : comm.all_gather(mine)) {
    count += f.count;
    if (f.row >= 0 && (best.row < 0 || f.row < best.row)) best = f;
  }
  best.count = count;
  return best;
}

std::vector<hsize_t> shape(hsize_t n, hsize_t width) {
  std::vector<hsize_t> d{n};
  if (width > 1) d.push_back(width);
  return d;
}

// The dataset's shape is `want`, else the message read_all gives.
void check_shape(const h5::Object& group, const std::string& name,
                 const std::vector<hsize_t>& want) {
  h5::Object ds = h5::open_dataset(group, name);
  const std::vector<hsize_t> got = h5::dims(ds);
  if (got != want)
    throw h5::H5Error(ds.where() + ": shape " + h5::dims_string(got) + ", expected " +
                      h5::dims_string(want));
}

} // namespace

struct CheckpointReader::Impl {
  Comm comm;
  std::string path;
  h5::Object file;
  CheckpointHeader header;
  CellMap map;
  std::string map_problem;

  void read_map();
  OwnedCheckpoint read_owned(const Decomposition& dec, int n_species, const Vec3& lo,
                             const Vec3& hi);
};

namespace {
// Runs f, turning an agreed HDF5 error into the reader's agreed error.
template <class F>
auto reading(F&& f) -> decltype(f()) {
  try {
    return f();
  } catch (const h5::H5Error& e) {
    if (!e.collective()) throw;
    throw CheckpointReadError(e.what());
  }
}
} // namespace

CheckpointReader::CheckpointReader(const Comm& comm, const std::string& path)
    : impl_(std::make_unique<Impl>()) {
  Impl& m = *impl_;
  m.comm = comm;
  m.path = path;
  reading([&] {
    collectively(comm, [&] {
      m.file = h5::open_parallel_read(path, comm.raw());
      m.header = read_header(m.file);
    });
  });
  m.read_map();
}

CheckpointReader::~CheckpointReader() = default;

const std::string& CheckpointReader::path() const {
  return impl_->path;
}
const CheckpointHeader& CheckpointReader::header() const {
  return impl_->header;
}
const CellMap& CheckpointReader::stored_map() const {
  return impl_->map;
}
const std::string& CheckpointReader::map_problem() const {
  return impl_->map_problem;
}

// The stored map is not state (results do not depend on it): a damaged one is reported and left
// out, never a reason to refuse the checkpoint.
void CheckpointReader::Impl::read_map() {
  try {
    collectively(comm, [&] {
      if (!h5::exists(file, kMapDataset)) return;
      h5::Object ds = h5::open_dataset(file, kMapDataset);
      const std::vector<hsize_t> d = h5::dims(ds);
      if (d.size() != 1)
        throw std::runtime_error(ds.where() + ": shape " + h5::dims_string(d) +
                                 ", expected [cells]");
      const std::int64_t n_ranks = h5::read_attr_int(ds, "n_ranks");
      const std::vector<std::int64_t> g = h5::read_attr_ints(ds, "dims");
      if (g.size() != 3 || *std::min_element(g.begin(), g.end()) < 1 || n_ranks < 1)
        throw std::runtime_error(ds.where() +
                                 ": attributes n_ranks >= 1 and dims (three cell counts >= 1) "
                                 "expected");
      const std::int64_t cells = g[0] * g[1] * g[2];
      if (cells != static_cast<std::int64_t>(d[0]))
        throw std::runtime_error(ds.where() + ": " + std::to_string(d[0]) +
                                 " cells, its dims attribute says " + std::to_string(g[0]) + "x" +
                                 std::to_string(g[1]) + "x" + std::to_string(g[2]) + " = " +
                                 std::to_string(cells));
      std::vector<std::int32_t> owner = h5::read_all<std::int32_t>(ds);
      for (std::size_t k = 0; k < owner.size(); ++k)
        if (owner[k] < 0 || owner[k] >= n_ranks)
          throw std::runtime_error(ds.where() + " row " + std::to_string(k) + ": rank " +
                                   std::to_string(owner[k]) + ", expected 0 .. " +
                                   std::to_string(n_ranks - 1) +
                                   " (n_ranks = " + std::to_string(n_ranks) + ")");
      map.owner = std::move(owner);
      map.n_ranks = static_cast<int>(n_ranks);
      map.dims = {static_cast<int>(g[0]), static_cast<int>(g[1]), static_cast<int>(g[2])};
    });
  } catch (const h5::H5Error& e) { // agreed: every rank is here
    if (!e.collective()) throw;
    map = CellMap();
    map_problem = e.what();
  }
}

OwnedCheckpoint CheckpointReader::read_owned(const Decomposition& dec, int n_species,
                                             const Vec3& lo, const Vec3& hi) {
  return reading([&] { return impl_->read_owned(dec, n_species, lo, hi); });
}

OwnedCheckpoint CheckpointReader::Impl::read_owned(const Decomposition& dec, int n_species,
                                                   const Vec3& lo, const Vec3& hi) {
  const int size = comm.size();
  if (dec.n_ranks() != size)
    throw std::invalid_argument("read_owned: the decomposition is for another rank count");
  h5::Object g, hg;
  hsize_t n = 0, n_hist = 0;
  bool has_element = false;
  // 1. Every dataset's shape (the checks and messages of read_checkpoint).
  collectively(comm, [&] {
    g = h5::open_group(file, "particles");
    const std::vector<hsize_t> d = h5::dims(h5::open_dataset(g, "id"));
    if (d.size() != 1) throw std::runtime_error("'" + path + "' /particles/id is not 1-D");
    n = d[0];
    for (const FieldInfo& f : kParticleFieldInfo)
      if (f.has(kCheckpointed))
        check_shape(g, std::string(f.name), shape(n, hsize_t(f.components)));
    if (static_cast<std::int64_t>(n) != header.expected)
      throw std::runtime_error("'" + path + "': holds " + std::to_string(n) +
                               " particles, its header says " + std::to_string(header.expected));
    hg = h5::open_group(file, "history");
    const std::vector<hsize_t> hd = h5::dims(h5::open_dataset(hg, "owner"));
    if (hd.size() != 1) throw std::runtime_error("'" + path + "' /history/owner is not 1-D");
    n_hist = hd[0];
    check_shape(hg, "partner", shape(n_hist, 1));
    check_shape(hg, "value", shape(n_hist, kMaxHistory));
    // Files written before walls had elements hold none (every record's element is 0).
    has_element = h5::exists(hg, "element");
    if (has_element) check_shape(hg, "element", shape(n_hist, 1));
  });

  // 2. This rank's block of every particle column (one collective read per dataset).
  const Block b = block_of(n, comm.rank(), size);
  const h5::Handle dxpl = h5::collective_transfer();
  Particles blk;
  collectively(comm, [&] { blk.resize(b.count); }); // allocate before the collective reads
  for_each_field(blk, [&](const FieldInfo& f, auto& column) {
    if (f.has(kCheckpointed))
      h5::read_rows(h5::open_dataset(g, std::string(f.name)), h5::native_type(f.type), b.offset,
                    b.count, column.data(), dxpl.get());
  });
  blk.n_owned = blk.size();

  // 3. Every row, in parallel; the first bad row of the file is reported by every rank.
  {
    const ParticleStateView view{path,      "/particles", blk.id,   blk.species, blk.x,       blk.v,
                                 blk.omega, blk.radius,   blk.mass, blk.inertia, blk.contacts};
    const ParticleStateLimits limits{n_species, lo, hi,
                                     "the deck has " + std::to_string(n_species) + " species"};
    std::optional<StateProblem> p = first_row_problem(view, limits, b.offset);
    const std::int64_t bad = comm.sum(static_cast<std::int64_t>(p ? p->bad_rows : 0));
    std::string msg;
    if (p) {
      p->bad_rows = static_cast<std::size_t>(bad);
      msg = state_problem_message(path, "/particles", *p);
    }
    const Comm::Failure f = comm.first_failure(p ? 1 : 0, msg); // lowest rank = lowest row
    if (f.code != 0) throw ParticleStateError(f.message);
  }

  // 4. Where each particle goes (positions are inside the domain now), and the id directory:
  // every id meets the others equal to it on one rank, so uniqueness is checked over the file.
  const CellGrid& grid = dec.grid();
  const ParticleId chunk = std::max<ParticleId>(1, (header.next_id + size - 1) / size);
  std::vector<int> dest(b.count), dir(b.count);
  std::vector<IdEntry> entries(b.count);
  for (std::size_t i = 0; i < b.count; ++i) {
    dest[i] = dec.owner(grid.index(grid.coords(blk.x[i])));
    entries[i] = {blk.id[i], static_cast<std::int64_t>(b.offset + i), dest[i], 0};
    dir[i] = directory_rank(blk.id[i], chunk, size);
  }
  std::vector<std::int64_t> counts;
  std::vector<IdEntry> table = comm.all_to_all_v(group_by_rank(entries, dir, size, counts), counts);
  release(entries);
  release(dir);
  std::sort(table.begin(), table.end(), [](const IdEntry& a, const IdEntry& c) {
    return a.id != c.id ? a.id < c.id : a.row < c.row;
  });
  {
    RowFinding dup; // the first row (in file order) whose id an earlier row has
    for (std::size_t s = 0; s < table.size();) {
      std::size_t e = s + 1;
      while (e < table.size() && table[e].id == table[s].id) ++e;
      if (e - s > 1) {
        dup.count += static_cast<std::int64_t>(e - s - 1);
        if (dup.row < 0 || table[s + 1].row < dup.row)
          dup = {table[s + 1].row, table[s].id, table[s].row, dup.count};
      }
      s = e;
    }
    dup = first_finding(comm, dup);
    if (dup.row >= 0)
      throw ParticleStateError(
          state_problem_message(path, "/particles",
                                duplicate_id_problem(static_cast<std::size_t>(dup.row), dup.id,
                                                     static_cast<std::size_t>(dup.other),
                                                     static_cast<std::size_t>(dup.count))));
  }
  {
    RowFinding big; // the first id not below next_id
    for (std::size_t i = 0; i < b.count && big.row < 0; ++i)
      if (blk.id[i] >= header.next_id)
        big = {static_cast<std::int64_t>(b.offset + i), blk.id[i], 0, 1};
    big = first_finding(comm, big);
    if (big.row >= 0)
      throw ParticleStateError("'" + path + "' /particles/id row " + std::to_string(big.row) +
                               ": id " + std::to_string(big.id) +
                               " is not below the header's next_id " +
                               std::to_string(header.next_id));
  }

  // 5. The particles to their owners: packed records of the checkpointed fields, grouped by
  // destination; the block is freed before the exchange allocates what arrives.
  OwnedCheckpoint out;
  {
    constexpr std::size_t kBytes = packed_bytes(kCheckpointed);
    std::vector<std::int64_t> send_counts(static_cast<std::size_t>(size), 0);
    for (int d : dest) ++send_counts[static_cast<std::size_t>(d)];
    std::vector<std::int64_t> at(send_counts.size(), 0);
    for (std::size_t r = 1; r < at.size(); ++r) at[r] = at[r - 1] + send_counts[r - 1];
    std::vector<char> send(b.count * kBytes);
    for (std::size_t i = 0; i < b.count; ++i)
      pack_particle(
          blk, i, kCheckpointed,
          &send[static_cast<std::size_t>(at[static_cast<std::size_t>(dest[i])]++) * kBytes]);
    blk = Particles();
    release(dest);
    const std::vector<std::int64_t> recv_counts = comm.all_to_all_counts(send_counts);
    std::int64_t total = 0;
    for (std::int64_t c : recv_counts) total += c;
    std::vector<char> recv(static_cast<std::size_t>(total) * kBytes);
    comm.all_to_all_records(send.data(), send_counts, recv.data(), recv_counts, kBytes);
    release(send);
    Particles& p = out.particles;
    p.resize(static_cast<std::size_t>(total));
    for (std::size_t k = 0; k < p.size(); ++k)
      unpack_particle(p, k, kCheckpointed, &recv[k * kBytes]);
    p.x_rebuild = p.x;
    p.n_owned = p.size();
  }

  // 6. The history records: this rank's block, to the directory rank of their owner's id, which
  // knows where that particle went, then there (records of no particle are dropped, as a
  // restore of the whole file drops them).
  {
    const Block hb = block_of(n_hist, comm.rank(), size);
    std::vector<std::int64_t> ints, slot;
    std::vector<double> values;
    std::vector<int> to;
    std::vector<HistoryRecord> send;
    collectively(comm, [&] { // allocate before the collective reads
      ints.resize(hb.count);
      slot.resize(hb.count);
      values.resize(hb.count * kMaxHistory);
      to.resize(hb.count);
      send.resize(hb.count);
    });
    const auto read_ints = [&](const char* name) {
      h5::read_rows(h5::open_dataset(hg, name), H5T_NATIVE_INT64, hb.offset, hb.count, ints.data(),
                    dxpl.get());
    };
    // Each column goes straight to its record's place in the send buffer (grouped by directory
    // rank), so the block is held once.
    read_ints("owner");
    for (std::size_t k = 0; k < hb.count; ++k) to[k] = directory_rank(ints[k], chunk, size);
    grouped_slots(to, size, counts, slot);
    for (std::size_t k = 0; k < hb.count; ++k) send[std::size_t(slot[k])].owner = ints[k];
    read_ints("partner");
    for (std::size_t k = 0; k < hb.count; ++k) send[std::size_t(slot[k])].partner = ints[k];
    if (has_element) read_ints("element");
    for (std::size_t k = 0; k < hb.count; ++k)
      send[std::size_t(slot[k])].element = has_element ? static_cast<std::int32_t>(ints[k]) : 0;
    h5::read_rows(h5::open_dataset(hg, "value"), H5T_NATIVE_DOUBLE, hb.offset, hb.count,
                  values.data(), dxpl.get());
    for (std::size_t k = 0; k < hb.count; ++k)
      for (int q = 0; q < kMaxHistory; ++q)
        send[std::size_t(slot[k])].value[q] = values[k * kMaxHistory + q];
    release(ints);
    release(values);
    std::vector<HistoryRecord> at_dir = comm.all_to_all_v(send, counts);
    release(send);
    // At the directory: where each record's particle went.
    to.assign(at_dir.size(), -1);
    for (std::size_t k = 0; k < at_dir.size(); ++k) {
      const ParticleId owner = at_dir[k].owner;
      const auto it = std::lower_bound(table.begin(), table.end(), owner,
                                       [](const IdEntry& e, ParticleId id) { return e.id < id; });
      if (it != table.end() && it->id == owner) to[k] = it->dest;
    }
    release(table);
    slot.resize(at_dir.size());
    const std::int64_t kept = grouped_slots(to, size, counts, slot);
    send.resize(std::size_t(kept));
    for (std::size_t k = 0; k < at_dir.size(); ++k)
      if (slot[k] >= 0) send[std::size_t(slot[k])] = at_dir[k];
    release(at_dir);
    release(slot);
    release(to);
    out.records = comm.all_to_all_v(send, counts);
  }
  g = h5::Object();
  hg = h5::Object();
  h5::close_file(file);
  return out;
}

std::string newest_checkpoint(const std::string& dir, std::string& notes) {
  std::string best;
  std::int64_t best_step = -1;
  for (int slot = 0; slot < 2; ++slot) {
    const std::string path = checkpoint_path(dir, slot);
    if (!std::filesystem::exists(path)) continue;
    try {
      const CheckpointHeader h = read_checkpoint_header(path);
      if (h.step > best_step) {
        best_step = h.step;
        best = path;
      }
    } catch (const std::exception& e) {
      notes += "skipped " + path + ": " + e.what() + "\n";
    }
  }
  return best;
}

} // namespace segdem

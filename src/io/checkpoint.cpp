#include "segdem/io/checkpoint.hpp"

#include "segdem/io/h5_file.hpp"
#include "segdem/io/particle_state.hpp"
#include "segdem/parallel/comm.hpp"
#include "segdem/particle_fields.hpp"
#include "segdem/version.hpp"

#include <cstring>
#include <filesystem>
#include <type_traits>

namespace segdem {

namespace {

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
                const std::vector<HistoryRecord>& records, const CheckpointHeader& h) {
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
  std::vector<std::int64_t> owner(records.size()), partner(records.size()), element(records.size());
  std::vector<double> value(records.size() * kMaxHistory);
  for (std::size_t k = 0; k < records.size(); ++k) {
    owner[k] = records[k].owner;
    partner[k] = records[k].partner;
    element[k] = records[k].element;
    for (int c = 0; c < kMaxHistory; ++c) value[k * kMaxHistory + c] = records[k].value[c];
  }
  h5::Object hg = h5::create_group(file, "history");
  write_column(hg, "owner", H5T_STD_I64LE, H5T_NATIVE_INT64, hr, 1, owner.data(), x);
  write_column(hg, "partner", H5T_STD_I64LE, H5T_NATIVE_INT64, hr, 1, partner.data(), x);
  write_column(hg, "element", H5T_STD_I64LE, H5T_NATIVE_INT64, hr, 1, element.data(), x);
  write_column(hg, "value", H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, hr, kMaxHistory, value.data(), x);
  g = h5::Object();
  hg = h5::Object();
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

void write_checkpoint(const Comm& comm, const std::string& path, const Particles& owned,
                      const std::vector<HistoryRecord>& records, const CheckpointHeader& header) {
  const std::string part = path + ".part";
  write_file(comm, part, owned, records, header);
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
  if (comm.any(!problem.empty()))
    throw std::runtime_error("checkpoint '" + path + "' was not written: " +
                             (problem.empty() ? "failed on rank 0" : problem));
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

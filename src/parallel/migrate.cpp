#include "segdem/parallel/migrate.hpp"

#include "segdem/neighbor.hpp"
#include "segdem/particle_fields.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <sstream>

namespace segdem {

namespace {

// A migrating particle: its history count (std::int64_t), then the registry's migrated fields,
// packed (particle_fields.hpp), then its history records.
constexpr std::size_t kMigratedBytes = packed_bytes(kMigrated);

std::string describe(const Particles& p, std::size_t i, std::int64_t step) {
  std::ostringstream s;
  s.precision(6);
  s << "particle id " << p.id[i] << " at step " << step << ": position (" << p.x[i].x() << ", "
    << p.x[i].y() << ", " << p.x[i].z() << ") m, velocity (" << p.v[i].x() << ", " << p.v[i].y()
    << ", " << p.v[i].z() << ") m/s";
  return s.str();
}

// Alltoallv of raw bytes.
std::vector<char> all_to_all(const Comm& comm, const std::vector<std::vector<char>>& out) {
  const int n = comm.size();
  std::vector<int> send_counts(n), recv_counts(n), sd(n, 0), rd(n, 0);
  for (int r = 0; r < n; ++r) send_counts[r] = static_cast<int>(out[r].size());
  MPI_Alltoall(send_counts.data(), 1, MPI_INT, recv_counts.data(), 1, MPI_INT, comm.raw());
  std::vector<char> send;
  for (int r = 0; r < n; ++r) {
    sd[r] = static_cast<int>(send.size());
    send.insert(send.end(), out[r].begin(), out[r].end());
  }
  int total = 0;
  for (int r = 0; r < n; ++r) {
    rd[r] = total;
    total += recv_counts[r];
  }
  std::vector<char> recv(static_cast<std::size_t>(total));
  MPI_Alltoallv(send.data(), send_counts.data(), sd.data(), MPI_BYTE, recv.data(),
                recv_counts.data(), rd.data(), MPI_BYTE, comm.raw());
  return recv;
}

template <class T>
void append_bytes(std::vector<char>& buf, const T& v) {
  const char* c = reinterpret_cast<const char*>(&v);
  buf.insert(buf.end(), c, c + sizeof(T));
}

} // namespace

void check_particles(const Comm& comm, const CellGrid& grid, const Particles& p, std::int64_t step,
                     double dt, double skin) {
  std::ostringstream problems;
  int n_bad = 0;
  for (std::size_t i = 0; i < p.n_owned && n_bad < 10; ++i) {
    const auto c = grid.coords(p.x[i]);
    if (!std::isfinite(p.x[i].squaredNorm()) || !grid.inside(c)) {
      problems << "lost " << describe(p, i, step)
               << ": it left the domain box. Likely cause: it passed through or around the walls "
                  "(is the vessel closed?), or it was launched faster than the walls can stop "
                  "it at dt = "
               << dt << " s.\n";
      ++n_bad;
      continue;
    }
    const auto c0 = grid.coords(p.x_rebuild[i]);
    int jump = 0;
    for (int d = 0; d < 3; ++d) jump = std::max(jump, std::abs(c[d] - c0[d]));
    if (jump > 1) {
      problems << "lost " << describe(p, i, step) << ": it crossed " << jump
               << " cells since the last neighbour rebuild (moved "
               << (p.x[i] - p.x_rebuild[i]).norm() << " m, skin " << skin
               << " m). Likely cause: an impulse too large for dt = " << dt
               << " s (overlapping start, too-fast feed, or dt too large).\n";
      ++n_bad;
    }
  }
  const std::string mine = problems.str();
  if (comm.any(!mine.empty())) throw LostParticleError(mine);
}

std::size_t migrate(const Comm& comm, const Decomposition& dec, Particles& p,
                    ParticleRecords& records) {
  const CellGrid& grid = dec.grid();
  const int me = comm.rank();
  // Only particles whose cell has another owner move; the rest stay where they are (in the
  // common case of a settled bed that is every particle, and nothing is copied).
  std::vector<std::size_t> leaving;
  std::vector<int> dest;
  for (std::size_t i = 0; i < p.n_owned; ++i) {
    const int o = dec.owner(grid.index(grid.coords(p.x[i])));
    if (o == me) continue;
    leaving.push_back(i);
    dest.push_back(o);
  }
  std::vector<std::vector<char>> out(static_cast<std::size_t>(comm.size()));
  for (std::size_t q = 0; q < leaving.size(); ++q) {
    const std::size_t i = leaving[q];
    const auto lo = records.records.begin() + records.offset[i],
               hi = records.records.begin() + records.offset[i + 1];
    auto& buf = out[static_cast<std::size_t>(dest[q])];
    append_bytes(buf, static_cast<std::int64_t>(hi - lo));
    buf.resize(buf.size() + kMigratedBytes);
    pack_particle(p, i, kMigrated, buf.data() + buf.size() - kMigratedBytes);
    for (auto it = lo; it != hi; ++it) append_bytes(buf, *it);
  }
  if (!leaving.empty()) { // close the gaps, keeping particles and records aligned
    std::size_t keep = 0, next_leaving = 0, rec_keep = 0;
    std::vector<std::int32_t> offset(1, 0);
    offset.reserve(p.n_owned + 1);
    for (std::size_t i = 0; i < p.n_owned; ++i) {
      if (next_leaving < leaving.size() && leaving[next_leaving] == i) {
        ++next_leaving;
        continue;
      }
      if (keep != i) p.move_slot(i, keep);
      for (auto q = records.offset[i]; q < records.offset[i + 1]; ++q)
        records.records[rec_keep++] = records.records[static_cast<std::size_t>(q)];
      offset.push_back(static_cast<std::int32_t>(rec_keep));
      ++keep;
    }
    p.resize(keep);
    p.n_owned = keep;
    records.records.resize(rec_keep);
    records.offset.swap(offset);
  }
  if (comm.size() == 1) return 0; // one rank: nothing can leave, no exchange to make
  const std::vector<char> in = all_to_all(comm, out);
  for (std::size_t off = 0; off < in.size();) {
    std::int64_t n_history = 0;
    std::memcpy(&n_history, &in[off], sizeof n_history);
    off += sizeof n_history;
    const std::size_t k = p.size();
    p.resize(k + 1);
    off += unpack_particle(p, k, kMigrated, &in[off]);
    for (std::int64_t h = 0; h < n_history; ++h) {
      HistoryRecord hr;
      std::memcpy(&hr, &in[off], sizeof hr);
      off += sizeof hr;
      records.records.push_back(hr);
    }
    records.offset.push_back(static_cast<std::int32_t>(records.records.size()));
  }
  p.n_owned = p.size();
  return leaving.size();
}

} // namespace segdem

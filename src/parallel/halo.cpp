#include "segdem/parallel/halo.hpp"

#include "segdem/particle_fields.hpp"

#include <algorithm>
#include <cstring>
#include <stdexcept>
#include <string>

namespace segdem {

namespace {

// A ghost record: the registry's ghosted fields of one particle, packed (particle_fields.hpp).
constexpr std::size_t kGhostBytes = packed_bytes(kGhosted);

constexpr int kTagCount = 101, kTagGhost = 102, kTagRefresh = 103;

// Sends one buffer to and receives one buffer from each neighbour (sizes known on both sides).
template <class T>
void exchange(const Comm& comm, const std::vector<int>& ranks,
              const std::vector<std::vector<T>>& out, std::vector<std::vector<T>>& in, int tag) {
  std::vector<MPI_Request> req;
  req.reserve(2 * ranks.size());
  for (std::size_t r = 0; r < ranks.size(); ++r) {
    req.emplace_back();
    MPI_Irecv(in[r].data(), static_cast<int>(in[r].size() * sizeof(T)), MPI_BYTE, ranks[r], tag,
              comm.raw(), &req.back());
  }
  for (std::size_t r = 0; r < ranks.size(); ++r) {
    req.emplace_back();
    MPI_Isend(out[r].data(), static_cast<int>(out[r].size() * sizeof(T)), MPI_BYTE, ranks[r], tag,
              comm.raw(), &req.back());
  }
  MPI_Waitall(static_cast<int>(req.size()), req.data(), MPI_STATUSES_IGNORE);
}

int refresh_width(const GhostFields& f) {
  return 3 + (f.velocity ? 3 : 0) + (f.omega ? 3 : 0) + (f.contacts ? 1 : 0);
}

} // namespace

Halo::Halo(const Decomposition& decomposition, int rank, GhostFields fields)
    : rank_(rank), map_version_(decomposition.version()),
      ranks_(decomposition.neighbor_ranks(rank)), fields_(fields) {}

void Halo::rebuild(const Comm& comm, const Decomposition& dec, Particles& p) {
  p.drop_ghosts();
  if (dec.version() != map_version_) {
    ranks_ = dec.neighbor_ranks(rank_);
    map_version_ = dec.version();
    send_.assign(ranks_.size(), {});
    recv_slots_.assign(ranks_.size(), {});
  }
  if (ranks_.empty()) return; // no neighbouring rank: no ghosts, no messages
  const CellGrid& grid = dec.grid();
  send_.assign(ranks_.size(), {});
  std::vector<int> targets;
  for (std::size_t i = 0; i < p.n_owned; ++i) {
    targets.clear();
    grid.for_each_neighbor(grid.coords(p.x[i]), [&](CellIndex c) {
      const int o = dec.owner(c);
      if (o != comm.rank() && std::find(targets.begin(), targets.end(), o) == targets.end())
        targets.push_back(o);
    });
    for (int o : targets) {
      const auto slot = std::lower_bound(ranks_.begin(), ranks_.end(), o) - ranks_.begin();
      send_[static_cast<std::size_t>(slot)].push_back(static_cast<std::int32_t>(i));
    }
  }
  // Counts, then the records.
  std::vector<std::vector<std::int64_t>> n_out(ranks_.size(), std::vector<std::int64_t>(1));
  std::vector<std::vector<std::int64_t>> n_in(ranks_.size(), std::vector<std::int64_t>(1));
  for (std::size_t r = 0; r < ranks_.size(); ++r)
    n_out[r][0] = static_cast<std::int64_t>(send_[r].size());
  exchange(comm, ranks_, n_out, n_in, kTagCount);
  std::vector<std::vector<char>> out(ranks_.size()), in(ranks_.size());
  recv_slots_.assign(ranks_.size(), {});
  std::size_t n_ghosts = 0;
  for (std::size_t r = 0; r < ranks_.size(); ++r) {
    out[r].resize(send_[r].size() * kGhostBytes);
    for (std::size_t k = 0; k < send_[r].size(); ++k)
      pack_particle(p, static_cast<std::size_t>(send_[r][k]), kGhosted, &out[r][k * kGhostBytes]);
    const auto n_r = static_cast<std::size_t>(n_in[r][0]);
    in[r].resize(n_r * kGhostBytes);
    n_ghosts += n_r;
  }
  exchange(comm, ranks_, out, in, kTagGhost);
  // The ghosts' other fields stay blank (zero); the ghosted ones are bitwise the owner's.
  std::size_t g = p.n_owned;
  p.resize(p.n_owned + n_ghosts);
  for (std::size_t r = 0; r < ranks_.size(); ++r)
    for (std::size_t q = 0; q < in[r].size(); q += kGhostBytes) {
      recv_slots_[r].push_back(static_cast<std::int32_t>(g));
      unpack_particle(p, g++, kGhosted, &in[r][q]);
    }
}

void Halo::refresh(const Comm& comm, Particles& p) {
  if (ranks_.empty()) return;
  const int w = refresh_width(fields_);
  out_.resize(ranks_.size());
  in_.resize(ranks_.size());
  auto& out = out_;
  auto& in = in_;
  for (std::size_t r = 0; r < ranks_.size(); ++r) {
    out[r].clear();
    for (std::int32_t i : send_[r]) {
      for (int d = 0; d < 3; ++d) out[r].push_back(p.x[i][d]);
      if (fields_.velocity)
        for (int d = 0; d < 3; ++d) out[r].push_back(p.v[i][d]);
      if (fields_.omega)
        for (int d = 0; d < 3; ++d) out[r].push_back(p.omega[i][d]);
      if (fields_.contacts) out[r].push_back(static_cast<double>(p.contacts[i]));
    }
    in[r].resize(recv_slots_[r].size() * static_cast<std::size_t>(w));
  }
  exchange(comm, ranks_, out, in, kTagRefresh);
  for (std::size_t r = 0; r < ranks_.size(); ++r) {
    const std::vector<double>& buf = in[r];
    for (std::size_t q = 0, m = 0; q < buf.size(); q += w, ++m) {
      const auto g = static_cast<std::size_t>(recv_slots_[r][m]);
      const double* s = &buf[q];
      p.x[g] = Vec3(s[0], s[1], s[2]);
      s += 3;
      if (fields_.velocity) {
        p.v[g] = Vec3(s[0], s[1], s[2]);
        s += 3;
      }
      if (fields_.omega) {
        p.omega[g] = Vec3(s[0], s[1], s[2]);
        s += 3;
      }
      if (fields_.contacts) p.contacts[g] = static_cast<int>(s[0]);
    }
  }
}

std::vector<std::int32_t>
Halo::relist_exchange(const Comm& comm, Particles& p, const std::vector<std::uint8_t>& relisted,
                      const std::vector<std::pair<int, std::int32_t>>& copies) {
  std::vector<std::int32_t> out_slots;
  if (ranks_.empty()) return out_slots;
  const std::size_t nr = ranks_.size();
  // Per neighbour: the positions in its send list of the relisted particles, and the new copies.
  std::vector<std::vector<std::int32_t>> resets(nr), fresh(nr);
  for (std::size_t r = 0; r < nr; ++r)
    for (std::size_t q = 0; q < send_[r].size(); ++q)
      if (relisted[static_cast<std::size_t>(send_[r][q])])
        resets[r].push_back(static_cast<std::int32_t>(q));
  for (const auto& [rank, slot] : copies) fresh[neighbor_index(rank)].push_back(slot);
  std::vector<std::vector<std::int64_t>> n_out(nr, std::vector<std::int64_t>(2));
  std::vector<std::vector<std::int64_t>> n_in(nr, std::vector<std::int64_t>(2));
  for (std::size_t r = 0; r < nr; ++r)
    n_out[r] = {static_cast<std::int64_t>(resets[r].size()),
                static_cast<std::int64_t>(fresh[r].size())};
  exchange(comm, ranks_, n_out, n_in, kTagCount);
  // One message each way: the reset positions, then the new copies' records.
  constexpr std::size_t kPos = sizeof(std::int32_t);
  std::vector<std::vector<char>> out(nr), in(nr);
  for (std::size_t r = 0; r < nr; ++r) {
    out[r].resize(resets[r].size() * kPos + fresh[r].size() * kGhostBytes);
    if (!resets[r].empty()) std::memcpy(out[r].data(), resets[r].data(), resets[r].size() * kPos);
    char* rec = out[r].data() + resets[r].size() * kPos;
    for (std::size_t k = 0; k < fresh[r].size(); ++k) {
      pack_particle(p, static_cast<std::size_t>(fresh[r][k]), kGhosted, rec + k * kGhostBytes);
      send_[r].push_back(fresh[r][k]); // refreshed from now on, in the order the copies went
    }
    in[r].resize(static_cast<std::size_t>(n_in[r][0]) * kPos +
                 static_cast<std::size_t>(n_in[r][1]) * kGhostBytes);
  }
  exchange(comm, ranks_, out, in, kTagGhost);
  std::size_t n_new = 0;
  for (std::size_t r = 0; r < nr; ++r) {
    for (std::int64_t k = 0; k < n_in[r][0]; ++k) {
      std::int32_t q;
      std::memcpy(&q, in[r].data() + static_cast<std::size_t>(k) * kPos, kPos);
      out_slots.push_back(recv_slots_[r][static_cast<std::size_t>(q)]);
    }
    n_new += static_cast<std::size_t>(n_in[r][1]);
  }
  std::size_t g = p.size();
  p.resize(g + n_new);
  for (std::size_t r = 0; r < nr; ++r) {
    const char* rec = in[r].data() + static_cast<std::size_t>(n_in[r][0]) * kPos;
    for (std::int64_t k = 0; k < n_in[r][1]; ++k) {
      recv_slots_[r].push_back(static_cast<std::int32_t>(g));
      out_slots.push_back(static_cast<std::int32_t>(g));
      unpack_particle(p, g++, kGhosted, rec + static_cast<std::size_t>(k) * kGhostBytes);
    }
  }
  return out_slots;
}

void Halo::shift_ghosts(std::int32_t k) {
  for (auto& slots : recv_slots_)
    for (std::int32_t& g : slots) g += k;
}

std::size_t Halo::neighbor_index(int rank) const {
  const auto it = std::lower_bound(ranks_.begin(), ranks_.end(), rank);
  if (it == ranks_.end() || *it != rank) // a caller asked for a copy outside the plan
    throw std::logic_error("Halo: rank " + std::to_string(rank) + " is no neighbour of rank " +
                           std::to_string(rank_));
  return static_cast<std::size_t>(it - ranks_.begin());
}

void Halo::add_send(int rank, std::int32_t slot) {
  send_[neighbor_index(rank)].push_back(slot);
}

void Halo::add_recv(int rank, std::int32_t slot) {
  recv_slots_[neighbor_index(rank)].push_back(slot);
}

std::size_t Halo::ghosts_received() const {
  std::size_t n = 0;
  for (const auto& r : recv_slots_) n += r.size();
  return n;
}

std::size_t Halo::copies_sent() const {
  std::size_t n = 0;
  for (const auto& s : send_) n += s.size();
  return n;
}

} // namespace segdem

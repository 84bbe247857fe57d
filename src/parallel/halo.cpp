#include "segdem/parallel/halo.hpp"

#include "segdem/particle_fields.hpp"

#include <algorithm>
#include <cstring>
#include <limits>
#include <stdexcept>
#include <string>

namespace segdem {

namespace {

// A ghost record: the registry's ghosted fields of one particle, packed (particle_fields.hpp).
constexpr std::size_t kGhostBytes = packed_bytes(kGhosted);
// A migration record: the fields that travel when a particle changes owner.
constexpr std::size_t kFullBytes = packed_bytes(kMigrated);

constexpr int kTagCount = 101, kTagGhost = 102, kTagRefresh = 103, kTagSelect = 104;

// What becomes of a copy at a re-listing, besides a new owner's rank.
constexpr std::int32_t kRelisted = -1, kDropped = -2;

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

double* put3(double* o, const Vec3& v) {
  o[0] = v[0];
  o[1] = v[1];
  o[2] = v[2];
  return o + 3;
}

int refresh_width(const GhostFields& f) {
  return 3 + (f.velocity ? 3 : 0) + (f.omega ? 3 : 0) + (f.contacts ? 1 : 0);
}

} // namespace

Halo::Halo(const Decomposition& decomposition, int rank, GhostFields fields)
    : rank_(rank), map_version_(decomposition.version()),
      ranks_(decomposition.neighbor_ranks(rank)), fields_(fields) {}

void Halo::rebuild(const Comm& comm, const Decomposition& dec, Particles& p) {
  selected_ = false;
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
  refresh_through(comm, p, send_, recv_slots_);
}

void Halo::refresh_listed(const Comm& comm, Particles& p) {
  if (!selected_)
    throw std::logic_error("Halo::refresh_listed: no selection since the plan changed");
  refresh_through(comm, p, send_listed_, recv_listed_);
}

void Halo::select(const Comm& comm, Particles& p, const std::vector<std::uint8_t>& listed) {
  const std::size_t nr = ranks_.size();
  send_listed_.assign(nr, {});
  recv_listed_.assign(nr, {});
  // One byte per copy each way: both ends know the link's length, so one exchange does.
  std::vector<std::vector<std::uint8_t>> out(nr), in(nr);
  for (std::size_t r = 0; r < nr; ++r) {
    out[r].resize(recv_slots_[r].size());
    for (std::size_t m = 0; m < recv_slots_[r].size(); ++m) {
      const std::int32_t g = recv_slots_[r][m];
      out[r][m] = listed[static_cast<std::size_t>(g)];
      if (out[r][m]) recv_listed_[r].push_back(g);
    }
    in[r].resize(send_[r].size());
  }
  if (nr > 0) exchange(comm, ranks_, out, in, kTagSelect);
  for (std::size_t r = 0; r < nr; ++r)
    for (std::size_t m = 0; m < send_[r].size(); ++m)
      if (in[r][m]) send_listed_[r].push_back(send_[r][m]);
  selected_ = true;
  if (!poison_unlisted_) return;
  // Only the fields a refresh ships: a full refresh must bring every copy back.
  const Vec3 nan = Vec3::Constant(std::numeric_limits<double>::quiet_NaN());
  for (std::size_t g = p.n_owned; g < p.size(); ++g) {
    if (listed[g]) continue;
    p.x[g] = nan;
    if (fields_.velocity) p.v[g] = nan;
    if (fields_.omega) p.omega[g] = nan;
    if (fields_.contacts) p.contacts[g] = -1; // no count a pass could mistake for one
  }
}

void Halo::refresh_through(const Comm& comm, Particles& p,
                           const std::vector<std::vector<std::int32_t>>& send,
                           const std::vector<std::vector<std::int32_t>>& recv) {
  if (ranks_.empty()) return;
  const int w = refresh_width(fields_);
  out_.resize(ranks_.size());
  in_.resize(ranks_.size());
  auto& out = out_;
  auto& in = in_;
  for (std::size_t r = 0; r < ranks_.size(); ++r) {
    // Sized once and written through a pointer: push_back's capacity checks made packing
    // cost twice the message time.
    out[r].resize(send[r].size() * static_cast<std::size_t>(w));
    double* o = out[r].data();
    for (std::int32_t i : send[r]) {
      const auto k = static_cast<std::size_t>(i);
      o = put3(o, p.x[k]);
      if (fields_.velocity) o = put3(o, p.v[k]);
      if (fields_.omega) o = put3(o, p.omega[k]);
      if (fields_.contacts) *o++ = static_cast<double>(p.contacts[k]);
    }
    in[r].resize(recv[r].size() * static_cast<std::size_t>(w));
  }
  exchange(comm, ranks_, out, in, kTagRefresh);
  for (std::size_t r = 0; r < ranks_.size(); ++r) {
    const std::vector<double>& buf = in[r];
    for (std::size_t q = 0, m = 0; q < buf.size(); q += w, ++m) {
      const auto g = static_cast<std::size_t>(recv[r][m]);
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

Halo::RelistIn Halo::relist_exchange(const Comm& comm, Particles& p,
                                     const std::vector<std::uint8_t>& relisted,
                                     const std::vector<std::pair<int, std::int32_t>>& copies,
                                     const std::vector<std::pair<int, std::int32_t>>& drops,
                                     const std::vector<Handover>& handovers,
                                     const ParticleRecords& handover_records) {
  selected_ = false;
  RelistIn got;
  if (ranks_.empty()) return got;
  const std::size_t nr = ranks_.size();
  std::vector<int> new_owner(p.n_owned, kRelisted);
  std::vector<std::int32_t> hand_index(p.n_owned, -1);
  for (std::size_t h = 0; h < handovers.size(); ++h) {
    new_owner[static_cast<std::size_t>(handovers[h].slot)] = handovers[h].to;
    hand_index[static_cast<std::size_t>(handovers[h].slot)] = static_cast<std::int32_t>(h);
  }
  // Per neighbour: (position in its send list, what becomes of the copy) of the relisted
  // particles, the new copies, and the handovers to it (position, index into `handovers`).
  // The copy takes a new reference (kRelisted), is dropped (kDropped: the particle left its
  // neighbourhood) or has a new owner (that rank).
  std::vector<std::vector<std::int32_t>> resets(nr), fresh(nr), hands(nr), dropped(nr);
  for (const auto& [rank, slot] : drops) dropped[neighbor_index(rank)].push_back(slot);
  for (auto& d : dropped) std::sort(d.begin(), d.end());
  for (std::size_t r = 0; r < nr; ++r)
    for (std::size_t q = 0; q < send_[r].size(); ++q) {
      const std::int32_t i = send_[r][q];
      if (!relisted[static_cast<std::size_t>(i)]) continue;
      const bool drop = std::binary_search(dropped[r].begin(), dropped[r].end(), i);
      const int owner = new_owner[static_cast<std::size_t>(i)];
      resets[r].push_back(static_cast<std::int32_t>(q));
      resets[r].push_back(drop ? kDropped : owner);
      if (owner == ranks_[r]) { // the copy there becomes the particle
        hands[r].push_back(static_cast<std::int32_t>(q));
        hands[r].push_back(hand_index[static_cast<std::size_t>(i)]);
      }
    }
  std::size_t n_hands = 0;
  for (const auto& h : hands) n_hands += h.size() / 2;
  if (n_hands != handovers.size()) // a new owner without a copy: the caller broke the rule
    throw std::logic_error("Halo: " + std::to_string(handovers.size() - n_hands) +
                           " handovers to a rank that holds no copy of the particle");
  for (const auto& [rank, slot] : copies) fresh[neighbor_index(rank)].push_back(slot);
  std::vector<std::vector<std::int64_t>> n_out(nr, std::vector<std::int64_t>(4));
  std::vector<std::vector<std::int64_t>> n_in(nr, std::vector<std::int64_t>(4));
  for (std::size_t r = 0; r < nr; ++r) {
    std::int64_t n_hist = 0;
    for (std::size_t k = 1; k < hands[r].size(); k += 2) {
      const auto h = static_cast<std::size_t>(hands[r][k]);
      n_hist += handover_records.offset[h + 1] - handover_records.offset[h];
    }
    n_out[r] = {static_cast<std::int64_t>(resets[r].size() / 2),
                static_cast<std::int64_t>(fresh[r].size()),
                static_cast<std::int64_t>(hands[r].size() / 2), n_hist};
  }
  exchange(comm, ranks_, n_out, n_in, kTagCount);
  // One message each way: the resets, the new copies' records, the handed particles (position,
  // record count, full record), then their history records.
  constexpr std::size_t kInt = sizeof(std::int32_t), kHand = 2 * kInt + kFullBytes;
  constexpr std::size_t kRec = sizeof(HistoryRecord);
  const auto bytes = [&](const std::vector<std::int64_t>& n) {
    return static_cast<std::size_t>(n[0]) * 2 * kInt +
           static_cast<std::size_t>(n[1]) * kGhostBytes + static_cast<std::size_t>(n[2]) * kHand +
           static_cast<std::size_t>(n[3]) * kRec;
  };
  std::vector<std::vector<char>> out(nr), in(nr);
  for (std::size_t r = 0; r < nr; ++r) {
    out[r].resize(bytes(n_out[r]));
    char* o = out[r].data();
    if (!resets[r].empty()) std::memcpy(o, resets[r].data(), resets[r].size() * kInt);
    o += resets[r].size() * kInt;
    if (!dropped[r].empty()) // (the receiver drops the same copies, keeping the others' order)
      std::erase_if(send_[r], [&](std::int32_t i) {
        return std::binary_search(dropped[r].begin(), dropped[r].end(), i);
      });
    for (std::size_t k = 0; k < fresh[r].size(); ++k, o += kGhostBytes) {
      pack_particle(p, static_cast<std::size_t>(fresh[r][k]), kGhosted, o);
      send_[r].push_back(fresh[r][k]); // refreshed from now on, in the order the copies went
    }
    char* hist = o + (hands[r].size() / 2) * kHand;
    for (std::size_t k = 0; k < hands[r].size(); k += 2, o += kHand) {
      const auto h = static_cast<std::size_t>(hands[r][k + 1]);
      const std::int32_t lo = handover_records.offset[h], hi = handover_records.offset[h + 1];
      const std::int32_t head[2] = {hands[r][k], hi - lo};
      std::memcpy(o, head, 2 * kInt);
      pack_particle(p, static_cast<std::size_t>(handovers[h].slot), kMigrated, o + 2 * kInt);
      const auto n = static_cast<std::size_t>(hi - lo);
      if (n > 0)
        std::memcpy(hist, &handover_records.records[static_cast<std::size_t>(lo)], n * kRec);
      hist += n * kRec;
    }
    in[r].resize(bytes(n_in[r]));
  }
  exchange(comm, ranks_, out, in, kTagGhost);
  std::size_t n_new = 0;
  std::vector<std::int32_t> pos; // (positions of the resets and handovers)
  for (std::size_t r = 0; r < nr; ++r) {
    const char* q = in[r].data();
    pos.resize(static_cast<std::size_t>(2 * n_in[r][0]));
    if (!pos.empty()) std::memcpy(pos.data(), q, pos.size() * kInt);
    q += pos.size() * kInt;
    for (std::size_t k = 0; k < pos.size(); k += 2) {
      const std::int32_t g = recv_slots_[r][static_cast<std::size_t>(pos[k])];
      got.flagged.push_back(g);
      if (pos[k + 1] == kDropped) got.dropped.push_back(g);
      if (pos[k + 1] >= 0 && pos[k + 1] != rank_) got.new_owner.emplace_back(g, pos[k + 1]);
    }
    q += static_cast<std::size_t>(n_in[r][1]) * kGhostBytes; // (unpacked below)
    const char* hist = q + static_cast<std::size_t>(n_in[r][2]) * kHand;
    for (std::int64_t k = 0; k < n_in[r][2]; ++k, q += kHand) {
      std::int32_t head[2];
      std::memcpy(head, q, 2 * kInt);
      const std::int32_t g = recv_slots_[r][static_cast<std::size_t>(head[0])];
      unpack_particle(p, static_cast<std::size_t>(g), kMigrated, q + 2 * kInt);
      got.arrivals.push_back(g);
      const std::size_t first = got.records.size();
      got.records.resize(first + static_cast<std::size_t>(head[1]));
      if (head[1] > 0)
        std::memcpy(&got.records[first], hist, static_cast<std::size_t>(head[1]) * kRec);
      hist += static_cast<std::size_t>(head[1]) * kRec;
    }
    n_new += static_cast<std::size_t>(n_in[r][1]);
  }
  std::size_t g = p.size();
  p.resize(g + n_new);
  for (std::size_t r = 0; r < nr; ++r) {
    const char* rec = in[r].data() + static_cast<std::size_t>(n_in[r][0]) * 2 * kInt;
    for (std::int64_t k = 0; k < n_in[r][1]; ++k) {
      recv_slots_[r].push_back(static_cast<std::int32_t>(g));
      got.flagged.push_back(static_cast<std::int32_t>(g));
      unpack_particle(p, g++, kGhosted, rec + static_cast<std::size_t>(k) * kGhostBytes);
    }
  }
  return got;
}

void Halo::reassign(const SlotOrder& order, const Particles& p,
                    const std::vector<std::pair<std::int32_t, int>>& now_ghost,
                    const std::vector<std::pair<std::int32_t, std::vector<int>>>& now_owned) {
  selected_ = false;
  if (ranks_.empty()) return;
  std::vector<std::uint8_t> reowned(p.size(), 0);
  for (const auto& [slot, owner] : now_ghost) reowned[static_cast<std::size_t>(slot)] = 1;
  for (auto& list : send_) { // the particles that left are no longer sent from here
    std::size_t n = 0;
    for (std::int32_t s : list) {
      const std::int32_t k = order.new_of_old[static_cast<std::size_t>(s)];
      if (k >= 0 && static_cast<std::size_t>(k) < order.n_owned) list[n++] = k;
    }
    list.resize(n);
  }
  for (auto& list : recv_slots_) { // nor received from their old owner, here or elsewhere;
    std::size_t n = 0;             // the dropped copies are gone
    for (std::int32_t s : list) {
      const std::int32_t k = order.new_of_old[static_cast<std::size_t>(s)];
      if (k >= 0 && static_cast<std::size_t>(k) >= order.n_owned &&
          !reowned[static_cast<std::size_t>(k)])
        list[n++] = k;
    }
    list.resize(n);
  }
  // Both ends append in id order, so the refresh plan stays matched.
  const auto id_less = [&](std::int32_t a, std::int32_t b) {
    return p.id[static_cast<std::size_t>(a)] < p.id[static_cast<std::size_t>(b)];
  };
  std::vector<std::vector<std::int32_t>> sends(ranks_.size()), recvs(ranks_.size());
  for (const auto& [slot, ranks] : now_owned)
    for (int r : ranks) sends[neighbor_index(r)].push_back(slot);
  for (const auto& [slot, owner] : now_ghost) recvs[neighbor_index(owner)].push_back(slot);
  for (std::size_t r = 0; r < ranks_.size(); ++r) {
    std::sort(sends[r].begin(), sends[r].end(), id_less);
    std::sort(recvs[r].begin(), recvs[r].end(), id_less);
    send_[r].insert(send_[r].end(), sends[r].begin(), sends[r].end());
    recv_slots_[r].insert(recv_slots_[r].end(), recvs[r].begin(), recvs[r].end());
  }
}

void Halo::check_plan(const Comm& comm, const Particles& p, bool ids) const {
  // Every rank calls this (a re-listing is collective), so one rank's finding stops them all,
  // not only the one that saw it.
  const auto agree = [&](const std::string& problem) {
    const Comm::Failure f = comm.first_failure(problem.empty() ? 0 : 1, problem);
    if (f.code != 0) throw std::logic_error(f.message);
  };
  std::string problem;
  const std::size_t nr = ranks_.size();
  std::vector<std::vector<std::int64_t>> n_out(nr, std::vector<std::int64_t>(1));
  std::vector<std::vector<std::int64_t>> n_in(nr, std::vector<std::int64_t>(1));
  for (std::size_t r = 0; r < nr; ++r) n_out[r][0] = static_cast<std::int64_t>(send_[r].size());
  if (nr > 0) exchange(comm, ranks_, n_out, n_in, kTagCount);
  for (std::size_t r = 0; r < nr && problem.empty(); ++r)
    if (n_in[r][0] != static_cast<std::int64_t>(recv_slots_[r].size()))
      problem = "Halo: rank " + std::to_string(ranks_[r]) + " sends " + std::to_string(n_in[r][0]) +
                " copies to rank " + std::to_string(rank_) + ", which expects " +
                std::to_string(recv_slots_[r].size());
  agree(problem);
  if (!ids) return;
  std::vector<std::vector<ParticleId>> id_out(nr), id_in(nr);
  for (std::size_t r = 0; r < nr; ++r) {
    for (std::int32_t i : send_[r]) id_out[r].push_back(p.id[static_cast<std::size_t>(i)]);
    id_in[r].resize(recv_slots_[r].size());
  }
  if (nr > 0) exchange(comm, ranks_, id_out, id_in, kTagCount);
  for (std::size_t r = 0; r < nr && problem.empty(); ++r)
    for (std::size_t k = 0; k < id_in[r].size() && problem.empty(); ++k) {
      const ParticleId here = p.id[static_cast<std::size_t>(recv_slots_[r][k])];
      if (id_in[r][k] != here)
        problem = "Halo: copy " + std::to_string(k) + " from rank " + std::to_string(ranks_[r]) +
                  " is particle " + std::to_string(id_in[r][k]) + ", but rank " +
                  std::to_string(rank_) + " files it under particle " + std::to_string(here);
    }
  agree(problem);
}

void Halo::shift_ghosts(std::int32_t k) {
  selected_ = false;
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
  selected_ = false;
  send_[neighbor_index(rank)].push_back(slot);
}

void Halo::add_recv(int rank, std::int32_t slot) {
  selected_ = false;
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

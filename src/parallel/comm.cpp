#include "segdem/parallel/comm.hpp"

#include <climits>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace segdem {

Comm::Comm(MPI_Comm comm) : comm_(comm) {
  MPI_Comm_rank(comm_, &rank_);
  MPI_Comm_size(comm_, &size_);
}

double Comm::max(double x) const {
  double r = x;
  MPI_Allreduce(&x, &r, 1, MPI_DOUBLE, MPI_MAX, comm_);
  return r;
}

double Comm::min(double x) const {
  double r = x;
  MPI_Allreduce(&x, &r, 1, MPI_DOUBLE, MPI_MIN, comm_);
  return r;
}

double Comm::sum(double x) const {
  double r = x;
  MPI_Allreduce(&x, &r, 1, MPI_DOUBLE, MPI_SUM, comm_);
  return r;
}

std::int64_t Comm::sum(std::int64_t x) const {
  std::int64_t r = x;
  MPI_Allreduce(&x, &r, 1, MPI_INT64_T, MPI_SUM, comm_);
  return r;
}

std::vector<double> Comm::reproducible_sums(const std::vector<std::vector<double>>& terms) const {
  const std::size_t n = terms.size();
  // Per sum: the largest finite |term|, and how many terms are NaN, +inf and -inf.
  std::vector<double> largest(n, 0.0), all_largest(n);
  std::vector<std::int64_t> counts(5 * n, 0), all_counts(5 * n); // NaN, +inf, -inf, hi, lo
  for (std::size_t k = 0; k < n; ++k)
    for (double t : terms[k]) {
      if (std::isnan(t))
        ++counts[5 * k];
      else if (std::isinf(t))
        ++counts[5 * k + (t > 0 ? 1 : 2)];
      else
        largest[k] = std::max(largest[k], std::fabs(t));
    }
  MPI_Allreduce(largest.data(), all_largest.data(), static_cast<int>(n), MPI_DOUBLE, MPI_MAX,
                comm_);
  // Each finite term as an integer multiple of the quantum 2^(e - 59), e = ilogb(largest), so
  // |integer| <= 2^60, split in a high part and a low part of 30 bits so that 2^33 terms sum
  // without overflow.
  std::vector<int> e(n, 0);
  for (std::size_t k = 0; k < n; ++k) {
    if (all_largest[k] == 0) continue;
    e[k] = std::ilogb(all_largest[k]);
    for (double t : terms[k]) {
      if (!std::isfinite(t)) continue;
      const std::int64_t q = std::llround(std::ldexp(t, 59 - e[k]));
      const std::int64_t hi = q >> 30; // floor, so that lo is in [0, 2^30)
      counts[5 * k + 3] += hi;
      counts[5 * k + 4] += q - hi * (std::int64_t{1} << 30);
    }
  }
  MPI_Allreduce(counts.data(), all_counts.data(), static_cast<int>(5 * n), MPI_INT64_T, MPI_SUM,
                comm_);
  std::vector<double> out(n);
  constexpr double kInf = std::numeric_limits<double>::infinity();
  for (std::size_t k = 0; k < n; ++k) {
    const std::int64_t* c = &all_counts[5 * k];
    if (c[0] > 0 || (c[1] > 0 && c[2] > 0)) {
      out[k] = std::numeric_limits<double>::quiet_NaN(); // one NaN, whatever the order
      continue;
    }
    if (c[1] > 0 || c[2] > 0) {
      out[k] = c[1] > 0 ? kInf : -kInf;
      continue;
    }
    // Carry the low part's whole multiples of 2^30 into the high part first, so that the
    // two conversions to double round as little as they can.
    const std::int64_t hi = c[3] + (c[4] >> 30), lo = c[4] & ((std::int64_t{1} << 30) - 1);
    out[k] = std::ldexp(static_cast<double>(hi), 30 + e[k] - 59) +
             std::ldexp(static_cast<double>(lo), e[k] - 59);
  }
  return out;
}

std::int64_t Comm::max(std::int64_t x) const {
  std::int64_t r = x;
  MPI_Allreduce(&x, &r, 1, MPI_INT64_T, MPI_MAX, comm_);
  return r;
}

std::int64_t Comm::min(std::int64_t x) const {
  std::int64_t r = x;
  MPI_Allreduce(&x, &r, 1, MPI_INT64_T, MPI_MIN, comm_);
  return r;
}

bool Comm::any(bool x) const {
  int v = x ? 1 : 0, r = 0;
  MPI_Allreduce(&v, &r, 1, MPI_INT, MPI_MAX, comm_);
  return r != 0;
}

std::int64_t Comm::exclusive_scan(std::int64_t x) const {
  std::int64_t r = 0;
  MPI_Exscan(&x, &r, 1, MPI_INT64_T, MPI_SUM, comm_);
  return rank_ == 0 ? 0 : r; // MPI leaves rank 0's result undefined
}

void Comm::barrier() const {
  MPI_Barrier(comm_);
}

void Comm::broadcast_bytes(std::vector<char>& buf, int root) const {
  long long n = static_cast<long long>(buf.size());
  MPI_Bcast(&n, 1, MPI_LONG_LONG, root, comm_);
  buf.resize(static_cast<std::size_t>(n));
  MPI_Bcast(buf.data(), static_cast<int>(n), MPI_BYTE, root, comm_);
}

void Comm::sum_to_root(std::vector<double>& v) const {
  if (size_ == 1) return;
  if (rank_ == 0)
    MPI_Reduce(MPI_IN_PLACE, v.data(), static_cast<int>(v.size()), MPI_DOUBLE, MPI_SUM, 0, comm_);
  else
    MPI_Reduce(v.data(), nullptr, static_cast<int>(v.size()), MPI_DOUBLE, MPI_SUM, 0, comm_);
}

Comm::Failure Comm::first_failure(int code, const std::string& message) const {
  // One reduction finds the lowest failing rank (size_ when none); only a failure costs the count
  // of the failing ranks and the broadcast of its code and message.
  int mine = code != 0 ? rank_ : size_, first = size_;
  MPI_Allreduce(&mine, &first, 1, MPI_INT, MPI_MIN, comm_);
  Failure f;
  if (first == size_) return f;
  int failed = code != 0 ? 1 : 0;
  MPI_Allreduce(MPI_IN_PLACE, &failed, 1, MPI_INT, MPI_SUM, comm_);
  f.rank = first;
  f.ranks_failed = failed;
  f.code = code;
  MPI_Bcast(&f.code, 1, MPI_INT, f.rank, comm_);
  std::vector<char> buf(message.begin(), message.end());
  broadcast_bytes(buf, f.rank);
  f.message.assign(buf.begin(), buf.end());
  return f;
}

std::vector<std::int64_t> Comm::all_to_all_counts(const std::vector<std::int64_t>& send) const {
  if (static_cast<int>(send.size()) != size_)
    throw std::invalid_argument("all_to_all_counts: one count per rank expected");
  std::vector<std::int64_t> recv(static_cast<std::size_t>(size_), 0);
  MPI_Alltoall(send.data(), 1, MPI_INT64_T, recv.data(), 1, MPI_INT64_T, comm_);
  return recv;
}

void Comm::all_to_all_records(const void* send, const std::vector<std::int64_t>& send_counts,
                              void* recv, const std::vector<std::int64_t>& recv_counts,
                              std::size_t record_bytes) const {
  const auto n = static_cast<std::size_t>(size_);
  std::vector<int> sc(n), rc(n), sd(n), rd(n);
  std::int64_t s_off = 0, r_off = 0;
  bool too_big = record_bytes > static_cast<std::size_t>(INT_MAX);
  for (std::size_t r = 0; r < n; ++r) {
    too_big = too_big || send_counts[r] > INT_MAX || recv_counts[r] > INT_MAX || s_off > INT_MAX ||
              r_off > INT_MAX;
    sc[r] = static_cast<int>(send_counts[r]);
    rc[r] = static_cast<int>(recv_counts[r]);
    sd[r] = static_cast<int>(s_off);
    rd[r] = static_cast<int>(r_off);
    s_off += send_counts[r];
    r_off += recv_counts[r];
  }
  // Every rank must take the same branch: a rank that alone threw would leave the others in the
  // exchange.
  if (any(too_big))
    throw std::length_error("all-to-all exchange of more than 2^31 - 1 records on one rank");
  MPI_Datatype record;
  MPI_Type_contiguous(static_cast<int>(record_bytes), MPI_BYTE, &record);
  MPI_Type_commit(&record);
  char none_out[1] = {0}, none_in[1] = {0}; // MPI wants valid buffers even for no records
  MPI_Alltoallv(send ? send : none_out, sc.data(), sd.data(), record, recv ? recv : none_in,
                rc.data(), rd.data(), record, comm_);
  MPI_Type_free(&record);
}

} // namespace segdem

// Thin wrapper over an MPI communicator: the only way engine code talks to other ranks.
// With io/, this is the only room where raw MPI calls appear.
#pragma once

#include <cstddef>
#include <cstdint>
#include <mpi.h>
#include <string>
#include <type_traits>
#include <vector>

namespace segdem {

class Comm {
public:
  explicit Comm(MPI_Comm comm = MPI_COMM_WORLD);
  int rank() const { return rank_; }
  int size() const { return size_; }
  bool is_root() const { return rank_ == 0; }
  MPI_Comm raw() const { return comm_; }

  double max(double x) const;
  double min(double x) const;
  double sum(double x) const; // order of a sum over ranks is fixed by MPI; used only for reports
  std::int64_t sum(std::int64_t x) const;
  // Sums over ranks that do not depend on how the terms are split among the ranks or in what
  // order they are added (the snapshot observables, design.md 2.3): terms[k] holds this rank's
  // terms of sum k; each term is rounded to a multiple of the quantum 2^(ilogb(m) - 59), m the
  // largest |term| of its sum on any rank (2^-60 to 2^-59 of m), and the integers are summed
  // exactly: the error is at most N/2 quanta for N terms, plus the final rounding. A sum with a
  // NaN term, or with both infinities, is NaN; with one infinity, that infinity.
  std::vector<double> reproducible_sums(const std::vector<std::vector<double>>& terms) const;
  std::int64_t max(std::int64_t x) const;
  std::int64_t min(std::int64_t x) const;
  bool any(bool x) const;
  std::int64_t exclusive_scan(std::int64_t x) const; // 0 on rank 0
  void barrier() const;
  template <class T>
  std::vector<T> all_gather(const T& x) const;
  template <class T>
  std::vector<T> all_gather_v(const std::vector<T>& local) const; // concatenated in rank order
  void broadcast_bytes(std::vector<char>& buf, int root) const;
  // Element-wise sum over ranks onto rank 0 (other ranks' v is left unspecified).
  void sum_to_root(std::vector<double>& v) const;

  // A decision every rank makes together: each rank passes its own outcome (code 0: fine) and
  // every rank gets the outcome of the lowest rank whose code is not 0, with that rank's message
  // and the number of ranks that failed. Lets a rank-local failure stop every rank at the same
  // point instead of leaving the others in the next collective.
  struct Failure {
    int code = 0; // 0: no rank failed
    int rank = -1;
    int ranks_failed = 0;
    std::string message;
  };
  Failure first_failure(int code, const std::string& message) const;

  // All-to-all of fixed-size records. send holds send_counts[r] records for rank r, grouped by
  // destination in rank order; returns recv_counts (what each rank sends here). Counts are in
  // records (an MPI type of record_bytes), so no byte count has to fit an int.
  std::vector<std::int64_t> all_to_all_counts(const std::vector<std::int64_t>& send_counts) const;
  void all_to_all_records(const void* send, const std::vector<std::int64_t>& send_counts,
                          void* recv, const std::vector<std::int64_t>& recv_counts,
                          std::size_t record_bytes) const;
  // The same for a trivially copyable T: the records received, in source-rank order.
  template <class T>
  std::vector<T> all_to_all_v(const std::vector<T>& send,
                              const std::vector<std::int64_t>& send_counts) const;

private:
  MPI_Comm comm_;
  int rank_ = 0;
  int size_ = 1;
};

template <class T>
std::vector<T> Comm::all_gather(const T& x) const {
  std::vector<T> out(static_cast<std::size_t>(size_));
  MPI_Allgather(&x, sizeof(T), MPI_BYTE, out.data(), sizeof(T), MPI_BYTE, comm_);
  return out;
}

template <class T>
std::vector<T> Comm::all_gather_v(const std::vector<T>& local) const {
  const int bytes = static_cast<int>(local.size() * sizeof(T));
  std::vector<int> counts = all_gather(bytes);
  std::vector<int> displs(counts.size(), 0);
  for (std::size_t r = 1; r < counts.size(); ++r) displs[r] = displs[r - 1] + counts[r - 1];
  std::vector<T> out(static_cast<std::size_t>((displs.back() + counts.back()) / sizeof(T)));
  MPI_Allgatherv(local.data(), bytes, MPI_BYTE, out.data(), counts.data(), displs.data(), MPI_BYTE,
                 comm_);
  return out;
}

template <class T>
std::vector<T> Comm::all_to_all_v(const std::vector<T>& send,
                                  const std::vector<std::int64_t>& send_counts) const {
  static_assert(std::is_trivially_copyable_v<T>);
  const std::vector<std::int64_t> recv_counts = all_to_all_counts(send_counts);
  std::int64_t total = 0;
  for (std::int64_t c : recv_counts) total += c;
  std::vector<T> out(static_cast<std::size_t>(total));
  all_to_all_records(send.data(), send_counts, out.data(), recv_counts, sizeof(T));
  return out;
}

} // namespace segdem

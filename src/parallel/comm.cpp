#include "segdem/parallel/comm.hpp"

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

std::int64_t Comm::max(std::int64_t x) const {
  std::int64_t r = x;
  MPI_Allreduce(&x, &r, 1, MPI_INT64_T, MPI_MAX, comm_);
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

} // namespace segdem

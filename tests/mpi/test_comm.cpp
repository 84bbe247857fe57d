// The collective helpers of Comm that the parallel resume and the agreed HDF5 calls rest on:
// first_failure reports the lowest failing rank's code and message to every rank, with the number
// of ranks that failed; all_to_all_v delivers every record to its destination in source-rank
// order, with empty sends and empty ranks; reproducible_sums gives the same bits however the
// terms are split among the ranks and ordered. Runs on 1 to 4 ranks.
#include "segdem/parallel/comm.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <gtest/gtest.h>
#include <limits>
#include <mpi.h>
#include <random>
#include <string>
#include <vector>

using namespace segdem;

TEST(Comm, FirstFailureIsTheLowestFailingRanksOnEveryRank) {
  const Comm comm;
  const Comm::Failure none = comm.first_failure(0, "ignored");
  EXPECT_EQ(none.code, 0);
  EXPECT_EQ(none.ranks_failed, 0);
  EXPECT_EQ(none.message, "");
  // The odd ranks fail (rank 0 alone on one rank), each with its own code and message.
  const bool fails = comm.size() == 1 || comm.rank() % 2 == 1;
  const Comm::Failure f =
      comm.first_failure(fails ? 10 + comm.rank() : 0, "rank " + std::to_string(comm.rank()));
  const int first = comm.size() == 1 ? 0 : 1;
  EXPECT_EQ(f.rank, first);
  EXPECT_EQ(f.code, 10 + first);
  EXPECT_EQ(f.message, "rank " + std::to_string(first));
  EXPECT_EQ(f.ranks_failed, comm.size() == 1 ? 1 : comm.size() / 2);
}

TEST(Comm, AllToAllDeliversEveryRecordInSourceOrder) {
  const Comm comm;
  struct Record {
    int from, to, k;
    double payload;
  };
  // Rank s sends (s + t) % 3 records to rank t: some pairs send nothing.
  std::vector<Record> send;
  std::vector<std::int64_t> counts(static_cast<std::size_t>(comm.size()), 0);
  for (int t = 0; t < comm.size(); ++t) {
    const int n = (comm.rank() + t) % 3;
    counts[static_cast<std::size_t>(t)] = n;
    for (int k = 0; k < n; ++k) send.push_back({comm.rank(), t, k, comm.rank() * 100.0 + k + 0.5});
  }
  const std::vector<Record> got = comm.all_to_all_v(send, counts);
  std::vector<Record> want;
  for (int s = 0; s < comm.size(); ++s)
    for (int k = 0; k < (s + comm.rank()) % 3; ++k)
      want.push_back({s, comm.rank(), k, s * 100.0 + k + 0.5});
  ASSERT_EQ(got.size(), want.size());
  for (std::size_t i = 0; i < got.size(); ++i) {
    EXPECT_EQ(got[i].from, want[i].from) << i;
    EXPECT_EQ(got[i].to, comm.rank()) << i;
    EXPECT_EQ(got[i].k, want[i].k) << i;
    EXPECT_EQ(got[i].payload, want[i].payload) << i;
  }
  // Nothing at all to send.
  const std::vector<Record> nothing =
      comm.all_to_all_v(std::vector<Record>{}, std::vector<std::int64_t>(counts.size(), 0));
  EXPECT_TRUE(nothing.empty());
}

// Kinetic-energy-like terms over 13 orders of magnitude, then their negatives halved, then a
// mixed-sign sum that nearly cancels: split among the ranks by index (on one rank all of
// them), added in reverse order here; each sum must be bitwise the one of all terms on one
// rank in index order (rank 0 alone, on a self communicator), and within the rounding of the
// quantum of the exact sum (long double, sorted).
TEST(Comm, ReproducibleSumsDoNotDependOnTheSplit) {
  const Comm comm;
  std::mt19937_64 rng(11);
  std::vector<std::vector<double>> all(3, std::vector<double>(5000));
  for (std::size_t i = 0; i < all[0].size(); ++i) {
    all[0][i] = std::ldexp(std::uniform_real_distribution<double>(0.5, 1)(rng),
                           -std::uniform_int_distribution<int>(0, 43)(rng));
    all[1][i] = -0.5 * all[0][i];
    all[2][i] = (i % 2 == 0 ? 1 : -1) * all[0][i / 2 * 2]; // pairs that cancel, and a rest
  }
  all[2].back() = 1e-9;
  std::vector<std::vector<double>> mine(3);
  for (std::size_t i = all[0].size(); i-- > 0;) {
    if (static_cast<int>(i % static_cast<std::size_t>(comm.size())) != comm.rank()) continue;
    for (std::size_t k = 0; k < 3; ++k) mine[k].push_back(all[k][i]);
  }
  const std::vector<double> got = comm.reproducible_sums(mine);
  ASSERT_EQ(got.size(), 3u);
  const std::vector<double> alone = Comm(MPI_COMM_SELF).reproducible_sums(all);
  for (std::size_t k = 0; k < 3; ++k) {
    EXPECT_EQ(std::memcmp(&got[k], &alone[k], sizeof(double)), 0)
        << "sum " << k << ": " << got[k] << " vs " << alone[k];
    std::vector<double> sorted = all[k];
    std::sort(sorted.begin(), sorted.end(),
              [](double a, double b) { return std::fabs(a) < std::fabs(b); });
    long double exact = 0;
    for (double t : sorted) exact += t;
    // N/2 quanta of 2^-59 of the largest term (about 1) at most.
    EXPECT_NEAR(got[k], static_cast<double>(exact), 5000 * std::ldexp(1.0, -59)) << "sum " << k;
  }
  // NaN, or both infinities, give NaN; one infinity gives it; an empty sum is zero.
  constexpr double kInf = std::numeric_limits<double>::infinity();
  std::vector<std::vector<double>> odd(4);
  if (comm.rank() == 0) odd = {{1.0, std::numeric_limits<double>::quiet_NaN()}, {}, {-kInf, 2.0}};
  if (comm.rank() == comm.size() - 1) odd.resize(4), odd[3] = {kInf, -kInf};
  odd.resize(4);
  const std::vector<double> o = comm.reproducible_sums(odd);
  EXPECT_TRUE(std::isnan(o[0]));
  EXPECT_EQ(o[1], 0.0);
  EXPECT_EQ(o[2], -kInf);
  EXPECT_TRUE(std::isnan(o[3]));
}

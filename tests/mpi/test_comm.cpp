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

// Kinetic-energy-like terms over 13 orders of magnitude: split among the ranks by index (on
// one rank all of them), added in reverse order here; the sum must be bitwise the one of all
// terms on one rank in index order (rank 0 alone, on a self communicator), and within the
// rounding of the quantum of the exact sum (long double, sorted).
TEST(Comm, ReproducibleSumsDoNotDependOnTheSplit) {
  const Comm comm;
  std::mt19937_64 rng(11);
  std::vector<double> all(5000);
  for (double& t : all)
    t = std::ldexp(std::uniform_real_distribution<double>(0.5, 1)(rng),
                   -std::uniform_int_distribution<int>(0, 43)(rng));
  std::vector<std::vector<double>> mine(2);
  for (std::size_t i = all.size(); i-- > 0;) {
    if (static_cast<int>(i % static_cast<std::size_t>(comm.size())) != comm.rank()) continue;
    mine[0].push_back(all[i]);
    mine[1].push_back(-0.5 * all[i]); // negative terms too
  }
  const std::vector<double> got = comm.reproducible_sums(mine);
  ASSERT_EQ(got.size(), 2u);
  const Comm self(MPI_COMM_SELF);
  const std::vector<double> alone =
      self.reproducible_sums({all, std::vector<double>(all.size(), 0.0)});
  EXPECT_EQ(std::memcmp(&got[0], &alone[0], sizeof(double)), 0) << got[0] << " vs " << alone[0];
  long double exact = 0;
  std::vector<double> sorted = all;
  std::sort(sorted.begin(), sorted.end());
  for (double t : sorted) exact += t;
  EXPECT_NEAR(got[0], static_cast<double>(exact), 1e-15 * static_cast<double>(exact));
  EXPECT_NEAR(got[1], -0.5 * static_cast<double>(exact), 1e-15 * static_cast<double>(exact));
  // A sum with a NaN term is NaN, as a plain sum would be; an empty one is zero.
  std::vector<std::vector<double>> odd(2);
  if (comm.rank() == 0) odd[0] = {1.0, std::numeric_limits<double>::quiet_NaN()};
  const std::vector<double> o = comm.reproducible_sums(odd);
  EXPECT_TRUE(std::isnan(o[0]));
  EXPECT_EQ(o[1], 0.0);
}

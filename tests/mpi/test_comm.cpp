// The collective helpers of Comm that the parallel resume and the agreed HDF5 calls rest on:
// first_failure reports the lowest failing rank's code and message to every rank, with the number
// of ranks that failed; all_to_all_v delivers every record to its destination in source-rank
// order, with empty sends and empty ranks. Runs on 1 to 4 ranks.
#include "segdem/parallel/comm.hpp"

#include <gtest/gtest.h>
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

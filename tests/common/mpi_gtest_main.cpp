// GoogleTest main for every test that needs MPI (Simulations, MPI-IO snapshots).
// Rank 0 prints the usual report; the other ranks print only their failures, tagged with the
// rank. Every rank runs every test (writes are collective).
#include "segdem/fp_traps.hpp"

#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <gtest/gtest.h>
#include <mpi.h>
#include <string>

namespace {

class RankFailurePrinter : public ::testing::EmptyTestEventListener {
public:
  explicit RankFailurePrinter(int rank) : rank_(rank) {}
  // The name is kept here: asking UnitTest::current_test_info() from OnTestPartResult would
  // take the lock AddTestPartResult already holds (a self-deadlock that hung failing tests).
  void OnTestStart(const ::testing::TestInfo& t) override {
    name_ = std::string(t.test_suite_name()) + "." + t.name();
  }
  void OnTestPartResult(const ::testing::TestPartResult& r) override {
    if (!r.failed()) return;
    std::fprintf(stderr, "[rank %d] %s: %s:%d: %s\n", rank_, name_.c_str(),
                 r.file_name() ? r.file_name() : "?", r.line_number(), r.summary());
  }

private:
  int rank_;
  std::string name_ = "?";
};

} // namespace

int main(int argc, char** argv) {
  MPI_Init(&argc, &argv);
  ::testing::InitGoogleTest(&argc, argv);
  int rank = 0;
  MPI_Comm_rank(MPI_COMM_WORLD, &rank);
  if (rank != 0) {
    auto& listeners = ::testing::UnitTest::GetInstance()->listeners();
    delete listeners.Release(listeners.default_result_printer());
    listeners.Append(new RankFailurePrinter(rank));
  }
  // SEGDEM_TRAP_FP=1 (set by ctest for the stability label in the sanitizer build): invalid
  // operations, divisions by zero and overflows stop the test with SIGFPE where they happen.
  if (const char* trap = std::getenv("SEGDEM_TRAP_FP"); trap && std::strcmp(trap, "1") == 0) {
    if (!segdem::enable_fp_traps()) {
      std::fprintf(stderr, "SEGDEM_TRAP_FP=1 but this platform cannot trap floating-point "
                           "exceptions\n");
      MPI_Abort(MPI_COMM_WORLD, 1);
    }
    if (rank == 0) std::printf("floating-point traps on (invalid, divide by zero, overflow)\n");
  }
  int failed = RUN_ALL_TESTS();
  // A failure on any rank fails the run on every rank.
  int any = 0;
  MPI_Allreduce(&failed, &any, 1, MPI_INT, MPI_MAX, MPI_COMM_WORLD);
  if (rank == 0 && any && !failed) std::fprintf(stderr, "a test failed on another rank\n");
  MPI_Finalize();
  return any;
}

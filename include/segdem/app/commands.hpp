// The command-line subcommands. Each returns the process exit code.
#pragma once

#include <string>
#include <vector>

namespace segdem {

struct RunOptions {
  std::string deck;
  std::string out_dir;    // a new run writes here
  std::string resume_dir; // or: continue the run in this directory from its newest checkpoint
  std::vector<std::string> overrides;
  std::vector<std::string> allow_deck_change; // deck keys that may differ on --resume
  std::string walltime;                       // budget; checkpoint and exit 0 before it ends
  bool overwrite = false;
  std::string pair_kernel = "auto"; // auto | simd | scalar (bitwise the same results)
  bool report_memory = false;       // print every rank's peak resident set (after a resume too)
};

// With write_resolved not empty, also writes the resolved deck (every default filled in, the
// overrides applied) to that file, which must not exist yet: a sweep case made in one step.
int check_command(const std::string& deck, const std::vector<std::string>& overrides,
                  const std::string& write_resolved = "");
int run_command(const RunOptions& options);
// `segdem keys [TABLE] [--markdown] [--tables]`: the deck keys from the deck schema (rank 0
// prints). An unknown table: a message and exit 2.
int keys_command(const std::string& table, bool markdown, bool list_tables);

} // namespace segdem

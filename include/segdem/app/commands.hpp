// The command-line subcommands. Each returns the process exit code.
#pragma once

#include <string>
#include <vector>

namespace segdem {

struct RunOptions {
  std::string deck;
  std::string out_dir;
  std::vector<std::string> overrides;
  bool overwrite = false;
};

int check_command(const std::string& deck, const std::vector<std::string>& overrides);
int run_command(const RunOptions& options);

} // namespace segdem

// Command-line errors of every segdem program, said the same way: "error: <what>" and where to
// find the usage on stderr, exit 2; --help and --version print and exit 0.
#pragma once

#include <CLI/CLI.hpp>
#include <iostream>

namespace segdem {

inline int command_line_exit(const CLI::App& app, const CLI::ParseError& e) {
  if (e.get_exit_code() == 0) return app.exit(e); // --help, --version
  std::cerr << "error: " << e.what() << "\n"
            << "run '" << app.get_name() << " --help' for the usage\n";
  return 2;
}

} // namespace segdem

// segdem-merge RUN_DIR [-o OUT] [--skip-bad] [--overwrite]
// Exit status: 0 success, 2 bad input or bad arguments, 4 failure writing the output (as
// segdem run and check).
#include "merge.hpp"
#include "segdem/app/cli_errors.hpp"
#include "segdem/version.hpp"

#include <CLI/CLI.hpp>
#include <chrono>
#include <iomanip>
#include <iostream>

int main(int argc, char** argv) {
  segdem::merge::MergeOptions opt;
  CLI::App app{"Merge the snapshots of a segdem run into one trajectory file sorted by particle "
               "id (H5MD 1.1), plus an XDMF index for ParaView.",
               "segdem-merge"};
  app.add_option("RUN_DIR", opt.run_dir, "directory holding snap_NNNNNN.h5")->required();
  app.add_option("-o,--output", opt.output, "output file (default RUN_DIR/run.h5)");
  app.add_flag("--skip-bad", opt.skip_bad, "warn about a bad snapshot and leave it out");
  app.add_flag("--overwrite", opt.overwrite, "replace an existing output file");
  app.set_version_flag("--version",
                       std::string(segdem::kVersion) + " (git " + segdem::kGitSha + ")");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return segdem::command_line_exit(app, e);
  }
  const auto start = std::chrono::steady_clock::now();
  try {
    const segdem::merge::MergeReport r = segdem::merge::merge_run(opt, std::cerr);
    const double s =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    std::cout << "merged " << r.snapshots << " snapshots, " << r.particles << " particles";
    if (!r.skipped.empty()) std::cout << " (" << r.skipped.size() << " skipped)";
    if (!r.deck_changes.empty())
      std::cout << " across " << r.deck_changes.size()
                << " recorded deck change(s), kept in /parameters/deck@deck_changes";
    std::cout << " -> " << r.output << " + " << r.xdmf << " in " << std::fixed
              << std::setprecision(2) << s << " s\n";
    return 0;
  } catch (const segdem::merge::MergeError& e) {
    std::cerr << "error: " << e.what() << "\n";
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "error: " << e.what() << "\n";
    return 4;
  }
}

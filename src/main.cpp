// segdem: DEM of size segregation while filling a hopper. `segdem check DECK` validates a deck
// and prints its derived numbers; `mpirun -n N segdem run DECK --out DIR` runs it.
#include "segdem/app/allocator.hpp"
#include "segdem/app/cli_errors.hpp"
#include "segdem/app/commands.hpp"
#include "segdem/version.hpp"

#include <CLI/CLI.hpp>
#include <mpi.h>

int main(int argc, char** argv) {
  MPI_Init(&argc, &argv);
  segdem::keep_freed_memory(); // after MPI_Init, which may set the heap's thresholds itself
  CLI::App app{"segdem: DEM of size segregation while filling a hopper", "segdem"};
  app.set_version_flag("--version",
                       std::string(segdem::kVersion) + " (git " + segdem::kGitSha + ")");
  app.require_subcommand(1);

  std::string check_deck;
  std::vector<std::string> check_sets;
  auto* check = app.add_subcommand("check", "validate a deck and print its derived numbers");
  check->add_option("deck", check_deck, "deck file (TOML)")->required();
  check->add_option("--set", check_sets, "override a deck key: section.key=value (repeatable)");
  std::string check_write;
  check->add_option("--write-resolved", check_write,
                    "also write the resolved deck (defaults filled in, overrides applied) to this "
                    "new file");

  std::string keys_table;
  bool keys_markdown = false, keys_list = false;
  auto* keys = app.add_subcommand("keys", "list every deck key: type, default and meaning");
  keys->add_option("table", keys_table,
                   "only this table: a section (contact, contact.rolling, feed ...) or a wall "
                   "type (wall:cone)");
  keys->add_flag("--markdown", keys_markdown, "as the Markdown tables of docs/deck-reference.md");
  keys->add_flag("--tables", keys_list, "list the table names");

  segdem::RunOptions run_opt;
  auto* run = app.add_subcommand("run", "run a deck (under mpirun for several ranks)");
  run->add_option("deck", run_opt.deck, "deck file (TOML)")->required();
  auto* out = run->add_option("--out", run_opt.out_dir, "output directory (must not exist)");
  auto* resume = run->add_option("--resume", run_opt.resume_dir,
                                 "continue the run in DIR from its newest checkpoint");
  out->excludes(resume);
  run->add_option("--allow-deck-change", run_opt.allow_deck_change,
                  "with --resume: a deck key that may differ from the checkpoint's (repeatable)");
  run->add_option("--walltime", run_opt.walltime,
                  "wall-time budget (3600, 90m, 1:30:00): checkpoint and exit 0 before it ends");
  run->add_option("--set", run_opt.overrides,
                  "override a deck key: section.key=value (repeatable)");
  run->add_flag("--overwrite", run_opt.overwrite, "write into an existing output directory");
  run->add_flag("--report-memory", run_opt.report_memory,
                "print every rank's peak resident set (VmHWM) after loading a checkpoint and at "
                "the end (without it: the largest and smallest at the end)");
  run->add_option("--pair-kernel", run_opt.pair_kernel,
                  "pair pass: auto (SIMD where the CPU allows it), simd or scalar; all give "
                  "bitwise the same results")
      ->check(CLI::IsMember({"auto", "simd", "scalar"}));

  int code = 0;
  try {
    // CLI11 says "A subcommand is required" for a mistyped one: name it and the known ones.
    if (argc > 1 && argv[1][0] != '-') {
      std::string known;
      bool found = false;
      for (const CLI::App* sub : app.get_subcommands({})) {
        known += (known.empty() ? "" : ", ") + sub->get_name();
        found = found || sub->get_name() == argv[1];
      }
      if (!found)
        throw CLI::ValidationError("unknown command '" + std::string(argv[1]) +
                                   "': expected one of " + known);
    }
    app.parse(argc, argv);
    if (*check) code = segdem::check_command(check_deck, check_sets, check_write);
    if (*keys) code = segdem::keys_command(keys_table, keys_markdown, keys_list);
    if (*run && run_opt.out_dir.empty() && run_opt.resume_dir.empty())
      throw CLI::ValidationError("run",
                                 "needs --out DIR (a new run) or --resume DIR (continue one)");
    if (*run) code = segdem::run_command(run_opt);
  } catch (const CLI::ParseError& e) {
    int rank = 0;
    MPI_Comm_rank(MPI_COMM_WORLD, &rank);
    code = rank == 0 ? segdem::command_line_exit(app, e) : (e.get_exit_code() == 0 ? 0 : 2);
  }
  MPI_Finalize();
  return code;
}

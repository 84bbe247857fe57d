// [init] from: start from a saved state. The path is taken from the deck's directory (from the
// current directory when it comes from --set); the file is read and checked here, in io/, into
// Scene::init, so the engine never sees HDF5.
#include "deck_geometry.hpp"
#include "segdem/io/init_state.hpp"

#include <filesystem>

namespace segdem::deck {

namespace {

namespace fs = std::filesystem;

bool set_on_command_line(const Context& ctx) {
  for (const Override& o : ctx.overrides())
    if (o.key == "init.from") return true;
  return false;
}

} // namespace

void read_init(const Table& root, Scene& s) {
  if (!root.has("init")) return; // no [init]: start empty
  const Table t = section(root, "init", section_keys("init"));
  InitSpec& init = s.init;
  init.from = t.text("from", "path of a saved segdem state: final.h5, snap_NNNNNN.h5 or "
                             "checkpoint_a.h5, relative to the deck's directory");
  if (init.from.empty())
    t.fail_value("from", "expected a path to a final.h5, snapshot or checkpoint");
  const bool from_cli = set_on_command_line(t.context());
  const fs::path base =
      from_cli ? fs::current_path() : fs::absolute(fs::path(t.context().file())).parent_path();
  const fs::path given(init.from);
  const fs::path path = (given.is_absolute() ? given : base / given).lexically_normal();
  const std::string relative_to =
      given.is_absolute() ? ""
      : from_cli ? " (a relative path given with --set is taken from the current directory)"
                 : " (a relative path is taken from the deck's directory " + base.string() + ")";
  std::error_code ec;
  if (!fs::is_regular_file(path, ec))
    t.fail_value("from", "no such file " + path.string() + relative_to +
                             ": expected a saved segdem state (final.h5, snap_NNNNNN.h5 or "
                             "checkpoint_a.h5)");
  try {
    InitSpec loaded = read_init_state(path.string(), s);
    loaded.from = init.from;
    init = std::move(loaded);
  } catch (const std::exception& e) {
    fail(t.quoted("from") + ": " + e.what());
  }
  init.enabled = true;
  if (t.has("sha256")) {
    const std::string pinned = t.text("sha256", "SHA-256 of the init file (64 hex digits)");
    if (pinned != init.sha256)
      t.fail_value("sha256", "the file " + path.string() + " has SHA-256 " + init.sha256 +
                                 ": expected the file the deck was written for (remove "
                                 "init.sha256 to accept this file)");
  }
}

} // namespace segdem::deck

#include "segdem/app/commands.hpp"
#include "segdem/io/deck.hpp"
#include "segdem/parallel/comm.hpp"

#include <filesystem>
#include <fstream>
#include <iostream>

namespace segdem {

namespace {

// The resolved deck to a new file (never replacing one), complete or not at all.
bool write_resolved_deck(const Scene& scene, const std::string& path) {
  namespace fs = std::filesystem;
  std::error_code ec;
  if (fs::exists(path, ec)) {
    std::cerr << "error: --write-resolved '" << path << "' exists; it is not replaced\n";
    return false;
  }
  const std::string part = path + ".part";
  {
    std::ofstream out(part);
    out << scene.resolved_toml;
    out.close();
    if (!out) {
      fs::remove(part, ec);
      std::cerr << "error: --write-resolved: cannot write '" << path << "'\n";
      return false;
    }
  }
  fs::rename(part, path, ec);
  if (ec) {
    std::cerr << "error: --write-resolved: cannot create '" << path << "': " << ec.message()
              << "\n";
    return false;
  }
  return true;
}

} // namespace

int check_command(const std::string& deck, const std::vector<std::string>& overrides,
                  const std::string& write_resolved) {
  const Comm comm;
  try {
    const Scene scene = read_deck(deck, overrides);
    if (comm.is_root()) {
      for (const std::string& w : scene.warnings) std::cerr << "warning: " << w << "\n";
      std::cout << derived_report(scene) << "deck OK: " << deck << "\n";
      if (!write_resolved.empty()) {
        if (!write_resolved_deck(scene, write_resolved)) return 1;
        std::cout << "resolved deck written: " << write_resolved << "\n";
      }
    }
    return 0;
  } catch (const DeckError& e) {
    if (comm.is_root()) std::cerr << "error: " << e.what() << "\n";
    return 2;
  }
}

} // namespace segdem

#include "segdem/app/commands.hpp"
#include "segdem/io/deck.hpp"
#include "segdem/parallel/comm.hpp"

#include <iostream>

namespace segdem {

int check_command(const std::string& deck, const std::vector<std::string>& overrides) {
  const Comm comm;
  try {
    const Scene scene = read_deck(deck, overrides);
    if (comm.is_root()) {
      for (const std::string& w : scene.warnings) std::cerr << "warning: " << w << "\n";
      std::cout << derived_report(scene) << "deck OK: " << deck << "\n";
    }
    return 0;
  } catch (const DeckError& e) {
    if (comm.is_root()) std::cerr << "error: " << e.what() << "\n";
    return 2;
  }
}

} // namespace segdem

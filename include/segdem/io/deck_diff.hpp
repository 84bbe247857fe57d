// Differences between two resolved decks, key by key, for refusing a resume whose deck changed.
#pragma once

#include <string>
#include <vector>

namespace segdem {

// One line per differing key ("contact.mu_pp: 0.6 in the checkpoint, 0.4 in the deck"), except
// keys starting with one of `allowed` (dotted prefixes such as "time.duration" or "output").
std::vector<std::string> deck_differences(const std::string& checkpoint_toml,
                                          const std::string& deck_toml,
                                          const std::vector<std::string>& allowed);

} // namespace segdem

// Comparing resolved decks: key-by-key differences (to refuse a resume whose physics changed)
// and a fingerprint of the physics (to tell which snapshots belong to one run).
#pragma once

#include <string>
#include <vector>

namespace segdem {

// One line per differing key ("contact.mu_pp: 0.6 in the checkpoint, 0.4 in the deck"), except
// keys starting with one of `allowed` (dotted prefixes such as "time.duration" or "output").
std::vector<std::string> deck_differences(const std::string& checkpoint_toml,
                                          const std::string& deck_toml,
                                          const std::vector<std::string>& allowed);

// Deck keys that may change on --resume: they do not change the physics ("time.duration",
// "output", "checkpoint", "init.from", "balance"; init.sha256 is physics). From the deck schema.
const std::vector<std::string>& non_physics_keys();

// SHA-256 of the physics of a resolved deck: every key except non_physics_keys(), comments and
// layout ignored. Snapshots and checkpoints of one run (also across resumes with a new
// duration or output interval) share it; stored as deck_sha256.
std::string physics_fingerprint(const std::string& resolved_toml);

// In a run directory: the record of deliberate deck changes (a resume with --allow-deck-change),
// one [[change]] per resume: step, from_deck_sha256, to_deck_sha256, allowed, differences.
// segdem-merge accepts a change of deck_sha256 between snapshots only when it is recorded here.
inline constexpr const char* kDeckChangesFile = "deck_changes.toml";

} // namespace segdem

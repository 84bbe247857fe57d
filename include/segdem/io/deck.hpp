// Reading and validating a TOML deck into a Scene. The whole deck is checked before any particle
// exists; every problem is reported as "file:line:column: key: value: what was expected".
#pragma once

#include "segdem/scene.hpp"

#include <stdexcept>
#include <string>
#include <vector>

namespace segdem {

// Thrown for any bad deck or override; what() is the complete user-facing message.
class DeckError : public std::runtime_error {
public:
  using std::runtime_error::runtime_error;
};

// Parses `path`, applies `overrides` ("section.key=value", as given to --set, validated exactly
// like deck keys), fills defaults, validates and resolves derived values (dt = "auto").
Scene read_deck(const std::string& path, const std::vector<std::string>& overrides = {});

// Same, from text already in memory (`name` is used in messages as the file name).
Scene parse_deck(const std::string& text, const std::string& name,
                 const std::vector<std::string>& overrides = {});

// The deck a state file stores (its resolved deck), read without its [init] table: tools that
// analyse a saved state are given the state itself, and the file [init] named may be gone.
Scene parse_stored_deck(const std::string& text, const std::string& name);

// The derived numbers printed by `segdem check`: particle counts per species, masses, R*, m*,
// E* per pair, rolling lengths used, Rayleigh time, dt/t_R, steps per small-small contact at the
// expected impact speed, estimated particle-steps.
std::string derived_report(const Scene& scene);
// The normal impact speed the report assumes: a particle from the feed (else the pack, else the
// highest explicit particle) falling to the lowest wall point; 1 m/s when nothing falls.
double expected_impact_speed(const Scene& scene);

// Every deck key with its type, default and meaning, from the deck schema: all tables, or the
// one named ("contact", "wall:cone"; deck_reference_tables() lists them), as plain text or as
// the Markdown tables of docs/deck-reference.md. An unknown table is a DeckError.
std::string deck_reference(const std::string& table, bool as_markdown);
std::vector<std::string> deck_reference_tables();

} // namespace segdem

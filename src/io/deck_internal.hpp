// The steps of reading a deck, shared between the files of src/io (private).
#pragma once

#include "deck_table.hpp"
#include "segdem/materials.hpp"

#include <string>
#include <toml++/toml.h>
#include <vector>

namespace segdem::deck {

// Applies each "key=value" override to the parsed deck before validation, recording it in
// `ctx`. The key must be one the deck format knows; the value is read as TOML, or as a string
// when it is not valid TOML (so --set contact.rolling.model=off works unquoted).
void apply_overrides(Context& ctx, toml::table& root, const std::vector<std::string>& overrides);

// Validates the parsed deck and builds the Scene (without source_path and resolved_toml).
Scene build_scene(const Context& ctx, const toml::table& root);

// The deck with every default filled in, in a fixed key order, headed by comments naming the
// source and the overrides. Parsing it again gives the same Scene.
std::string resolved_toml(const Scene& scene, const Context& ctx);

// The species with the smallest Rayleigh time, which sets the time-step scale.
int stiffest_species(const MaterialTable& materials);

} // namespace segdem::deck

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

// A contact type of the scene: a species pair or a species with the walls. Wall constants are
// the MaterialTable's, so a rigid wall (twice the E*) has its own, shorter contact.
struct ContactType {
  std::string label;
  const PairConstants* constants;
  double d_small; // the smaller diameter involved
  bool wall;
};
std::vector<ContactType> contact_types(const Scene& s, const MaterialTable& m);

// The expected normal impact speed of the scene (the feed, pack or highest particle falling to
// the lowest wall point), and how it was estimated; 1 m/s when nothing falls.
struct ImpactEstimate {
  double speed = 1;
  std::string how;
};
ImpactEstimate impact_estimate(const Scene& s);

// Fewer undamped Hertz steps per contact than this at the impact speed is warned about: the
// restitution, contact time and energy loss of such impacts are off by several per cent
// (physics.md 2 and 8.3).
inline constexpr double kMinStepsPerContact = 10;
struct ShortContact {
  std::string label;
  double t_c;   // undamped Hertz contact time at the impact speed, s
  double steps; // t_c / dt
};
// The contact types (walls only when the scene has walls) below kMinStepsPerContact steps.
std::vector<ShortContact> short_contacts(const Scene& s, const MaterialTable& m, double speed);

} // namespace segdem::deck

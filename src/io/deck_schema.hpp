// The deck format in one place: the keys every table accepts and the names of every choice.
// The reader, the --set overrides and the resolved-deck writer all use these lists, so a key
// cannot be accepted by one and unknown to another. docs/deck-reference.md describes each key.
#pragma once

#include "segdem/scene.hpp"

#include <array>
#include <optional>
#include <span>
#include <string_view>

namespace segdem::deck {

using Keys = std::span<const std::string_view>;

// Top-level sections. The ones in kArraySections are arrays of tables, written [[name]].
inline constexpr std::string_view kRootKeys[]{
    "run",  "domain",   "gravity", "species",  "contact", "wall",       "feed",   "pack",
    "init", "particle", "time",    "neighbor", "output",  "checkpoint", "balance"};
inline constexpr std::string_view kArraySections[]{"species", "wall", "particle"};

inline constexpr std::string_view kRunKeys[]{"name", "seed"};
inline constexpr std::string_view kDomainKeys[]{"lo", "hi"};
inline constexpr std::string_view kGravityKeys[]{"g"};
inline constexpr std::string_view kSpeciesKeys[]{
    "name", "diameter", "density", "youngs_modulus", "poisson_ratio", "feed_fraction"};
// "rolling" is the [contact.rolling] sub-table.
inline constexpr std::string_view kContactKeys[]{
    "normal", "cn",    "damping_root",    "clamp_normal",    "tangential",    "ct",
    "mu_pp",  "mu_pw", "rescale_history", "friction_normal", "wall_material", "wall_arm",
    "rolling"};
inline constexpr std::string_view kRollingKeys[]{"model",     "coefficient_pp", "coefficient_pw",
                                                 "pair_rule", "normal_force",   "remove_twist"};
inline constexpr std::string_view kPlaneKeys[]{"name",   "type",         "point",
                                               "normal", "inner_radius", "outer_radius"};
inline constexpr std::string_view kConeKeys[]{
    "name", "type", "bottom_center", "axis", "bottom_radius", "top_radius", "height"};
inline constexpr std::string_view kCylinderKeys[]{"name", "type",   "bottom_center",
                                                  "axis", "radius", "height"};
inline constexpr std::string_view kAnyWallKeys[]{
    "name",          "type", "point",         "normal",     "inner_radius", "outer_radius",
    "bottom_center", "axis", "bottom_radius", "top_radius", "radius",       "height"};
inline constexpr std::string_view kCircleFeedKeys[]{
    "shape",      "center",   "diameter",     "region_height", "mass_rate",   "velocity",
    "start_time", "interval", "target_count", "target_mass",   "max_attempts"};
inline constexpr std::string_view kSlotFeedKeys[]{
    "shape",    "center",     "length",   "width",        "region_height", "mass_rate",
    "velocity", "start_time", "interval", "target_count", "target_mass",   "max_attempts"};
inline constexpr std::string_view kAnyFeedKeys[]{
    "shape",         "center",      "diameter",    "length",     "width",
    "region_height", "mass_rate",   "velocity",    "start_time", "interval",
    "target_count",  "target_mass", "max_attempts"};
inline constexpr std::string_view kPackKeys[]{"count", "lo", "hi", "max_attempts", "velocity"};
inline constexpr std::string_view kInitKeys[]{"from", "sha256"};
inline constexpr std::string_view kParticleKeys[]{"species", "position", "velocity", "omega",
                                                  "allow_overlap"};
inline constexpr std::string_view kTimeKeys[]{"dt", "rayleigh_fraction", "duration",
                                              "allow_large_dt"};
inline constexpr std::string_view kNeighborKeys[]{"skin", "cell_size"};
inline constexpr std::string_view kOutputKeys[]{"progress_interval", "final_state",
                                                "snapshot_interval", "snapshot_forces"};
inline constexpr std::string_view kCheckpointKeys[]{"interval", "wall_interval"};
inline constexpr std::string_view kBalanceKeys[]{"method", "threshold", "check_every",
                                                 "min_interval", "cost_check"};

// A named value of an enumerated key.
template <class E>
struct Choice {
  std::string_view name;
  E value;
};

inline constexpr std::array<Choice<NormalModel>, 2> kNormalModels{
    {{"hertz_damped", NormalModel::HertzDamped}, {"hertz", NormalModel::Hertz}}};
inline constexpr std::array<Choice<TangentialModel>, 3> kTangentialModels{
    {{"mindlin", TangentialModel::Mindlin},
     {"linear", TangentialModel::Linear},
     {"off", TangentialModel::Off}}};
inline constexpr std::array<Choice<FrictionNormal>, 2> kFrictionNormals{
    {{"elastic", FrictionNormal::Elastic}, {"clamped", FrictionNormal::Clamped}}};
inline constexpr std::array<Choice<WallMaterial>, 2> kWallMaterials{
    {{"same", WallMaterial::SameAsParticles}, {"rigid", WallMaterial::Rigid}}};
inline constexpr std::array<Choice<WallArm>, 3> kWallArms{
    {{"material", WallArm::Material},
     {"r_minus_delta", WallArm::RMinusDelta},
     {"r_minus_half_delta", WallArm::RMinusHalfDelta}}};
inline constexpr std::array<Choice<RollingModel>, 2> kRollingModels{
    {{"constant_torque", RollingModel::ConstantTorque}, {"off", RollingModel::Off}}};
inline constexpr std::array<Choice<RollingPairRule>, 2> kRollingPairRules{
    {{"reduced_diameter", RollingPairRule::ReducedDiameter},
     {"mean_diameter", RollingPairRule::MeanDiameter}}};
inline constexpr std::array<Choice<BalanceMethod>, 3> kBalanceMethods{
    {{"static", BalanceMethod::Static},
     {"sfc", BalanceMethod::Sfc},
     {"metis", BalanceMethod::Metis}}};
inline constexpr std::array<Choice<InletShape>, 2> kInletShapes{
    {{"circle", InletShape::Circle}, {"slot", InletShape::Slot}}};

enum class WallType { Plane, Cone, Cylinder };
inline constexpr std::array<Choice<WallType>, 3> kWallTypes{
    {{"plane", WallType::Plane}, {"cone", WallType::Cone}, {"cylinder", WallType::Cylinder}}};

// The keys of one wall type, or the union over all types (for a wall whose type is unknown).
inline Keys wall_keys(std::optional<WallType> type) {
  if (!type) return kAnyWallKeys;
  switch (*type) {
  case WallType::Plane:
    return kPlaneKeys;
  case WallType::Cone:
    return kConeKeys;
  case WallType::Cylinder:
    return kCylinderKeys;
  }
  return kAnyWallKeys;
}

// The keys of one feed shape, or the union over both shapes.
inline Keys feed_keys(std::optional<InletShape> shape) {
  if (!shape) return kAnyFeedKeys;
  return *shape == InletShape::Circle ? Keys(kCircleFeedKeys) : Keys(kSlotFeedKeys);
}

// The keys of a section ("" is the root, "contact.rolling" the rolling sub-table); walls and the
// feed give the union over their types. Empty for a name that is not a section.
inline Keys section_keys(std::string_view section) {
  struct Entry {
    std::string_view name;
    Keys keys;
  };
  const Entry entries[]{{"", kRootKeys},
                        {"run", kRunKeys},
                        {"domain", kDomainKeys},
                        {"gravity", kGravityKeys},
                        {"species", kSpeciesKeys},
                        {"contact", kContactKeys},
                        {"contact.rolling", kRollingKeys},
                        {"wall", kAnyWallKeys},
                        {"feed", kAnyFeedKeys},
                        {"pack", kPackKeys},
                        {"init", kInitKeys},
                        {"particle", kParticleKeys},
                        {"time", kTimeKeys},
                        {"neighbor", kNeighborKeys},
                        {"output", kOutputKeys},
                        {"checkpoint", kCheckpointKeys},
                        {"balance", kBalanceKeys}};
  for (const Entry& e : entries)
    if (e.name == section) return e.keys;
  return {};
}

inline bool is_array_section(std::string_view name) {
  for (std::string_view a : kArraySections)
    if (a == name) return true;
  return false;
}

// The name of an enumerated value, as written in the deck.
template <class E, std::size_t N>
constexpr std::string_view name_of(const std::array<Choice<E>, N>& choices, E value) {
  for (const Choice<E>& c : choices)
    if (c.value == value) return c.name;
  return {};
}

// The value named `name`, if any.
template <class E, std::size_t N>
constexpr std::optional<E> value_of(const std::array<Choice<E>, N>& choices,
                                    std::string_view name) {
  for (const Choice<E>& c : choices)
    if (c.name == name) return c.value;
  return std::nullopt;
}

} // namespace segdem::deck

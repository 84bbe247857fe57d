// The deck format seen from outside the reader: the sections, the keys each accepts (declared
// once, in deck_keys.cpp) and the names of every choice. The reader, the --set overrides, the
// resolved-deck writer, the physics fingerprint and the tables of docs/deck-reference.md
// (`segdem keys --markdown`) all come from the same declarations, so a key cannot be accepted
// by one and unknown to another.
#pragma once

#include "segdem/scene.hpp"

#include <array>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

namespace segdem::deck {

using Keys = std::span<const std::string_view>;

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
inline constexpr std::array<Choice<FeedPlacement>, 2> kFeedPlacements{
    {{"whole_sphere", FeedPlacement::WholeSphere}, {"center", FeedPlacement::Center}}};
inline constexpr std::array<Choice<FeedOrder>, 2> kFeedOrders{
    {{"largest_first", FeedOrder::LargestFirst}, {"interleaved", FeedOrder::Interleaved}}};
inline constexpr std::array<Choice<InletShape>, 2> kInletShapes{
    {{"circle", InletShape::Circle}, {"slot", InletShape::Slot}}};

enum class WallType { Plane, Cone, Cylinder };
inline constexpr std::array<Choice<WallType>, 3> kWallTypes{
    {{"plane", WallType::Plane}, {"cone", WallType::Cone}, {"cylinder", WallType::Cylinder}}};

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

// What the docs, the --set checks and the fingerprint know of a key.
struct KeyInfo {
  std::string_view name;
  std::string type;      // the reference's type column: "0 ≤ cn ≤ 1", "vector"
  std::string fallback;  // its default column: "`0.3`", "*required*"
  std::string doc;       // its meaning column
  bool physics = true;   // part of the physics fingerprint (a resume refuses a change)
  std::string_view only; // the wall types or feed shapes that have it ("cone cylinder"); "": all
  bool derived = false;  // the default follows from other keys (fallback says how)
  bool has(std::string_view variant) const; // whether a table of this type or shape has the key
};

// A section: a table ("contact", "contact.rolling") or an array of tables ("species").
struct SectionInfo {
  std::string_view path;
  bool array = false;
  std::vector<KeyInfo> keys;           // in the order of the reader and the resolved deck
  std::vector<std::string_view> names; // the key names, then the sub-sections' (the keys checked)
};

// Every section, in the order of the deck reference and the resolved deck (deck_keys.cpp).
const std::vector<SectionInfo>& sections();
// The section at `path`, or nullptr.
const SectionInfo* find_section(std::string_view path);

// The keys of a section ("" is the root, whose keys are the top-level sections;
// "contact.rolling" the rolling sub-table); walls and the feed give the union over their types.
// Empty for a name that is not a section.
Keys section_keys(std::string_view section);
// The keys of one wall type, or the union over all types (for a wall whose type is unknown).
Keys wall_keys(std::optional<WallType> type);
// The keys of one feed shape, or the union over both shapes.
Keys feed_keys(std::optional<InletShape> shape);
bool is_array_section(std::string_view name);
// The dotted keys outside the physics fingerprint ("time.duration", "output.final_state", ...).
const std::vector<std::string>& non_physics_keys();

} // namespace segdem::deck

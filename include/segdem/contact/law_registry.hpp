// The one list of supported contact-law combinations. The scene's choice becomes one
// alternative of AnyContactLaw at set-up; the force pass visits the variant once per pass,
// never per contact. An unsupported combination is an error, never a slow fallback.
#pragma once

#include "segdem/contact/contact_law.hpp"
#include "segdem/scene.hpp"

#include <algorithm>
#include <string>
#include <variant>

namespace segdem {

using LawHertzElastic = ContactLaw<NormalHertzPolicy, TangentialOffPolicy, RollingOffPolicy>;
using LawHertzDamped = ContactLaw<NormalHertzDampedPolicy, TangentialOffPolicy, RollingOffPolicy>;
using LawHertzMindlin = ContactLaw<NormalHertzPolicy, TangentialMindlinPolicy, RollingOffPolicy>;
using LawHertzMindlinRolling =
    ContactLaw<NormalHertzPolicy, TangentialMindlinPolicy, RollingConstantTorquePolicy>;
using LawDampedMindlin =
    ContactLaw<NormalHertzDampedPolicy, TangentialMindlinPolicy, RollingOffPolicy>;
using LawDampedMindlinRolling = // the paper's Table 1
    ContactLaw<NormalHertzDampedPolicy, TangentialMindlinPolicy, RollingConstantTorquePolicy>;
// The linear history spring of most DEM codes in place of Mindlin's (Table B of
// docs/accuracy-vs-cost.md).
using LawHertzLinear = ContactLaw<NormalHertzPolicy, TangentialLinearPolicy, RollingOffPolicy>;
using LawHertzLinearRolling =
    ContactLaw<NormalHertzPolicy, TangentialLinearPolicy, RollingConstantTorquePolicy>;
using LawDampedLinear =
    ContactLaw<NormalHertzDampedPolicy, TangentialLinearPolicy, RollingOffPolicy>;
using LawDampedLinearRolling =
    ContactLaw<NormalHertzDampedPolicy, TangentialLinearPolicy, RollingConstantTorquePolicy>;

using AnyContactLaw =
    std::variant<LawHertzElastic, LawHertzDamped, LawHertzMindlin, LawHertzMindlinRolling,
                 LawDampedMindlin, LawDampedMindlinRolling, LawHertzLinear, LawHertzLinearRolling,
                 LawDampedLinear, LawDampedLinearRolling>;

namespace detail {
template <class V>
struct LawTraits;
template <class... L>
struct LawTraits<std::variant<L...>> {
  static constexpr int kMaxHistory = std::max({L::kHistory...});
};
} // namespace detail

// The widest history of any compiled law: the size of a history record.
inline constexpr int kMaxHistory = detail::LawTraits<AnyContactLaw>::kMaxHistory;
static_assert(kMaxHistory == LawDampedMindlinRolling::kHistory,
              "the paper's full law should be the widest; check a new law's history width");

// The scene's law. Throws std::invalid_argument with unsupported_law_message() when its
// combination of models is not in the list.
AnyContactLaw make_contact_law(const ContactSpec& spec);
// Whether the combination of models is one of AnyContactLaw's alternatives.
bool is_compiled_law(const ContactSpec& spec);
// "normal=hertz tangential=off rolling=off; ..." - every compiled combination, in list order.
std::string compiled_laws();
// Names the combination, why it is missing where that is known, and the compiled ones.
std::string unsupported_law_message(const ContactSpec& spec);
// "hertz_damped + mindlin + constant_torque", for logs.
std::string describe(const ContactSpec& spec);
int history_size(const AnyContactLaw& law);
// The ghost fields the chosen law reads (the union of its policies' declarations).
GhostFields ghost_fields(const AnyContactLaw& law);

} // namespace segdem

#include "segdem/contact/law_registry.hpp"

#include <optional>
#include <stdexcept>
#include <type_traits>
#include <utility>
#include <vector>

namespace segdem {

namespace {
const char* name(NormalModel m) {
  return m == NormalModel::Hertz ? "hertz" : "hertz_damped";
}
const char* name(TangentialModel m) {
  switch (m) {
  case TangentialModel::Off:
    return "off";
  case TangentialModel::Mindlin:
    return "mindlin";
  case TangentialModel::Linear:
    return "linear";
  }
  return "?";
}
const char* name(RollingModel m) {
  return m == RollingModel::Off ? "off" : "constant_torque";
}

template <class Law>
AnyContactLaw with_options(const ContactSpec& spec) {
  Law law;
  law.options.clamp_normal = spec.clamp_normal;
  law.options.rescale_history = spec.rescale_history;
  law.options.friction_uses_clamped = spec.friction_normal == FrictionNormal::Clamped;
  law.options.rolling_uses_clamped = spec.rolling_normal == FrictionNormal::Clamped;
  law.options.rolling_remove_twist = spec.rolling_remove_twist;
  return law;
}
} // namespace

std::string describe(const ContactSpec& spec) {
  return std::string("normal=") + name(spec.normal) + " tangential=" + name(spec.tangential) +
         " rolling=" + name(spec.rolling);
}

namespace {

// The models a compiled law implements, read off its policy types (a policy added to the list
// must be named here too, or this fails to compile rather than misfiling it).
template <class Law>
ContactSpec models_of() {
  using N = typename Law::NormalPolicy;
  using T = typename Law::TangentialPolicy;
  using R = typename Law::RollingPolicy;
  static_assert(std::is_same_v<N, NormalHertzPolicy> || std::is_same_v<N, NormalHertzDampedPolicy>,
                "models_of: name the new normal policy's NormalModel");
  static_assert(std::is_same_v<T, TangentialOffPolicy> ||
                    std::is_same_v<T, TangentialMindlinPolicy> ||
                    std::is_same_v<T, TangentialLinearPolicy>,
                "models_of: name the new tangential policy's TangentialModel");
  static_assert(std::is_same_v<R, RollingOffPolicy> ||
                    std::is_same_v<R, RollingConstantTorquePolicy>,
                "models_of: name the new rolling policy's RollingModel");
  ContactSpec s;
  s.normal = std::is_same_v<typename Law::NormalPolicy, NormalHertzDampedPolicy>
                 ? NormalModel::HertzDamped
                 : NormalModel::Hertz;
  s.tangential = std::is_same_v<T, TangentialMindlinPolicy>  ? TangentialModel::Mindlin
                 : std::is_same_v<T, TangentialLinearPolicy> ? TangentialModel::Linear
                                                             : TangentialModel::Off;
  s.rolling = std::is_same_v<typename Law::RollingPolicy, RollingConstantTorquePolicy>
                  ? RollingModel::ConstantTorque
                  : RollingModel::Off;
  return s;
}

template <class Law>
bool implements(const ContactSpec& spec) {
  const ContactSpec m = models_of<Law>();
  return m.normal == spec.normal && m.tangential == spec.tangential && m.rolling == spec.rolling;
}

// The alternative of AnyContactLaw whose models are the scene's, if there is one.
template <std::size_t... I>
std::optional<AnyContactLaw> pick(const ContactSpec& spec, std::index_sequence<I...>) {
  std::optional<AnyContactLaw> law;
  ((implements<std::variant_alternative_t<I, AnyContactLaw>>(spec) && !law
        ? void(law = with_options<std::variant_alternative_t<I, AnyContactLaw>>(spec))
        : void()),
   ...);
  return law;
}

template <std::size_t... I>
std::vector<ContactSpec> all_models(std::index_sequence<I...>) {
  return {models_of<std::variant_alternative_t<I, AnyContactLaw>>()...};
}

constexpr auto kLaws = std::make_index_sequence<std::variant_size_v<AnyContactLaw>>{};

} // namespace

bool is_compiled_law(const ContactSpec& spec) {
  return pick(spec, kLaws).has_value();
}

std::string compiled_laws() {
  std::string out;
  for (const ContactSpec& m : all_models(kLaws)) {
    if (!out.empty()) out += "; ";
    out += describe(m);
  }
  return out;
}

std::string unsupported_law_message(const ContactSpec& spec) {
  std::string why;
  if (spec.rolling != RollingModel::Off && spec.tangential == TangentialModel::Off)
    why = " (rolling friction needs tangential friction: set contact.tangential = \"mindlin\" "
          "(or \"linear\") or contact.rolling.model = \"off\")";
  return "the contact law " + describe(spec) + " is not one of the compiled laws" + why +
         "; compiled: " + compiled_laws();
}

AnyContactLaw make_contact_law(const ContactSpec& spec) {
  if (std::optional<AnyContactLaw> law = pick(spec, kLaws)) return *law;
  throw std::invalid_argument(unsupported_law_message(spec));
}

int history_size(const AnyContactLaw& law) {
  return std::visit([](const auto& l) { return std::decay_t<decltype(l)>::kHistory; }, law);
}

} // namespace segdem

namespace segdem {
GhostFields ghost_fields(const AnyContactLaw& law) {
  return std::visit([](const auto& l) { return std::decay_t<decltype(l)>::kGhostReads; }, law);
}
} // namespace segdem

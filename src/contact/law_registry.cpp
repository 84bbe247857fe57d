#include "segdem/contact/law_registry.hpp"

#include <stdexcept>

namespace segdem {

namespace {
const char* name(NormalModel m) {
  return m == NormalModel::Hertz ? "hertz" : "hertz_damped";
}
const char* name(TangentialModel m) {
  return m == TangentialModel::Off ? "off" : "mindlin";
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
  return law;
}
} // namespace

std::string describe(const ContactSpec& spec) {
  return std::string("normal=") + name(spec.normal) + " tangential=" + name(spec.tangential) +
         " rolling=" + name(spec.rolling);
}

AnyContactLaw make_contact_law(const ContactSpec& spec) {
  const bool damped = spec.normal == NormalModel::HertzDamped;
  const bool mindlin = spec.tangential == TangentialModel::Mindlin;
  const bool rolling = spec.rolling == RollingModel::ConstantTorque;
  if (!mindlin && !rolling) {
    return damped ? with_options<LawHertzDamped>(spec) : with_options<LawHertzElastic>(spec);
  }
  if (mindlin && !rolling) {
    return damped ? with_options<LawDampedMindlin>(spec) : with_options<LawHertzMindlin>(spec);
  }
  if (mindlin && rolling) {
    return damped ? with_options<LawDampedMindlinRolling>(spec)
                  : with_options<LawHertzMindlinRolling>(spec);
  }
  throw std::invalid_argument(
      "unsupported contact law combination (" + describe(spec) +
      "): rolling friction needs tangential friction; set "
      "contact.tangential = \"mindlin\" or contact.rolling.model = \"off\"");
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

#include "stickslip/proto/controller_names.hpp"

#include "stickslip/proto/rig_messages.hpp"

namespace stickslip::proto {

const std::vector<std::string>& controller_names() {
  static const std::vector<std::string> names = [] {
    std::vector<std::string> n;
    for (const ControllerKind k : kControllerKindValues) n.emplace_back(config_name(k));
    return n;
  }();
  return names;
}

int controller_kind(std::string_view name) noexcept {
  ControllerKind k{};
  return from_config_name(name, k) ? static_cast<int>(k) : -1;
}

const char* controller_name(int kind) noexcept {
  for (const ControllerKind k : kControllerKindValues)
    if (static_cast<int>(k) == kind) return config_name(k);
  return "?";
}

}  // namespace stickslip::proto

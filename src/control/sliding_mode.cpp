#include "legsync/control/sliding_mode.hpp"

namespace legsync {

std::string_view to_string(Switching switching) noexcept {
  switch (switching) {
    case Switching::sign:
      return "sign";
    case Switching::saturation:
      return "saturation";
    case Switching::tanh:
      return "tanh";
  }
  return "?";
}

std::string_view to_string(GainType gain) noexcept {
  switch (gain) {
    case GainType::regressor:
      return "regressor";
    case GainType::constant:
      return "constant";
  }
  return "?";
}

}  // namespace legsync

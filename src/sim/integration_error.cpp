#include "legsync/sim/integration_error.hpp"

#include <sstream>

namespace legsync {

std::string describe_state(double time, const double* state, int size) {
  std::ostringstream out;
  out.precision(10);
  out << "at t = " << time << " s, state [";
  for (int i = 0; i < size; ++i) out << (i ? ", " : "") << state[i];
  out << "]";
  return out.str();
}

}  // namespace legsync

#include "core/random.h"

#include <sstream>
#include <stdexcept>

namespace affctx {

std::string Rng::state() const {
  std::ostringstream os;
  os << engine_;
  return os.str();
}

void Rng::set_state(const std::string& state) {
  std::istringstream is(state);
  std::mt19937_64 restored;
  is >> restored;
  if (is.fail()) throw std::invalid_argument("Rng::set_state: not a valid random-engine state");
  engine_ = restored;
}

}  // namespace affctx

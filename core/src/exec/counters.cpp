#include "geosph/core/exec/counters.hpp"

namespace geosph::exec::detail {

Counters& counters() {
  static Counters c;
  return c;
}

}  // namespace geosph::exec::detail

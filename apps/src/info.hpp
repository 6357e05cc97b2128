#pragma once
#include <ostream>

namespace geosph::app {
/// `geosph info`: version, build, backends, devices, dependency versions.
void print_info(std::ostream& os);
}  // namespace geosph::app

#include "core/base/surface_class.hpp"

namespace roughscan::core {

std::string_view SurfaceClassName(SurfaceClass c) {
  // A value cast from a byte outside the table reads as unknown.
  if (static_cast<std::size_t>(c) >= kSurfaceClassNames.size()) c = SurfaceClass::kUnknown;
  return ChoiceName(c);
}

std::optional<SurfaceClass> ParseSurfaceClass(std::string_view name) {
  return ParseChoice<SurfaceClass>(name);
}

}  // namespace roughscan::core

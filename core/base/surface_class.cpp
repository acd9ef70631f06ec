#include "core/base/surface_class.hpp"

namespace roughscan::core {

namespace {
constexpr std::array<std::string_view, kSurfaceClassCount> kNames = {
    "unknown", "smooth", "dirt", "grass", "mulch", "gravel", "coarse_gravel", "rough_paper"};
}  // namespace

std::string_view SurfaceClassName(SurfaceClass c) {
  const auto i = static_cast<std::size_t>(c);
  return i < kNames.size() ? kNames[i] : kNames[0];
}

std::optional<SurfaceClass> ParseSurfaceClass(std::string_view name) {
  for (std::size_t i = 0; i < kNames.size(); ++i)
    if (kNames[i] == name) return static_cast<SurfaceClass>(i);
  return std::nullopt;
}

}  // namespace roughscan::core

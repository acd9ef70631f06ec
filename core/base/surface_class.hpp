// The surface classes of the paper's Fig. 3 (docs/design.md §7 `terrain.base.type`).
#pragma once

#include <array>
#include <cstdint>
#include <optional>
#include <string_view>

#include "core/base/choice.hpp"

namespace roughscan::core {

enum class SurfaceClass : std::uint8_t {
  kUnknown = 0,
  kSmooth,
  kDirt,
  kGrass,
  kMulch,
  kGravel,
  kCoarseGravel,
  kRoughPaper,
};

inline constexpr int kSurfaceClassCount = 8;  // including kUnknown

// Scenario / report spelling: "smooth", "dirt", ..., "unknown".
inline constexpr ChoiceTable<SurfaceClass, kSurfaceClassCount> kSurfaceClassNames{
    {{SurfaceClass::kUnknown, "unknown"},
     {SurfaceClass::kSmooth, "smooth"},
     {SurfaceClass::kDirt, "dirt"},
     {SurfaceClass::kGrass, "grass"},
     {SurfaceClass::kMulch, "mulch"},
     {SurfaceClass::kGravel, "gravel"},
     {SurfaceClass::kCoarseGravel, "coarse_gravel"},
     {SurfaceClass::kRoughPaper, "rough_paper"}}};
constexpr const auto& ChoiceNames(SurfaceClass) { return kSurfaceClassNames; }

// The table's spelling ("unknown" for a value outside it) and its inverse.
std::string_view SurfaceClassName(SurfaceClass c);
std::optional<SurfaceClass> ParseSurfaceClass(std::string_view name);

// The seven measurable classes in the paper's order.
inline constexpr std::array<SurfaceClass, 7> kMeasurableClasses = {
    SurfaceClass::kSmooth,    SurfaceClass::kDirt,   SurfaceClass::kGrass,
    SurfaceClass::kMulch,     SurfaceClass::kGravel, SurfaceClass::kCoarseGravel,
    SurfaceClass::kRoughPaper};

}  // namespace roughscan::core

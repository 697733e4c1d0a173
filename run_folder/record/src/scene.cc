#include "refshape/run_folder/scene.h"

#include <array>
#include <utility>

namespace refshape::run_folder {
namespace {

constexpr std::array<std::pair<Visual::Type, std::string_view>, 5> kVisualTypes{{
    {Visual::Type::kMesh, "mesh"},
    {Visual::Type::kBox, "box"},
    {Visual::Type::kSphere, "sphere"},
    {Visual::Type::kCylinder, "cylinder"},
    {Visual::Type::kCapsule, "capsule"},
}};

}  // namespace

std::string_view VisualTypeName(Visual::Type type) noexcept {
  for (const auto& [t, name] : kVisualTypes)
    if (t == type) return name;
  return "unknown";
}

std::optional<Visual::Type> ParseVisualType(std::string_view name) noexcept {
  for (const auto& [t, n] : kVisualTypes)
    if (n == name) return t;
  return std::nullopt;
}

}  // namespace refshape::run_folder

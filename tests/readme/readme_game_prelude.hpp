#pragma once
// What the README's "In a game" snippet takes from the game around it: a skeleton type, the frame's
// pose buffers and a logger. check_readme_snippet.cmake pastes the snippet into a function after this.
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include <eemc/core/math.hpp>

#include "support/engine_rig.hpp"

namespace game {

using MySkeleton = eemc::test::EngineRig;

inline int log(std::string_view message) { return static_cast<int>(message.size()); }

struct Frame {
  std::span<const eemc::Vec3> baselineTranslations;
  std::span<const eemc::Quat> baselineRotations;
  std::span<eemc::Vec3> editedTranslations;
  std::span<eemc::Quat> editedRotations;
  double dt = 1.0 / 60.0;
};

}  // namespace game

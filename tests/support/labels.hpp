#pragma once
// A label's index in kEmotionLabels by key; the test stops on an unknown key.
#include <cstddef>
#include <optional>
#include <string_view>

#include <catch2/catch.hpp>

#include <eemc/models/emotion_labels.hpp>

namespace eemc::test {

inline std::size_t labelIndex(std::string_view key) {
  const std::optional<std::size_t> l = emotionLabelIndex(key);
  INFO("label " << key);
  REQUIRE(l);
  return *l;
}

}  // namespace eemc::test

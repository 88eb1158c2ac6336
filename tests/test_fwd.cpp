#include <eemc/fwd.hpp>

#include <memory>
#include <type_traits>

#include <catch2/catch.hpp>

#include <eemc/eemc.hpp>

namespace {
// What a game's component header writes with fwd.hpp alone: pointers and references to the types.
struct CharacterComponent {
  std::shared_ptr<const eemc::ModelBundle> models;
  eemc::EmotionController<eemc::Skeleton>* controller = nullptr;
  const eemc::Classification* lastReading = nullptr;
};
}  // namespace

TEST_CASE("Forward declarations name the library's own types", "[fwd]") {
  // Redeclaring a type with another kind (struct vs class) or template head would not compile with the
  // full definitions included after fwd.hpp; these checks make sure each name is the complete type.
  STATIC_REQUIRE(std::is_class_v<eemc::Pad>);
  STATIC_REQUIRE(std::is_class_v<eemc::ControllerSettings>);
  STATIC_REQUIRE(std::is_class_v<eemc::EmotionController<eemc::Skeleton>>);
  STATIC_REQUIRE(std::is_class_v<eemc::Result<int>>);
  CharacterComponent c;
  CHECK(c.controller == nullptr);
  CHECK(c.models == nullptr);
}

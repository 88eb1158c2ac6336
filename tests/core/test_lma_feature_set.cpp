// The 25 LMA features: their names (the CSV header and the models' feature names) and the enum that
// names them in code.
#include <cctype>
#include <set>
#include <string>

#include <catch2/catch.hpp>

#include <eemc/core/lma_feature_set.hpp>

using namespace eemc;

TEST_CASE("LMA feature set: 25 distinct snake_case names, version lma-v1", "[lma]") {
  CHECK(kLmaFeatureSetVersion == "lma-v1");
  std::set<std::string_view> names(kLmaFeatureNames.begin(), kLmaFeatureNames.end());
  CHECK(names.size() == kLmaFeatureCount);
  for (std::string_view n : kLmaFeatureNames) {
    INFO(n);
    CHECK(!n.empty());
    for (char c : n) CHECK((std::islower(static_cast<unsigned char>(c)) || std::isdigit(static_cast<unsigned char>(c)) || c == '_'));
  }
}

TEST_CASE("LMA feature set: each enumerator indexes its own name", "[lma]") {
  const std::pair<LmaFeature, std::string_view> named[] = {
      {LmaFeature::kMaxHandDistance, "max_hand_distance"},
      {LmaFeature::kRightHandHipDistance, "avg_r_hand_hip_distance"},
      {LmaFeature::kMaxStrideLength, "max_stride_length"},
      {LmaFeature::kLeftElbowHipDistance, "avg_l_elbow_hip_distance"},
      {LmaFeature::kChestPelvisDistance, "avg_chest_pelvis_distance"},
      {LmaFeature::kNeckChestDistance, "avg_neck_chest_distance"},
      {LmaFeature::kTotalBodyVolume, "avg_total_body_volume"},
      {LmaFeature::kUpperBodyVolume, "avg_upper_body_volume"},
      {LmaFeature::kHandsNeckArea, "avg_area_hands_neck"},
      {LmaFeature::kFeetHipArea, "avg_area_feet_hip"},
      {LmaFeature::kLeftHandSpeed, "l_hand_speed"},
      {LmaFeature::kRightFootSpeed, "r_foot_speed"},
      {LmaFeature::kNeckSpeed, "neck_speed"},
      {LmaFeature::kLeftHandAcceleration, "l_hand_acceleration"},
      {LmaFeature::kRightFootAcceleration, "r_foot_acceleration"},
      {LmaFeature::kNeckAcceleration, "neck_acceleration"},
  };
  for (const auto& [feature, name] : named) {
    INFO(name);
    CHECK(kLmaFeatureNames[static_cast<std::size_t>(featureIndex(feature))] == name);
  }
}

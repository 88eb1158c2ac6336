#pragma once
// The one place that defines feature set "lma-v1" (docs/method.md, LMA features): its version string, size and names.
// Model bundles record the version and names they were trained on; loaders compare against these,
// so a model trained on one feature version can never be fed another.
#include <array>
#include <cstddef>
#include <string_view>

namespace eemc {

inline constexpr std::string_view kLmaFeatureSetVersion = "lma-v1";
inline constexpr std::size_t kLmaFeatureCount = 25;

inline constexpr std::array<std::string_view, kLmaFeatureCount> kLmaFeatureNames = {
    "max_hand_distance",          // 0
    "avg_l_hand_hip_distance",    // 1
    "avg_r_hand_hip_distance",    // 2
    "max_stride_length",          // 3
    "avg_l_hand_chest_distance",  // 4
    "avg_r_hand_chest_distance",  // 5
    "avg_l_elbow_hip_distance",   // 6
    "avg_r_elbow_hip_distance",   // 7
    "avg_chest_pelvis_distance",  // 8
    "avg_neck_chest_distance",    // 9
    "avg_total_body_volume",      // 10
    "avg_lower_body_volume",      // 11
    "avg_upper_body_volume",      // 12
    "avg_area_hands_neck",        // 13
    "avg_area_feet_hip",          // 14
    "l_hand_speed",               // 15
    "r_hand_speed",               // 16
    "l_foot_speed",               // 17
    "r_foot_speed",               // 18
    "neck_speed",                 // 19
    "l_hand_acceleration",        // 20
    "r_hand_acceleration",        // 21
    "l_foot_acceleration",        // 22
    "r_foot_acceleration",        // 23
    "neck_acceleration",          // 24
};

// The same features by name, for code that picks some of them (the rules' subsets, the effort
// extension); the value is the index into kLmaFeatureNames and into a feature vector.
enum class LmaFeature : int {
  kMaxHandDistance,
  kLeftHandHipDistance,
  kRightHandHipDistance,
  kMaxStrideLength,
  kLeftHandChestDistance,
  kRightHandChestDistance,
  kLeftElbowHipDistance,
  kRightElbowHipDistance,
  kChestPelvisDistance,
  kNeckChestDistance,
  kTotalBodyVolume,
  kLowerBodyVolume,
  kUpperBodyVolume,
  kHandsNeckArea,
  kFeetHipArea,
  kLeftHandSpeed,
  kRightHandSpeed,
  kLeftFootSpeed,
  kRightFootSpeed,
  kNeckSpeed,
  kLeftHandAcceleration,
  kRightHandAcceleration,
  kLeftFootAcceleration,
  kRightFootAcceleration,
  kNeckAcceleration
};
constexpr int featureIndex(LmaFeature f) { return static_cast<int>(f); }
static_assert(featureIndex(LmaFeature::kNeckAcceleration) + 1 == static_cast<int>(kLmaFeatureCount));

using LmaFeatureVector = std::array<float, kLmaFeatureCount>;

}  // namespace eemc

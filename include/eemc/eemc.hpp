#pragma once
// Umbrella header: the whole public API of EEMC. (A test checks that every public header is listed.)
#include <eemc/bvh.hpp>
#include <eemc/euler_channels.hpp>
#include <eemc/heading_frame.hpp>
#include <eemc/humanoid_roles.hpp>
#include <eemc/lma_clip_features.hpp>
#include <eemc/lma_feature_extractor.hpp>
#include <eemc/lma_feature_set.hpp>
#include <eemc/math.hpp>
#include <eemc/pose.hpp>
#include <eemc/result.hpp>
#include <eemc/role_track.hpp>
#include <eemc/sample_motion.hpp>
#include <eemc/skeleton.hpp>
#include <eemc/skeleton_traits.hpp>

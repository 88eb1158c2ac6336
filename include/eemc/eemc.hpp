#pragma once
// Umbrella header: the whole public API of EEMC but physics/ (it needs Bullet). A test checks that
// every public header is listed.
#include <eemc/crowd_update.hpp>
#include <eemc/emotion_controller.hpp>
#include <eemc/fwd.hpp>
#include <eemc/version.hpp>

// core/: results, maths, PAD, skeleton traits, poses (EEMC's own and engines'), roles, heading frame,
// feature names, Powell, the state archive
#include <eemc/core/engine_pose.hpp>
#include <eemc/core/heading_frame.hpp>
#include <eemc/core/humanoid_roles.hpp>
#include <eemc/core/lma_feature_set.hpp>
#include <eemc/core/math.hpp>
#include <eemc/core/pad.hpp>
#include <eemc/core/pose.hpp>
#include <eemc/core/powell_minimizer.hpp>
#include <eemc/core/result.hpp>
#include <eemc/core/right_handed_view.hpp>
#include <eemc/core/skeleton_traits.hpp>
#include <eemc/core/state_archive.hpp>

// models/: the model runtime: forests, MLPs, standardiser, expression layer, bundle, label table
#include <eemc/models/emotion_labels.hpp>
#include <eemc/models/expression_layer.hpp>
#include <eemc/models/feature_standardiser.hpp>
#include <eemc/models/gradient_boosted_forest.hpp>
#include <eemc/models/mlp.hpp>
#include <eemc/models/model_bundle.hpp>

// analysis/: LMA features, context, gait phase, PAD estimates, the stream classifier
#include <eemc/analysis/feature_context.hpp>
#include <eemc/analysis/gait_phase.hpp>
#include <eemc/analysis/label_hysteresis.hpp>
#include <eemc/analysis/lma_feature_extractor.hpp>
#include <eemc/analysis/neutral_calibration.hpp>
#include <eemc/analysis/pad_estimate.hpp>
#include <eemc/analysis/stream_classifier.hpp>

// edit/: what changes the pose each frame: expression pass, rules and coefficients, effort, foot plants
#include <eemc/edit/effort_extension.hpp>
#include <eemc/edit/expression_pass.hpp>
#include <eemc/edit/expression_rig.hpp>
#include <eemc/edit/foot_plant_filter.hpp>
#include <eemc/edit/heuristic_rules.hpp>
#include <eemc/edit/rule_coefficients.hpp>

// synthesis/: from a target PAD to rule coefficients, within a budget; blending edits
#include <eemc/synthesis/edit_blend.hpp>
#include <eemc/synthesis/edit_synthesis.hpp>
#include <eemc/synthesis/synthesis_budget.hpp>

// ik/: inverse kinematics
#include <eemc/ik/body_ik_solver.hpp>
#include <eemc/ik/body_keep_out.hpp>
#include <eemc/ik/jacobian_ik_solver.hpp>
#include <eemc/ik/two_bone_ik.hpp>

// io/: model files: JSON readers and the binary pack
#include <eemc/io/expression_layer_json.hpp>
#include <eemc/io/gradient_boosted_forest_json.hpp>
#include <eemc/io/mlp_json.hpp>
#include <eemc/io/model_bundle_json.hpp>
#include <eemc/io/model_pack.hpp>

// bvh/: BVH files and the bundled skeleton type
#include <eemc/bvh/bvh.hpp>
#include <eemc/bvh/euler_channels.hpp>
#include <eemc/bvh/skeleton.hpp>

// offline/: whole-clip tools: classification, restyling, tempo, learning, quality
#include <eemc/offline/clip_classification.hpp>
#include <eemc/offline/clip_restyler.hpp>
#include <eemc/offline/clip_tempo.hpp>
#include <eemc/offline/expression_cues.hpp>
#include <eemc/offline/expression_learning.hpp>
#include <eemc/offline/gait_recogniser.hpp>
#include <eemc/offline/lma_clip_features.hpp>
#include <eemc/offline/motion_quality.hpp>
#include <eemc/offline/role_track.hpp>
#include <eemc/offline/role_track_variants.hpp>
#include <eemc/offline/sample_motion.hpp>

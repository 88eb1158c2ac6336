#pragma once
// The eemc CLI's subcommands. Each lives in cmd_<name>.cpp with its declaration (name, arguments,
// options: cli_options.hpp) beside the code that runs it.
#include "cli_options.hpp"

namespace eemc::cli {

extern const Command kInfoCommand, kFeaturesCommand, kSampleWalkCommand, kPredictCommand, kClassifyCommand, kEditCommand, kEvaluateEditsCommand,
    kPhysicsCommand, kEvaluatePhysicsCommand, kLearnExpressionCommand, kRenderCommand, kLabelsCommand, kPackCommand, kVariantsCommand,
    kRecogniserFeaturesCommand, kCmuStyleCommand;

// `eemc --help` lists these, in this order; the README's command list matches it (a test checks).
inline const Command* const kCommands[] = {&kInfoCommand,
                                           &kFeaturesCommand,
                                           &kSampleWalkCommand,
                                           &kPredictCommand,
                                           &kClassifyCommand,
                                           &kVariantsCommand,
                                           &kEditCommand,
                                           &kEvaluateEditsCommand,
                                           &kPhysicsCommand,
                                           &kEvaluatePhysicsCommand,
                                           &kLearnExpressionCommand,
                                           &kRenderCommand,
                                           &kLabelsCommand,
                                           &kPackCommand,
                                           &kRecogniserFeaturesCommand,
                                           &kCmuStyleCommand};

}  // namespace eemc::cli

#pragma once
// Forward declarations of the types a game names in its own headers (a component that holds a
// controller, a loader that returns a bundle), so those headers need not include the library.
#include <eemc/core/skeleton_traits.hpp>

namespace eemc {

struct Error;
class Status;
template <class T>
class Result;
struct Pad;
struct Pose;
struct Classification;
struct ControllerSettings;
struct FrameReport;
class ModelBundle;
class Skeleton;
class BvhClip;
template <HumanoidSkeleton S>
class EmotionController;

}  // namespace eemc

#pragma once
// BVH motion clips: reading, writing, and conversion between channel values and poses.
// Skeletons are stored in metres (file units are converted on load and restored on write);
// channel values are kept exactly as read, so an unedited clip writes back unchanged.
#include <cstddef>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include <eemc/bvh/skeleton.hpp>
#include <string>

#include <eemc/core/pose.hpp>
#include <eemc/core/result.hpp>

namespace eemc {

// The unit of CMU's ASF/AMC captures and the BVH conversions made from them (most freely available
// mocap): 1/0.45 inch. Such files have an adult leg of about 15 units, which no other unit makes human.
inline constexpr double kCmuMetresPerUnit = 0.0254 / 0.45;

struct BvhReadOptions {
  // Metres per file unit (0.01 for centimetres, 0.0254 for inches; parseLengthUnit reads names). Unset:
  // detected from the leg length (hip to ankle), trying centimetres, metres, inches, millimetres, feet
  // and CMU units in that order, first for an adult's leg (0.6-1.25 m), then for anyone's (0.4-1.6 m); a
  // clip none of them fits is an error that asks for the units. A child's leg of 16-49 units reads as
  // CMU units or inches: give the units for such clips.
  std::optional<double> metresPerFileUnit;
  // Larger inputs are refused before they are parsed (a 20-minute 120 fps capture is about 250 MiB).
  std::size_t maxBytes = std::size_t{256} << 20;
};

// "m", "cm", "mm", "in", "ft", "cmu" or a positive number of metres per unit; nullopt for anything else.
std::optional<double> parseLengthUnit(std::string_view text);

class BvhClip {
 public:
  Skeleton skeleton;  // metres, Y up
  int frameCount = 0;
  double frameTime = 0.0;          // seconds
  double metresPerFileUnit = 1.0;  // applied to offsets and position channels
  // How that unit was chosen: given by the caller, or detected (the leg's length and the unit that
  // makes it human), for tools to tell the user.
  std::string unitsReason = "given";
  std::vector<double> values;  // frameCount x skeleton.channelCount(), file units and degrees

  double* frame(int f) { return values.data() + static_cast<std::size_t>(f) * static_cast<std::size_t>(skeleton.channelCount()); }
  const double* frame(int f) const { return values.data() + static_cast<std::size_t>(f) * static_cast<std::size_t>(skeleton.channelCount()); }
  double duration() const { return frameCount > 0 ? (frameCount - 1) * frameTime : 0.0; }

  // Local pose of one frame, in metres. `pose` must already have jointCount() joints to stay allocation-free.
  void poseInto(int f, Pose& pose) const;
  Pose pose(int f) const {
    Pose p(skeleton.jointCount());
    poseInto(f, p);
    return p;
  }
  // Every frame's local pose, in order (one allocation per frame).
  std::vector<Pose> poses() const {
    std::vector<Pose> out;
    out.reserve(static_cast<std::size_t>(frameCount > 0 ? frameCount : 0));
    for (int f = 0; f < frameCount; ++f) out.push_back(pose(f));
    return out;
  }
  // Writes a pose back into the channels of frame f. Joints without position channels keep their
  // offsets; rotations are decomposed in each joint's channel order (exact for three rotation channels).
  void setFrameFromPose(int f, const Pose& pose);
  // Re-expresses the position channels in another file unit (metres per unit) and sets it, so that the
  // clip writes in that unit; the motion and the skeleton (in metres) do not change.
  void setFileUnits(double metresPerUnit);
};

Result<BvhClip> readBvhString(std::string_view text, const std::string& sourceName, const BvhReadOptions& options = {});
Result<BvhClip> readBvhFile(const std::string& path, const BvhReadOptions& options = {});
std::string writeBvhString(const BvhClip& clip);
// Told about the temporary file of each write, e.g. by a program whose signal handler must remove it
// (the eemc CLI's does): pending() names it just before it is created, settled() follows once it is
// renamed into place or removed. Both are called on the writing thread; `path` stays valid until
// settled(). The library keeps no record of writes in flight: whoever needs one keeps it here.
class TemporaryFileWatcher {
 public:
  virtual void pending(const char* path) noexcept = 0;
  virtual void settled() noexcept = 0;

 protected:
  ~TemporaryFileWatcher() = default;
};

struct FileWriteOptions {
  TemporaryFileWatcher* watcher = nullptr;
};

// Writes to a temporary file beside `path` (created exclusively, under a random name) and renames it
// into place: never a partial file. Symbolic links at `path` are followed, an existing file keeps its
// permission bits, FIFOs and devices are written directly.
Status writeBvhFile(const std::string& path, const BvhClip& clip, const FileWriteOptions& options = {});
// The same for any contents (every file the library and the CLI write goes through it).
Status writeFileAtomically(const std::string& path, std::string_view contents, const FileWriteOptions& options = {});

}  // namespace eemc

#include <eemc/bvh/impl/bvh_clip_impl.hpp>
#include <eemc/bvh/impl/bvh_reader_impl.hpp>
#include <eemc/bvh/impl/bvh_writer_impl.hpp>

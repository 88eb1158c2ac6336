#pragma once
#include <array>

#include <eemc/bvh/euler_channels.hpp>

namespace eemc {

inline void BvhClip::poseInto(int f, Pose& pose) const {
  const int n = skeleton.jointCount();
  if (pose.jointCount() != n) pose = Pose(n);
  const double* v = frame(f);
  for (int j = 0; j < n; ++j) {
    Vec3 t = skeleton.restOffset(j);
    Quat q(1, 0, 0, 0);
    const auto chans = skeleton.channels(j);
    const double* jv = v + skeleton.channelOffset(j);
    for (std::size_t c = 0; c < chans.size(); ++c) {
      if (isRotation(chans[c])) {
        Vec3 axis(0.0);
        axis[axisOf(chans[c])] = 1.0;
        q = q * axisAngle(axis, degToRad(jv[c]));
      } else {
        t[axisOf(chans[c])] = jv[c] * metresPerFileUnit;
      }
    }
    pose.translations[static_cast<std::size_t>(j)] = t;
    pose.rotations[static_cast<std::size_t>(j)] = q;
  }
}

inline void BvhClip::setFrameFromPose(int f, const Pose& pose) {
  double* v = frame(f);
  for (int j = 0; j < skeleton.jointCount(); ++j) {
    const auto chans = skeleton.channels(j);
    double* jv = v + skeleton.channelOffset(j);
    std::array<int, 3> axes{};
    std::array<int, 3> slots{};
    std::size_t nrot = 0;
    unsigned used = 0;
    for (std::size_t c = 0; c < chans.size(); ++c) {
      if (isRotation(chans[c])) {
        if (nrot < 3) {
          axes[nrot] = axisOf(chans[c]);
          slots[nrot] = static_cast<int>(c);
        }
        used |= 1u << axisOf(chans[c]);
        ++nrot;
      } else {
        jv[c] = pose.translations[static_cast<std::size_t>(j)][axisOf(chans[c])] / metresPerFileUnit;
      }
    }
    if (nrot == 0) continue;
    // Fewer than three rotation channels: complete the order with the missing axes, which
    // the file cannot store (the projection is then approximate).
    const std::size_t stored = nrot;
    for (int a = 0; a < 3 && nrot < 3; ++a)
      if (!(used & (1u << a))) axes[nrot++] = a;
    const auto angles = decomposeEulerDegrees(pose.rotations[static_cast<std::size_t>(j)], axes);
    for (std::size_t i = 0; i < stored; ++i) jv[slots[i]] = angles[i];
  }
}

inline void BvhClip::setFileUnits(double metresPerUnit) {
  const double factor = metresPerFileUnit / metresPerUnit;
  for (int j = 0; j < skeleton.jointCount(); ++j) {
    const auto chans = skeleton.channels(j);
    for (std::size_t c = 0; c < chans.size(); ++c)
      if (!isRotation(chans[c]))
        for (int f = 0; f < frameCount; ++f) frame(f)[static_cast<std::size_t>(skeleton.channelOffset(j)) + c] *= factor;
  }
  metresPerFileUnit = metresPerUnit;
  unitsReason = "given";
}

}  // namespace eemc

#pragma once
// Contact sheets of motion: K evenly spaced poses of one or more clips as capsule figures seen from
// the side (the clip's mean heading frame: forward to the right, up, viewed from the character's
// right side), on a ground line, one row per clip, with frame labels. Optionally the first clip
// is drawn as a grey "ghost" behind every other row, so an edit is seen against its baseline.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <span>
#include <string>
#include <vector>

#include <eemc/bvh/bvh.hpp>
#include <eemc/core/heading_frame.hpp>
#include <eemc/core/pose.hpp>
#include <eemc/core/result.hpp>

#include "image.hpp"

namespace eemc::render {

// What is drawn of one skeleton: bones (parent -> joint, and leaf -> end site), their side, radius
// (metres) and the head disc. Built once per clip.
struct FigureRig {
  struct Bone {
    int from = -1, to = -1;  // joint indices; to == -1 means from's end site
    int side = 0;            // -1 left (far), 0 centre, +1 right (near)
    double radius = 0.0;     // metres
  };
  std::vector<Bone> bones;
  int headJoint = -1;       // leaf above the neck; its end site (or the joint) tops the head
  double headRadius = 0.0;  // metres
};

struct SideViewBasis {
  Vec3 forward{0, 0, 1}, right{1, 0, 0};
  double ground = 0.0;  // canonical height of the lowest point of the clip (metres)
  double top = 0.0;     // highest point above the ground over the clip (metres)
};

// World joint positions (and end sites) of one frame in the canonical frame (Y up, metres).
struct FigureFrame {
  std::vector<Vec3> joints, endSites;  // endSites[j] valid when the joint has one
  Vec3 pelvis{0.0};
};

namespace detail {
inline bool isDescendantOrSelf(const Skeleton& s, int j, int ancestor) {
  for (int k = j; k >= 0; k = s.parent(k))
    if (k == ancestor) return true;
  return false;
}
}  // namespace detail

inline Result<FigureRig> makeFigureRig(const Skeleton& s) {
  if (!s.hasRoles()) return makeError(ErrorCode::kNotFound, s.roleMappingError());
  FigureRig rig;
  const double L = bodyScaleOf(s);
  const double k = (L > 1e-6 ? L : 0.83) / 0.83;
  const int lHip = s.roleJoint(Role::kLeftHip), rHip = s.roleJoint(Role::kRightHip);
  const int lSh = s.roleJoint(Role::kLeftShoulder), rSh = s.roleJoint(Role::kRightShoulder);
  const int neck = s.roleJoint(Role::kNeck);
  const int n = s.jointCount();
  std::vector<int> children(n, 0);
  for (int j = 1; j < n; ++j) ++children[s.parent(j)];
  auto sideOf = [&](int j) {
    if (detail::isDescendantOrSelf(s, j, lHip) || detail::isDescendantOrSelf(s, j, lSh)) return -1;
    if (detail::isDescendantOrSelf(s, j, rHip) || detail::isDescendantOrSelf(s, j, rSh)) return 1;
    return 0;
  };
  auto radiusOf = [&](int j) {
    if (j == lHip || j == rHip) return 0.05 * k;  // pelvis width
    if (detail::isDescendantOrSelf(s, j, lHip) || detail::isDescendantOrSelf(s, j, rHip)) return 0.055 * k;
    if (detail::isDescendantOrSelf(s, j, lSh) || detail::isDescendantOrSelf(s, j, rSh)) return 0.038 * k;
    if (j == s.parent(lSh) || j == s.parent(rSh)) return 0.04 * k;  // clavicles
    if (detail::isDescendantOrSelf(s, j, neck) && j != neck) return 0.04 * k;
    return 0.1 * k;  // spine, chest
  };
  // The head: the deepest leaf in the neck's subtree.
  int depthBest = -1;
  for (int j = 0; j < n; ++j) {
    if (children[j] != 0 || !detail::isDescendantOrSelf(s, j, neck)) continue;
    int depth = 0;
    for (int q = j; q != neck; q = s.parent(q)) ++depth;
    if (depth > depthBest) {
      depthBest = depth;
      rig.headJoint = j;
    }
  }
  const int pelvis = s.roleJoint(Role::kPelvis);
  for (int j = 1; j < n; ++j) {
    if (j == rig.headJoint && j != neck) continue;  // drawn as the head disc
    // Joints above the pelvis (a ground-level "root" that some rigs have) are not part of the body.
    if (detail::isDescendantOrSelf(s, pelvis, j)) continue;
    rig.bones.push_back({s.parent(j), j, sideOf(j), radiusOf(j)});
  }
  for (int j = 0; j < n; ++j) {
    if (children[j] == 0 && s.joint(j).endSite && j != rig.headJoint) rig.bones.push_back({j, -1, sideOf(j), 0.75 * radiusOf(j)});
  }
  rig.headRadius = 0.115 * k;
  return rig;
}

// World (canonical) joint and end-site positions of a pose of skeleton `s`.
inline void figureFrameFromPose(const Skeleton& s, const Pose& pose, FigureFrame& out) {
  const int n = s.jointCount();
  std::vector<Vec3> wp(n);
  std::vector<Quat> wr(n);
  forwardKinematics(s, pose, wp, wr);
  const CanonicalFrame frame = s.canonicalFrame();
  out.joints.resize(n);
  out.endSites.assign(n, Vec3(0.0));
  for (int j = 0; j < n; ++j) {
    out.joints[j] = frame.toCanonical(wp[j]);
    if (s.joint(j).endSite) out.endSites[j] = frame.toCanonical(wp[j] + wr[j] * *s.joint(j).endSite);
  }
  out.pelvis = out.joints[s.roleJoint(Role::kPelvis)];
}

inline void figureFrameOf(const BvhClip& clip, int f, FigureFrame& out) {
  Pose pose(clip.skeleton.jointCount());
  clip.poseInto(f, pose);
  figureFrameFromPose(clip.skeleton, pose, out);
}

inline Vec3 headCentre(const FigureRig& rig, const FigureFrame& fr, const Skeleton& s) {
  const int h = rig.headJoint;
  if (h < 0) return fr.joints[s.roleJoint(Role::kNeck)];
  const Vec3 top = s.joint(h).endSite ? fr.endSites[h] : fr.joints[h];
  return 0.5 * (fr.joints[h] + top);
}

// Mean heading over the clip, ground height and figure height.
inline SideViewBasis sideViewBasisOf(const BvhClip& clip, const FigureRig& rig) {
  const Skeleton& s = clip.skeleton;
  SideViewBasis b;
  Vec3 sumForward(0.0);
  double lowest = 1e300, highest = -1e300;
  FigureFrame fr;
  const int step = std::max(1, clip.frameCount / 200);
  for (int f = 0; f < clip.frameCount; f += step) {
    figureFrameOf(clip, f, fr);
    HeadingFrame h;
    if (computeHeadingFrame(fr.pelvis, fr.joints[s.roleJoint(Role::kLeftHip)], fr.joints[s.roleJoint(Role::kRightHip)], h)) sumForward += h.forward;
    for (std::size_t j = 0; j < fr.joints.size(); ++j) {
      if (static_cast<int>(j) != s.roleJoint(Role::kPelvis) && detail::isDescendantOrSelf(s, s.roleJoint(Role::kPelvis), static_cast<int>(j)))
        continue;
      lowest = std::min(lowest, fr.joints[j].y);
      highest = std::max(highest, fr.joints[j].y);
      if (s.joint(static_cast<int>(j)).endSite) {
        lowest = std::min(lowest, fr.endSites[j].y);
        highest = std::max(highest, fr.endSites[j].y);
      }
    }
    highest = std::max(highest, headCentre(rig, fr, s).y + rig.headRadius);
  }
  sumForward.y = 0.0;
  if (glm::length(sumForward) > 1e-9) b.forward = glm::normalize(sumForward);
  b.right = glm::cross(b.forward, kCanonicalUp);  // forward x up = right (docs/method.md, Heading frame)
  b.ground = lowest - 0.01;                       // the ankle/toe joint centres sit a little above the floor
  b.top = highest - b.ground;
  return b;
}

struct FigureColours {
  Rgb far, centre, nearSide;
};

inline constexpr FigureColours kBaselineColours{{160, 175, 200}, {80, 100, 135}, {45, 62, 95}};
inline constexpr FigureColours kEditColours{{242, 178, 130}, {214, 104, 52}, {160, 62, 24}};
inline constexpr FigureColours kGhostColours{{200, 200, 200}, {185, 185, 185}, {170, 170, 170}};

// Side: forward to the right, seen from the character's right. Front: seen from ahead, so the
// character's right side is on the picture's left.
enum class SheetView { kSide, kFront };

// Draws one frame as a capsule figure: the pelvis at horizontal pixel `originX`, the ground at
// pixel row `groundY`, `ppm` pixels per metre. Bones are painted far to near.
inline void drawFigure(Image& img, const Skeleton& s, const FigureRig& rig, const SideViewBasis& basis, const FigureFrame& fr, double originX,
                       double groundY, double ppm, const FigureColours& colours, double opacity = 1.0, SheetView view = SheetView::kSide) {
  const Vec3 across = view == SheetView::kSide ? basis.forward : -basis.right;  // picture x
  const Vec3 towards = view == SheetView::kSide ? basis.right : basis.forward;  // towards the viewer
  auto project = [&](const Vec3& p) {
    const Vec3 d = p - fr.pelvis;
    return Point2{originX + ppm * glm::dot(d, across), groundY - ppm * (p.y - basis.ground)};
  };
  struct Item {
    double depth;
    Point2 a, b;
    double radius;
    Rgb colour;
  };
  std::vector<Item> items;
  items.reserve(rig.bones.size() + 1);
  for (const auto& bone : rig.bones) {
    const Vec3 pa = fr.joints[bone.from];
    const Vec3 pb = bone.to >= 0 ? fr.joints[bone.to] : fr.endSites[bone.from];
    const Rgb c = bone.side < 0 ? colours.far : (bone.side > 0 ? colours.nearSide : colours.centre);
    // Side view: sides are layered first (far limbs behind the torso behind near limbs), then by
    // depth. Front view: by depth only.
    const double depth = (view == SheetView::kSide ? bone.side * 10.0 : 0.0) + glm::dot(0.5 * (pa + pb) - fr.pelvis, towards);
    items.push_back({depth, project(pa), project(pb), std::max(1.0, ppm * bone.radius), c});
  }
  const Vec3 head = headCentre(rig, fr, s);
  items.push_back({glm::dot(head - fr.pelvis, towards), project(head), project(head), std::max(2.0, ppm * rig.headRadius), colours.centre});
  std::stable_sort(items.begin(), items.end(), [](const Item& x, const Item& y) { return x.depth < y.depth; });
  for (const Item& it : items) fillCapsule(img, it.a, it.b, it.radius, it.colour, opacity);
}

struct SheetClip {
  const BvhClip* clip = nullptr;
  std::string label;
};

struct SheetOptions {
  int frames = 8;  // K poses per row, evenly spaced over the clip
  int cellWidth = 130, cellHeight = 230;
  bool ghostFirst = false;  // draw the first clip in grey behind every other row
  std::string title;        // optional line above the sheet
  SheetView view = SheetView::kSide;
};

inline constexpr int kMaxSheetFrames = 64;
inline constexpr int kMaxSheetClips = 32;

// Frame indices of K evenly spaced poses (first and last included when K > 1).
inline std::vector<int> evenlySpacedFrames(int frameCount, int k) {
  std::vector<int> f;
  if (k == 1)
    f.push_back((frameCount - 1) / 2);
  else
    for (int i = 0; i < k; ++i) f.push_back(static_cast<int>(std::lround(static_cast<double>(i) * (frameCount - 1) / (k - 1))));
  return f;
}

inline Result<Image> renderContactSheet(std::span<const SheetClip> clips, const SheetOptions& o) {
  if (clips.empty()) return makeError(ErrorCode::kInvalidArgument, "contact sheet: no clips");
  if (static_cast<int>(clips.size()) > kMaxSheetClips)
    return makeError(ErrorCode::kInvalidArgument, "contact sheet: at most " + std::to_string(kMaxSheetClips) + " clips");
  if (o.frames < 1 || o.frames > kMaxSheetFrames)
    return makeError(ErrorCode::kInvalidArgument,
                     "--frames must be in [1, " + std::to_string(kMaxSheetFrames) + "], got " + std::to_string(o.frames));
  if (o.cellWidth < 40 || o.cellHeight < 60 || o.cellWidth > 1000 || o.cellHeight > 1000)
    return makeError(ErrorCode::kInvalidArgument, "contact sheet: cell size must be within 40x60 .. 1000x1000 pixels");
  std::vector<FigureRig> rigs;
  std::vector<SideViewBasis> bases;
  for (const auto& c : clips) {
    if (c.clip->frameCount < o.frames)
      return makeError(ErrorCode::kInvalidArgument,
                       c.label + ": --frames " + std::to_string(o.frames) + " exceeds the clip's " + std::to_string(c.clip->frameCount) + " frames");
    auto rig = makeFigureRig(c.clip->skeleton);
    if (!rig) return Error{rig.error().code, c.label + ": " + rig.error().message};
    rigs.push_back(std::move(rig).value());
    bases.push_back(sideViewBasisOf(*c.clip, rigs.back()));
  }
  // One scale for every figure, so heights compare, except for figures far from the median height (a
  // clip in other units, a giant): each of those gets its own scale and says so in its label.
  std::vector<double> tops;
  for (const auto& b : bases) tops.push_back(std::max(b.top, 0.05));
  std::vector<double> sorted = tops;
  std::nth_element(sorted.begin(), sorted.begin() + sorted.size() / 2, sorted.end());
  const double median = sorted[sorted.size() / 2];
  auto ownScale = [&](std::size_t r) { return tops[r] > 1.5 * median || tops[r] < median / 1.5; };
  double sharedTop = 0.0;
  for (std::size_t r = 0; r < tops.size(); ++r)
    if (!ownScale(r)) sharedTop = std::max(sharedTop, tops[r]);
  const int textScale = 2;
  std::size_t longest = 0;
  for (const auto& c : clips) longest = std::max(longest, c.label.size());
  const int labelW = std::clamp(static_cast<int>(longest) * 6 * textScale + 24, 80, 400);
  const int titleH = o.title.empty() ? 0 : 30;
  const int headerH = 44, footerH = 22;
  const int W = std::max(labelW + o.frames * o.cellWidth, textWidth(o.title, textScale) + 24);
  const int H = titleH + headerH + static_cast<int>(clips.size()) * o.cellHeight + footerH;
  Image img(W, H, {252, 252, 250});
  const Rgb ink{30, 30, 30}, soft{110, 110, 110}, groundC{150, 140, 125};

  if (titleH) drawText(img, 12, 8, o.title, ink, textScale);
  const std::vector<int> firstFrames = evenlySpacedFrames(clips[0].clip->frameCount, o.frames);
  for (int i = 0; i < o.frames; ++i) {
    const int x = labelW + i * o.cellWidth + 8;
    char a[32], b[32];
    std::snprintf(a, sizeof a, "frame %d", firstFrames[i]);
    std::snprintf(b, sizeof b, "%.2f s", firstFrames[i] * clips[0].clip->frameTime);
    drawText(img, x, titleH + 6, a, ink, 1 + (o.cellWidth >= 100));
    drawText(img, x, titleH + 6 + 8 * (1 + (o.cellWidth >= 100)) + 2, b, soft, 1 + (o.cellWidth >= 100));
  }
  const double margin = 16.0;
  const double sharedPpm = (o.cellHeight - 2.0 * margin) / std::max(sharedTop, 0.5);
  FigureFrame fr, ghost;
  for (std::size_t r = 0; r < clips.size(); ++r) {
    const BvhClip& clip = *clips[r].clip;
    const int y0 = titleH + headerH + static_cast<int>(r) * o.cellHeight;
    if (r % 2 == 1) fillRect(img, {0, y0, W, y0 + o.cellHeight}, {242, 243, 246});
    fillRect(img, {0, y0, W, y0 + 1}, {215, 215, 215});
    const int labelY = y0 + o.cellHeight / 2 - 7 * textScale / 2;
    drawText(img, 12, labelY, clips[r].label, ink, textScale);
    const double ppm = ownScale(r) ? (o.cellHeight - 2.0 * margin) / tops[r] : sharedPpm;
    if (ownScale(r)) {
      char note[48];
      std::snprintf(note, sizeof note, "drawn x%.3g", ppm / sharedPpm);
      drawText(img, 12, labelY + 9 * textScale, note, soft, 1);
    }
    const double groundY = y0 + o.cellHeight - margin;
    const std::vector<int> frames = evenlySpacedFrames(clip.frameCount, o.frames);
    const bool drawGhost = o.ghostFirst && r > 0;
    const FigureColours& colours = (clips.size() > 1 && r == 0) || clips.size() == 1 ? kBaselineColours : kEditColours;
    for (int i = 0; i < o.frames; ++i) {
      const int cx0 = labelW + i * o.cellWidth;
      img.setClip({cx0, y0 + 1, cx0 + o.cellWidth, y0 + o.cellHeight});
      const double originX = cx0 + 0.5 * o.cellWidth;
      drawLine(img, {cx0 + 6.0, groundY}, {cx0 + o.cellWidth - 6.0, groundY}, 2.0, groundC);
      if (drawGhost) {
        const BvhClip& g = *clips[0].clip;
        figureFrameOf(g, std::min(frames[i], g.frameCount - 1), ghost);
        figureFrameOf(clip, frames[i], fr);
        ghost.pelvis = Vec3(fr.pelvis.x, ghost.pelvis.y, fr.pelvis.z);  // one horizontal origin for both
        drawFigure(img, g.skeleton, rigs[0], bases[0], ghost, originX, groundY, ppm, kGhostColours, 0.75, o.view);
      } else {
        figureFrameOf(clip, frames[i], fr);
      }
      drawFigure(img, clip.skeleton, rigs[r], bases[r], fr, originX, groundY, ppm, colours, 1.0, o.view);
      img.resetClip();
    }
  }
  std::string footer = o.view == SheetView::kSide ? "side view: facing right, seen from the character's right side (near limbs dark, far limbs light)"
                                                  : "front view: facing the camera (right limbs dark, on the left; left limbs light)";
  if (o.ghostFirst && clips.size() > 1) footer += "; grey = " + clips[0].label;
  drawText(img, 12, H - footerH + 7, footer, soft, 1);
  return img;
}

}  // namespace eemc::render

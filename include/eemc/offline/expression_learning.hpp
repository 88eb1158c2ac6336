#pragma once
// Learning the expression layer from labelled walks (offline; used by `eemc learn-expression` and by
// the evaluation's leave-take-out folds). Per clip: the gait phase of every frame (GaitPhaseEstimator,
// the same code the controller runs), the segment directions in the heading frame, the pelvis height,
// stance width, speed and cadence, averaged into phase bins. Per label and dataset: the rotation that
// takes the dataset's neutral walks' mean direction of each segment to the label's, bin by bin, fitted
// by a mean and two harmonics; scalar changes and tempo ratios against the same neutral walks. A label
// seen in two datasets averages the two, weighted by clip count. Allocates freely.
#include <algorithm>
#include <cmath>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include <eemc/analysis/gait_phase.hpp>
#include <eemc/bvh/bvh.hpp>
#include <eemc/edit/expression_rig.hpp>
#include <eemc/models/expression_layer.hpp>
#include <eemc/offline/role_track.hpp>

namespace eemc {

inline constexpr int kExpressionPhaseBins = 20;

struct ClipExpressionStats {
  std::array<std::array<Vec3, kExpressionPhaseBins>, kExpressionSegmentCount> direction{};  // unit (or 0: no frames)
  std::array<double, kExpressionPhaseBins> pelvisHeight{};                                  // of L
  std::array<int, kExpressionPhaseBins> frames{};
  int usableFrames = 0;
  double stanceWidth = 0.0;  // of L
  double speed = 0.0;        // of L per second
  double cadence = 0.0;      // steps per minute
};

// A clip as the layer's learner and the expression cues read it: its role track and its rig.
struct ClipWalk {
  RoleTrack track;
  ExpressionRig<Skeleton> rig;
};
inline Result<ClipWalk> clipWalkOf(const BvhClip& clip) {
  auto track = roleTrackOf(clip);
  if (!track) return track.error();
  auto rig = ExpressionRig<Skeleton>::create(clip.skeleton);
  if (!rig) return rig.error();
  return ClipWalk{std::move(track).value(), std::move(rig).value()};
}

// One frame of that walk: role positions (canonical), the heading frame, the gait phase as the
// controller would estimate it streaming through the clip, and the world kinematics (native).
struct ClipFrame {
  int index = 0;
  const PerRole<Vec3>& roles;
  const HeadingFrame& heading;
  const GaitPhase& phase;
  std::span<const Vec3> worldPos;
  std::span<const Quat> worldRot;
};

template <class Visit>
void forEachClipFrame(const BvhClip& clip, const ClipWalk& walk, Visit&& visit) {
  const Skeleton& s = clip.skeleton;
  GaitPhaseEstimator estimator(walk.track.bodyScale);
  HeadingFrame heading;
  Pose pose(s.jointCount());
  std::vector<Vec3> wp(static_cast<std::size_t>(s.jointCount()));
  std::vector<Quat> wr(wp.size());
  for (int f = 0; f < clip.frameCount; ++f) {
    const auto& r = walk.track.frames[static_cast<std::size_t>(f)];
    followHeadingFrame(r, heading);
    const GaitPhase& phase = estimator.push(r, heading, f == 0 ? 0.0 : walk.track.frameTime);
    clip.poseInto(f, pose);
    forwardKinematics(s, pose, wp, wr);
    visit(ClipFrame{f, r, heading, phase, wp, wr});
  }
}

inline Result<ClipExpressionStats> clipExpressionStats(const BvhClip& clip) {
  auto walk = clipWalkOf(clip);
  if (!walk) return walk.error();
  const double L = walk->track.bodyScale;
  ClipExpressionStats st;
  std::array<std::array<Vec3, kExpressionPhaseBins>, kExpressionSegmentCount> sum{};
  double ground = 0.0, stance = 0.0, path = 0.0, stride = 0.0, time = 0.0;
  std::vector<double> height;
  std::vector<int> bins;
  bool previousStepping = false;
  Vec3 previousPelvis(0.0);
  forEachClipFrame(clip, *walk, [&](const ClipFrame& fr) {
    const auto& r = fr.roles;
    const bool stepping = fr.phase.stepping, countsPath = stepping && fr.index > 0 && previousStepping;
    const Vec3 pelvis = r[index(Role::kPelvis)], lastPelvis = previousPelvis;
    previousStepping = stepping;
    previousPelvis = pelvis;
    if (!stepping) return;
    std::array<Vec3, kExpressionSegmentCount> dir{};
    walk->rig.measure(fr.worldPos, fr.worldRot, fr.heading, dir);
    const int b = std::min(kExpressionPhaseBins - 1, static_cast<int>(fr.phase.phase * kExpressionPhaseBins));
    for (std::size_t k = 0; k < kExpressionSegmentCount; ++k) sum[k][static_cast<std::size_t>(b)] += dir[k];
    const Vec3 la = r[index(Role::kLeftAnkle)], ra = r[index(Role::kRightAnkle)];
    ground += std::min(la.y, ra.y);
    height.push_back(pelvis.y);
    bins.push_back(b);
    stance += std::abs(glm::dot(la - ra, fr.heading.right));
    if (countsPath) {
      const Vec3 d = pelvis - lastPelvis;
      path += std::hypot(d.x, d.z);
      time += walk->track.frameTime;
    }
    stride += fr.phase.strideSeconds;
    ++st.usableFrames;
  });
  if (st.usableFrames < 10 || !(time > 0.0))
    return makeError(ErrorCode::kValidationError,
                     "fewer than 10 frames of settled stepping (" + std::to_string(st.usableFrames) + "): too short or not a walk");
  const double n = static_cast<double>(st.usableFrames);
  ground /= n;
  for (std::size_t k = 0; k < height.size(); ++k) {
    const auto b = static_cast<std::size_t>(bins[k]);
    st.pelvisHeight[b] += (height[k] - ground) / L;
    ++st.frames[b];
  }
  for (std::size_t b = 0; b < static_cast<std::size_t>(kExpressionPhaseBins); ++b) {
    if (st.frames[b] > 0) st.pelvisHeight[b] /= st.frames[b];
    for (std::size_t k = 0; k < kExpressionSegmentCount; ++k) {
      const double len = glm::length(sum[k][b]);
      st.direction[k][b] = len > 1e-12 ? sum[k][b] / len : Vec3(0.0);
    }
  }
  st.stanceWidth = stance / n / L;
  st.speed = path / time / L;
  st.cadence = 120.0 / (stride / n);
  return st;
}

// "dataset-1_walk_not-confident_001" -> dataset 1, content "walk", style "1-not-confident".
struct DatasetClipName {
  int dataset = 0;
  std::string content, style;
};
inline std::optional<DatasetClipName> parseDatasetClipName(std::string_view stem) {
  constexpr std::string_view prefix = "dataset-";
  if (stem.substr(0, prefix.size()) != prefix || stem.size() < prefix.size() + 2) return std::nullopt;
  const char digit = stem[prefix.size()];
  if (digit < '1' || digit > '9' || stem[prefix.size() + 1] != '_') return std::nullopt;
  std::string_view rest = stem.substr(prefix.size() + 2);
  const auto a = rest.find('_'), b = rest.rfind('_');
  if (a == std::string_view::npos || b == a) return std::nullopt;
  DatasetClipName n;
  n.dataset = digit - '0';
  n.content = std::string(rest.substr(0, a));
  n.style = std::to_string(n.dataset) + "-" + std::string(rest.substr(a + 1, b - a - 1));
  return n;
}

// The label whose source styles list `style` ("1-sad"), if any.
inline std::optional<std::size_t> labelOfStyle(std::string_view style) {
  for (std::size_t l = 0; l < kLabelCount; ++l) {
    bool found = false;
    forEachSourceStyle(kEmotionLabels[l], [&](std::string_view item) { found |= item == style; });
    if (found) return l;
  }
  return std::nullopt;
}

struct LabelledClipStats {
  std::string name;
  std::size_t label = 0;  // index into kEmotionLabels
  int dataset = 0;        // neutral references are taken from the same dataset
  ClipExpressionStats stats;
};

struct ExpressionFitReport {
  struct Row {
    std::size_t label = 0;
    int clips = 0;
    std::array<double, kExpressionSegmentCount> meanSwingDegrees{};  // |c0|
    std::array<double, kExpressionSegmentCount> residualDegrees{};   // RMS over bins of data minus fit
    double pelvisHeight = 0.0, stanceWidth = 0.0;                    // of L (means)
    double cadenceRatio = 1.0, speedRatio = 1.0, stepLengthRatio = 1.0;
  };
  std::vector<Row> rows;
  std::vector<std::string> notes;  // labels or datasets left out, and why
};

namespace detail {

// The fitted terms of samples at uniformly spaced bin centres (least squares = discrete Fourier terms).
template <class T>
std::array<T, kPhaseTerms> fitPhaseTerms(const std::array<T, kExpressionPhaseBins>& v) {
  std::array<T, kPhaseTerms> c{};
  const double B = kExpressionPhaseBins;
  for (int b = 0; b < kExpressionPhaseBins; ++b) {
    const auto basis = phaseBasis((b + 0.5) / B);
    for (std::size_t t = 0; t < kPhaseTerms; ++t) c[t] += (t == 0 ? 1.0 / B : 2.0 / B) * basis[t] * v[static_cast<std::size_t>(b)];
  }
  return c;
}

struct GroupMeans {
  std::array<std::array<Vec3, kExpressionPhaseBins>, kExpressionSegmentCount> direction{};
  std::array<double, kExpressionPhaseBins> pelvisHeight{};
  double stanceWidth = 0.0, speed = 0.0, cadence = 0.0;
  int clips = 0;
};

inline GroupMeans groupMeans(const std::vector<const ClipExpressionStats*>& clips) {
  GroupMeans g;
  std::array<int, kExpressionPhaseBins> heightCount{};
  for (const ClipExpressionStats* c : clips) {
    for (std::size_t k = 0; k < kExpressionSegmentCount; ++k)
      for (std::size_t b = 0; b < static_cast<std::size_t>(kExpressionPhaseBins); ++b) g.direction[k][b] += c->direction[k][b];
    for (std::size_t b = 0; b < static_cast<std::size_t>(kExpressionPhaseBins); ++b)
      if (c->frames[b] > 0) {
        g.pelvisHeight[b] += c->pelvisHeight[b];
        ++heightCount[b];
      }
    g.stanceWidth += c->stanceWidth;
    g.speed += c->speed;
    g.cadence += c->cadence;
  }
  g.clips = static_cast<int>(clips.size());
  const double n = std::max(1, g.clips);
  for (auto& seg : g.direction)
    for (Vec3& d : seg) {
      const double len = glm::length(d);
      d = len > 1e-12 ? d / len : Vec3(0.0);
    }
  for (std::size_t b = 0; b < static_cast<std::size_t>(kExpressionPhaseBins); ++b)
    if (heightCount[b] > 0) g.pelvisHeight[b] /= heightCount[b];
  g.stanceWidth /= n;
  g.speed /= n;
  g.cadence /= n;
  return g;
}

// The datasets the clips come from, ascending.
inline std::vector<int> datasetsOf(const std::vector<LabelledClipStats>& clips) {
  std::vector<int> datasets;
  for (const auto& c : clips)
    if (std::find(datasets.begin(), datasets.end(), c.dataset) == datasets.end()) datasets.push_back(c.dataset);
  std::sort(datasets.begin(), datasets.end());
  return datasets;
}

// One label's style: summed dataset by dataset, each weighted by its clip count, then averaged.
struct StyleFit {
  ExpressionStyle style;
  std::array<std::array<Vec3, kExpressionPhaseBins>, kExpressionSegmentCount> binSwing{};  // weighted sums of the binned swings
  double logC = 0.0, logV = 0.0, logS = 0.0;  // weighted sums of the log cadence, speed and step length ratios

  // A dataset's clips of the label (`mine`) against its neutral walks (`ref`).
  void add(const std::vector<const ClipExpressionStats*>& mine, const std::vector<const ClipExpressionStats*>& ref) {
    const GroupMeans e = groupMeans(mine), n = groupMeans(ref);
    const double w = static_cast<double>(mine.size());
    std::array<std::array<Vec3, kExpressionPhaseBins>, kExpressionSegmentCount> swing{};
    std::array<double, kExpressionPhaseBins> height{};
    for (std::size_t k = 0; k < kExpressionSegmentCount; ++k)
      for (std::size_t b = 0; b < static_cast<std::size_t>(kExpressionPhaseBins); ++b)
        swing[k][b] = rotationVectorBetween(n.direction[k][b], e.direction[k][b]);
    for (std::size_t b = 0; b < static_cast<std::size_t>(kExpressionPhaseBins); ++b) height[b] = e.pelvisHeight[b] - n.pelvisHeight[b];
    for (std::size_t k = 0; k < kExpressionSegmentCount; ++k) {
      const auto terms = fitPhaseTerms(swing[k]);
      for (std::size_t t = 0; t < kPhaseTerms; ++t) style.swing[k][t] += w * terms[t];
      for (std::size_t b = 0; b < static_cast<std::size_t>(kExpressionPhaseBins); ++b) binSwing[k][b] += w * swing[k][b];
    }
    const auto hTerms = fitPhaseTerms(height);
    for (std::size_t t = 0; t < kPhaseTerms; ++t) style.pelvisHeight[t] += w * hTerms[t];
    style.stanceWidth += w * (e.stanceWidth - n.stanceWidth);
    const double cadence = e.cadence / n.cadence, speed = e.speed / n.speed;
    logC += w * std::log(cadence);
    logV += w * std::log(speed);
    logS += w * std::log(speed / cadence);
    style.clips += static_cast<int>(mine.size());
  }

  // The sums made means over the label's clips (at least one).
  void finish() {
    const double W = style.clips;
    for (auto& seg : style.swing)
      for (Vec3& v : seg) v /= W;
    for (double& h : style.pelvisHeight) h /= W;
    style.stanceWidth /= W;
    style.cadenceRatio = std::exp(logC / W);
    style.speedRatio = std::exp(logV / W);
    style.stepLengthRatio = std::exp(logS / W);
    style.present = true;
  }

  // The report's row of the finished style.
  ExpressionFitReport::Row row(std::size_t label) const {
    const double W = style.clips;
    ExpressionFitReport::Row row;
    row.label = label;
    row.clips = style.clips;
    for (std::size_t k = 0; k < kExpressionSegmentCount; ++k) {
      row.meanSwingDegrees[k] = radToDeg(glm::length(style.swing[k][0]));
      double sq = 0.0;
      for (int b = 0; b < kExpressionPhaseBins; ++b) {
        const auto basis = phaseBasis((b + 0.5) / kExpressionPhaseBins);
        Vec3 fit(0.0);
        for (std::size_t t = 0; t < kPhaseTerms; ++t) fit += basis[t] * style.swing[k][t];
        const Vec3 d = binSwing[k][static_cast<std::size_t>(b)] / W - fit;
        sq += glm::dot(d, d);
      }
      row.residualDegrees[k] = radToDeg(std::sqrt(sq / kExpressionPhaseBins));
    }
    row.pelvisHeight = style.pelvisHeight[0];
    row.stanceWidth = style.stanceWidth;
    row.cadenceRatio = style.cadenceRatio;
    row.speedRatio = style.speedRatio;
    row.stepLengthRatio = style.stepLengthRatio;
    return row;
  }
};

}  // namespace detail

// The range of the neutral walks' cadence and speed; absent without any.
inline NeutralPace neutralPaceOf(const std::vector<const ClipExpressionStats*>& neutral) {
  NeutralPace p;
  for (const ClipExpressionStats* c : neutral) {
    if (!p.present) {
      p = {true, c->cadence, c->cadence, c->speed, c->speed};
      continue;
    }
    p.cadenceLow = std::min(p.cadenceLow, c->cadence);
    p.cadenceHigh = std::max(p.cadenceHigh, c->cadence);
    p.speedLow = std::min(p.speedLow, c->speed);
    p.speedHigh = std::max(p.speedHigh, c->speed);
  }
  return p;
}

// Learns every label present in `clips` against its dataset's neutral walks. A label whose dataset has
// no neutral walk is left out (a note says so). The neutral pace spans the neutral walks of `clips` and
// `moreNeutral` (walks of other paths, e.g. turning, that only widen the range of a neutral pace).
inline Result<ExpressionLayer> learnExpressionLayer(const std::vector<LabelledClipStats>& clips, ExpressionFitReport* report = nullptr,
                                                    const std::vector<ClipExpressionStats>& moreNeutral = {}) {
  const std::size_t neutral = *emotionLabelIndex("neutral");
  std::array<ExpressionStyle, kLabelCount> styles{};
  ExpressionFitReport rep;
  const std::vector<int> datasets = detail::datasetsOf(clips);
  for (std::size_t l = 0; l < kLabelCount; ++l) {
    if (l == neutral) continue;
    detail::StyleFit fit;
    for (int ds : datasets) {
      std::vector<const ClipExpressionStats*> mine, ref;
      for (const auto& c : clips) {
        if (c.dataset != ds) continue;
        if (c.label == l) mine.push_back(&c.stats);
        if (c.label == neutral) ref.push_back(&c.stats);
      }
      if (mine.empty()) continue;
      if (ref.empty()) {
        rep.notes.push_back(std::string(kEmotionLabels[l].key) + ": dataset " + std::to_string(ds) + " has no neutral walk; its " +
                            std::to_string(mine.size()) + " clip(s) left out");
        continue;
      }
      fit.add(mine, ref);
    }
    if (fit.style.clips == 0) continue;
    fit.finish();
    rep.rows.push_back(fit.row(l));
    styles[l] = fit.style;
  }
  std::vector<const ClipExpressionStats*> neutralWalks;
  for (const auto& c : clips)
    if (c.label == neutral) neutralWalks.push_back(&c.stats);
  for (const auto& c : moreNeutral) neutralWalks.push_back(&c);
  if (report) *report = rep;
  return ExpressionLayer::fromStyles(styles, ExpressionLayer::kDefaultKernelWidth, "expression layer", neutralPaceOf(neutralWalks));
}

}  // namespace eemc

// eemc-viewer: plays a BVH clip (or the bundled procedural walk) on a lit capsule character with the
// unmodified reference beside it, and restyles it live through EmotionController, the way a game
// would: update() every frame, setTargetPAD() on Confirm, classify() for the readout.
//
//   eemc-viewer [FILE.bvh] [--models DIR] [--emotion NAME]
//   eemc-viewer [FILE.bvh] --screenshot OUT.png [--frames N] [--emotion NAME] [--size WxH] [--export EDIT.bvh] [--physics]
//
// Physics mode (when built with eemc::physics) draws a Bullet-simulated body that tracks the edit
// instead of the kinematic edit; --physics switches it on from the start.
//
// The second form renders N frames offscreen (at the clip's frame time), writes a PNG and exits;
// it needs a display, e.g. `xvfb-run -a -s "-screen 0 1280x720x24" eemc-viewer --screenshot ...`.
#include "gl_scene.hpp"  // GL prototypes before GLFW
#define GLFW_INCLUDE_NONE
#include <GLFW/glfw3.h>

#include <imgui.h>
#include <imgui_impl_glfw.h>
#include <imgui_impl_opengl3.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <deque>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <eemc/bvh/bvh.hpp>
#include <eemc/emotion_controller.hpp>
#include <eemc/io/model_bundle_json.hpp>
#include <eemc/models/emotion_labels.hpp>
#include <eemc/offline/clip_restyler.hpp>
#include <eemc/offline/sample_motion.hpp>

#include "character_source.hpp"
#include "render/contact_sheet.hpp"
#include "render/png.hpp"

namespace viewer {

using eemc::Pad;
using eemc::Pose;

constexpr int kPanelWidth = 400;
const glm::vec3 kEditedColour(0.86f, 0.46f, 0.20f), kReferenceColour(0.40f, 0.52f, 0.76f);
constexpr float kSky[3] = {0.74f, 0.78f, 0.83f};

struct Options {
  std::string file, screenshot, emotion, models, exportPath;
  int frames = 60, width = 1280, height = 720;
  bool framesGiven = false, physics = false;
};

// Everything that belongs to one opened clip. Heap-allocated: the controller points at the skeleton.
struct Loaded {
  eemc::BvhClip clip;
  std::string name;
  eemc::render::FigureRig rig;
  eemc::render::SideViewBasis basis;
  std::optional<eemc::EmotionController<eemc::Skeleton>> controller;
  double duration() const { return std::max(clip.duration(), clip.frameTime); }
};

// Baseline pose at time t: frames interpolated (translations lerped, rotations slerped).
void poseAt(const eemc::BvhClip& clip, double t, Pose& out, Pose& scratch) {
  const double f = std::clamp(t / clip.frameTime, 0.0, static_cast<double>(clip.frameCount - 1));
  const int f0 = static_cast<int>(std::floor(f)), f1 = std::min(f0 + 1, clip.frameCount - 1);
  const double a = f - f0;
  clip.poseInto(f0, out);
  if (a <= 1e-9 || f1 == f0) return;
  clip.poseInto(f1, scratch);
  for (int j = 0; j < out.jointCount(); ++j) {
    out.translations[j] = glm::mix(out.translations[j], scratch.translations[j], a);
    out.rotations[j] = glm::slerp(out.rotations[j], scratch.rotations[j], a);
  }
}

void section(const char* title) {
  ImGui::Spacing();
  ImGui::TextColored(ImVec4(1.0f, 0.75f, 0.45f, 1.0f), "%s", title);
  ImGui::Separator();
}

ImVec4 distanceColour(double d) {  // green (on a label) .. yellow .. red (far from any)
  const float x = static_cast<float>(std::clamp(d / 0.7, 0.0, 1.0));
  return x < 0.5f ? ImVec4(0.35f + 1.2f * x, 0.92f, 0.35f, 1.0f) : ImVec4(0.95f, 0.92f - 1.4f * (x - 0.5f), 0.30f, 1.0f);
}

class App {
 public:
  explicit App(std::shared_ptr<const eemc::ModelBundle> models) : models_(std::move(models)) {
    editedSource_ = std::make_unique<KinematicSource>();
    referenceSource_ = std::make_unique<KinematicSource>();
    physicsSource_ = makePhysicsSource(models_);
    std::snprintf(exportPath_, sizeof exportPath_, "edited.bvh");
  }

  // Opens a BVH ("" = the bundled walk). On failure the current clip stays and the error is returned.
  eemc::Status open(const std::string& path) {
    auto next = std::make_unique<Loaded>();
    if (path.empty()) {
      next->clip = eemc::makeSampleWalk();
      next->name = "bundled procedural walk";
    } else {
      auto clip = eemc::readBvhFile(path);
      if (!clip) return clip.error();
      next->clip = std::move(clip).value();
      next->name = std::filesystem::path(path).filename().string();
    }
    if (next->clip.frameCount < 2) return eemc::makeError(eemc::ErrorCode::kInvalidArgument, next->name + ": needs at least 2 frames");
    auto rig = eemc::render::makeFigureRig(next->clip.skeleton);
    if (!rig) return eemc::Error{rig.error().code, next->name + ": " + rig.error().message};
    next->rig = std::move(rig).value();
    next->basis = eemc::render::sideViewBasisOf(next->clip, next->rig);
    eemc::ControllerSettings settings;
    settings.intensity = intensity_;
    settings.transitionSeconds = transition_;
    settings.classifyBaseline = true;  // the panel shows the input's reading beside the edit's
    auto ctl = eemc::EmotionController<eemc::Skeleton>::create(next->clip.skeleton, models_, settings);
    if (!ctl) return eemc::Error{ctl.error().code, next->name + ": " + ctl.error().message};
    next->controller.emplace(std::move(ctl).value());
    cur_ = std::move(next);
    confirmed_.reset();  // before startPhysics(), which hands the target to the new simulation
    if (physicsOn_ && !startPhysics()) physicsOn_ = false;
    const int n = cur_->clip.skeleton.jointCount();
    baseline_ = edited_ = shownEdited_ = shownReference_ = scratch_ = Pose(n);
    time_ = 0.0;
    loops_ = 0;
    sinceLoop_ = 1e9;
    history_.clear();
    restartStream(true);
    // Camera: front-right of the walker, looking at both characters.
    const glm::dvec3 d = glm::normalize(0.75 * cur_->basis.forward + 0.65 * cur_->basis.right);
    camera_.yaw = std::atan2(d.x, d.z);
    camera_.panOffset = glm::dvec3(0.0);
    return {};
  }

  eemc::Status confirm(const Pad& pad, std::string name) {
    if (auto st = cur_->controller->setTargetPAD(pad); !st) return st;
    if (physicsOn_) {
      if (auto st = physicsSource_->setTarget(pad); !st) return st;
    }
    confirmed_ = pad;
    confirmedName_ = std::move(name);
    return {};
  }
  void setSliders(const Pad& p) { pad_[0] = p.p, pad_[1] = p.a, pad_[2] = p.d; }

  // One frame of motion time (playback speed already applied by the caller for interactive use).
  void advance(double dt) {
    if (!playing_ || !cur_) return;
    const double step = std::clamp(dt, 1e-4, eemc::kLmaMaxStep);
    time_ += step;
    sinceLoop_ += step;
    if (time_ > cur_->duration()) {
      time_ = std::fmod(time_, cur_->duration());
      ++loops_;
      sinceLoop_ = 0.0;
      restartStream(false);
      return;
    }
    stepCharacters(step);
  }

  void ui(int fbWidth, int fbHeight) {
    ImGui::SetNextWindowPos(ImVec2(static_cast<float>(fbWidth - kPanelWidth), 0.0f));
    ImGui::SetNextWindowSize(ImVec2(static_cast<float>(kPanelWidth), static_cast<float>(fbHeight)));
    ImGui::Begin("EEMC", nullptr, ImGuiWindowFlags_NoMove | ImGuiWindowFlags_NoResize | ImGuiWindowFlags_NoCollapse);
    auto& ctl = *cur_->controller;
    ImGui::TextDisabled("%s, %d frames, %.0f fps", cur_->name.c_str(), cur_->clip.frameCount, 1.0 / cur_->clip.frameTime);

    section("Target emotion (PAD)");
    const char* axes[3] = {"Pleasure", "Arousal", "Dominance"};
    for (int i = 0; i < 3; ++i) {
      if (ImGui::SliderFloat(axes[i], &pad_[i], -1.0f, 1.0f, "%.2f")) pad_[i] = std::round(pad_[i] * 100.0f) / 100.0f;  // step 0.01
    }
    int col = 0;
    const float buttonW = (ImGui::GetContentRegionAvail().x - 4.0f * ImGui::GetStyle().ItemSpacing.x) / 5.0f;
    for (const auto& preset : eemc::kEmotionPresets) {  // every preset (docs/method.md, Emotion labels; Tired and Exhausted are one)
      if (col++ % 5 != 0) ImGui::SameLine();
      if (ImGui::Button(std::string(preset.name).c_str(), ImVec2(buttonW, 0))) setSliders(preset.pad);
    }
    if (ImGui::Button("Confirm", ImVec2(120, 0))) {
      const Pad p{pad_[0], pad_[1], pad_[2]};
      std::string name = "custom";
      for (const auto& preset : eemc::kEmotionPresets)
        if (eemc::padDistance(p, preset.pad) < 1e-4) {
          name = std::string(preset.name);
          break;
        }
      if (auto st = confirm(p, name); !st) say(st.error().message, true);
    }
    ImGui::SameLine();
    if (ImGui::Button("Back to baseline", ImVec2(130, 0))) {
      ctl.clearTarget();
      if (physicsOn_) (void)physicsSource_->setTarget(std::nullopt);
      confirmed_.reset();
    }
    if (ImGui::SliderFloat("Intensity", &intensity_, 0.0f, 1.0f, "%.2f")) {
      (void)ctl.setIntensity(intensity_);
      if (physicsOn_) physicsSource_->setIntensity(intensity_);
    }
    if (ImGui::SliderFloat("Transition (s)", &transition_, 0.0f, 3.0f, "%.2f")) {
      (void)ctl.setTransitionTime(transition_);
      if (physicsOn_) physicsSource_->setTransitionTime(transition_);
    }

    section(physicsOn_ ? "Predicted emotion of the simulated character" : "Predicted emotion of the edited character");
    // Right after a loop or scrub the live estimates restart empty; until the first keyframe the
    // readout holds the previous values (the status row says "stopped").
    // In physics mode: the simulated motion's classification, and the reference stream it tracks.
    eemc::Classification shown = physicsOn_ ? physicsSource_->classify() : ctl.classify();
    eemc::Classification base = physicsOn_ ? physicsSource_->classifyReference() : ctl.baselineClassification();
    if (shown.keyframes > 0)
      lastShown_ = shown, lastBase_ = base;
    else if (lastShown_) {
      const auto status = shown.status;
      shown = *lastShown_, base = *lastBase_;
      shown.status = status, shown.keyframes = 0;
    }
    ImGui::Text("P %+.2f   A %+.2f   D %+.2f", shown.live.p, shown.live.a, shown.live.d);
    ImGui::SameLine();
    ImGui::TextColored(distanceColour(shown.nearest.distance), "%s (%.2f)", std::string(shown.nearest.label->display).c_str(),
                       shown.nearest.distance);
    ImGui::TextDisabled("reference: P %+.2f A %+.2f D %+.2f %s (%.2f)", base.live.p, base.live.a, base.live.d,
                        std::string(base.nearest.label->display).c_str(), base.nearest.distance);
    plot();

    section("Status");
    const char* anim = !playing_ ? "stopped" : (sinceLoop_ < 1.0 ? "looped" : "running");
    ImGui::Text("animation:      %s (loop %d)", anim, loops_);
    ImGui::Text("classification: %s (%lld keyframes)", eemc::toString(shown.status), static_cast<long long>(shown.keyframes));
    ImGui::Text("synthesis:      %s", eemc::toString(synthesisStatus()));
    if (confirmed_)
      ImGui::Text("target:         %s (%+.2f %+.2f %+.2f)", confirmedName_.c_str(), confirmed_->p, confirmed_->a, confirmed_->d);
    else
      ImGui::Text("target:         none (baseline)");
    if (physicsOn_) {
      const PhysicsStatus ps = physicsSource_->status();
      ImGui::Text("physics:        simulated t = %.1f s, fell: %s,", ps.time, ps.fell ? "yes" : "no");
      ImGui::Text("                support force %.0f N (mean %.0f N)", ps.supportForce, ps.supportForceMean);
      if (ps.fell)
        ImGui::TextColored(ImVec4(1.0f, 0.6f, 0.4f, 1.0f), "                fell at %.2f s (restart: toggle off/on or scrub)", ps.fellTime);
      if (!physicsSource_->error().empty()) ImGui::TextColored(ImVec4(1.0f, 0.45f, 0.4f, 1.0f), "physics error: %s", physicsSource_->error().c_str());
    }

    section("Playback");
    if (ImGui::Button(playing_ ? "Pause" : "Play", ImVec2(64, 0))) playing_ = !playing_;
    ImGui::SameLine();
    ImGui::SetNextItemWidth(150);
    ImGui::SliderFloat("Speed", &speed_, 0.1f, 2.0f, "%.2fx");
    float t = static_cast<float>(time_);
    if (ImGui::SliderFloat("Time (s)", &t, 0.0f, static_cast<float>(cur_->duration()), "%.2f")) scrub(t);
    // Physics mode: a scrub restarts the simulation once, when the slider is released (not every drag frame).
    if (physicsOn_ && ImGui::IsItemDeactivatedAfterEdit() && !startPhysics()) physicsOn_ = false;
    ImGui::Checkbox("Camera follows", &follow_);
    ImGui::SameLine();
    {
      ImGui::BeginDisabled(physicsSource_ == nullptr);
      bool physics = physicsOn_;
      if (ImGui::Checkbox("Physics mode", &physics)) setPhysics(physics);
      ImGui::EndDisabled();
      if (ImGui::IsItemHovered(ImGuiHoveredFlags_AllowWhenDisabled))
        ImGui::SetTooltip("%s", physicsSource_ ? "a Bullet-simulated body tracks the edited pose (stable PD, 30 Hz control); scrubbing restarts it"
                                               : kPhysicsUnavailable);
    }
    ImGui::TextDisabled("mouse: drag orbit, right drag pan, wheel zoom; space: play");

    section("Files");
    ImGui::SetNextItemWidth(260);
    ImGui::InputText("##open", openPath_, sizeof openPath_);
    ImGui::SameLine();
    if (ImGui::Button("Open BVH")) requestOpen(openPath_);
    ImGui::TextDisabled("or drop a .bvh on the window (no native dialog)");
    ImGui::SetNextItemWidth(260);
    ImGui::InputText("##export", exportPath_, sizeof exportPath_);
    ImGui::SameLine();
    if (ImGui::Button("Export edit")) exportEdit();
    if (!message_.empty()) {
      ImGui::PushTextWrapPos(0.0f);
      ImGui::TextColored(messageError_ ? ImVec4(1.0f, 0.45f, 0.4f, 1.0f) : ImVec4(0.6f, 0.9f, 0.6f, 1.0f), "%s", message_.c_str());
      ImGui::PopTextWrapPos();
    }
    ImGui::End();
  }

  void render3d(Scene& scene, int fbWidth, int fbHeight) {
    const int w = std::max(1, fbWidth - kPanelWidth), h = fbHeight;
    const Loaded& c = *cur_;
    const glm::dvec3 refOffset = -1.1 * c.basis.right;
    eemc::render::figureFrameFromPose(c.clip.skeleton, shownEdited_, frameEdited_);
    eemc::render::figureFrameFromPose(c.clip.skeleton, shownReference_, frameReference_);
    if (follow_) {
      const glm::dvec3 mid = 0.5 * (frameEdited_.pelvis + frameReference_.pelvis + refOffset);
      camera_.target = glm::dvec3(mid.x, 0.85, mid.z);
    }
    scene.begin(camera_, 0, 0, w, h);
    scene.drawGround(camera_.focus());
    scene.drawCharacter(c.rig, c.clip.skeleton, frameEdited_, glm::dvec3(0.0), c.basis.ground, kEditedColour);
    scene.drawCharacter(c.rig, c.clip.skeleton, frameReference_, refOffset, c.basis.ground, kReferenceColour);
    // Name tags above the heads.
    ImDrawList* dl = ImGui::GetForegroundDrawList();
    auto tag = [&](const eemc::render::FigureFrame& fr, const glm::dvec3& offset, const std::string& text, ImU32 colour) {
      const glm::dvec3 head = eemc::render::headCentre(c.rig, fr, c.clip.skeleton) + offset + glm::dvec3(0.0, 0.32 - c.basis.ground, 0.0);
      const glm::dvec3 s = scene.project(head, w, h);
      if (s.z < -1.0 || s.z > 1.0) return;
      const ImVec2 size = ImGui::CalcTextSize(text.c_str());
      const ImVec2 p(static_cast<float>(s.x) - 0.5f * size.x, static_cast<float>(s.y));
      dl->AddRectFilled(ImVec2(p.x - 4, p.y - 2), ImVec2(p.x + size.x + 4, p.y + size.y + 2), IM_COL32(20, 20, 20, 170), 3.0f);
      dl->AddText(p, colour, text.c_str());
    };
    const std::string who = physicsOn_ ? "simulated" : "edited";
    tag(frameEdited_, glm::dvec3(0.0), confirmed_ ? who + ": " + confirmedName_ : who + " (no target)", IM_COL32(255, 170, 110, 255));
    tag(frameReference_, refOffset, "reference", IM_COL32(160, 190, 255, 255));
  }

  void handleInput(GLFWwindow* window) {
    ImGuiIO& io = ImGui::GetIO();
    if (!io.WantCaptureMouse) {
      if (ImGui::IsMouseDragging(ImGuiMouseButton_Left)) camera_.orbit(io.MouseDelta.x, io.MouseDelta.y);
      if (ImGui::IsMouseDragging(ImGuiMouseButton_Right) || ImGui::IsMouseDragging(ImGuiMouseButton_Middle)) {
        camera_.pan(io.MouseDelta.x, io.MouseDelta.y);
      }
      if (io.MouseWheel != 0.0f) camera_.zoom(io.MouseWheel);
    }
    if (!io.WantCaptureKeyboard && ImGui::IsKeyPressed(ImGui::GetKeyIndex(ImGuiKey_Space))) playing_ = !playing_;
    (void)window;
  }

  void requestOpen(const std::string& path) { pendingOpen_ = path; }
  void processPendingOpen() {
    if (!pendingOpen_) return;
    const std::string path = *pendingOpen_;
    pendingOpen_.reset();
    std::snprintf(openPath_, sizeof openPath_, "%s", path.c_str());
    if (auto st = open(path); !st)
      say(st.error().message, true);
    else
      say("opened " + path, false);
  }

  // The Export button's action, for headless runs: true when the file was written.
  bool exportTo(const std::string& path) {
    std::snprintf(exportPath_, sizeof exportPath_, "%s", path.c_str());
    exportEdit();
    return !messageError_;
  }

  // Physics mode on/off; false (with a message) when the simulation cannot start.
  bool setPhysics(bool on) {
    if (on == physicsOn_) return true;
    history_.clear();
    lastShown_.reset();
    lastBase_.reset();
    if (!on) {
      physicsOn_ = false;
      physicsSource_->stop();
      return true;  // the kinematic controller kept running: its edit is shown again at once
    }
    if (!physicsSource_) {
      say(kPhysicsUnavailable, true);
      return false;
    }
    if (!startPhysics()) return false;
    physicsOn_ = true;
    physicsSource_->step(edited_, 0.0, shownEdited_);  // the start state, before the next frame's step
    physicsSource_->referencePose(shownReference_);
    return true;
  }
  bool physicsOn() const { return physicsOn_; }
  PhysicsStatus physicsStatus() const { return physicsOn_ ? physicsSource_->status() : PhysicsStatus{}; }
  eemc::Classification classification() const { return physicsOn_ ? physicsSource_->classify() : cur_->controller->classify(); }
  eemc::SynthesisStatus synthesisStatus() const { return physicsOn_ ? physicsSource_->synthesisStatus() : cur_->controller->synthesisStatus(); }

  float speed() const { return speed_; }
  const Loaded& current() const { return *cur_; }
  double time() const { return time_; }
  std::optional<Pad> confirmed() const { return confirmed_; }
  const std::string& confirmedName() const { return confirmedName_; }

 private:
  void say(std::string m, bool error) {
    message_ = std::move(m);
    messageError_ = error;
    std::fprintf(error ? stderr : stdout, "eemc-viewer: %s\n", message_.c_str());
  }

  // (Re)starts the simulation on the current clip with the current target and settings.
  bool startPhysics() {
    const auto t0 = std::chrono::steady_clock::now();
    if (auto st = physicsSource_->start(cur_->clip, confirmed_, intensity_, transition_); !st) {
      say("physics: " + st.error().message, true);
      return false;
    }
    const double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    char buf[160];
    std::snprintf(buf, sizeof buf, "physics: simulation started on %s in %.0f ms", cur_->name.c_str(), ms);
    say(buf, false);
    return true;
  }

  // Loop, scrub or new clip: the controller and the character sources start a new stream. The
  // simulation is not restarted at a loop (it loops the reference itself and keeps walking).
  void restartStream(bool fresh) {
    auto& ctl = *cur_->controller;
    if (!fresh) ctl.resetStream();
    poseAt(cur_->clip, time_, baseline_, scratch_);
    editedSource_->reset(cur_->clip.skeleton, baseline_);
    referenceSource_->reset(cur_->clip.skeleton, baseline_);
    stepCharacters(cur_->clip.frameTime);
  }
  void stepCharacters(double step) {
    auto& ctl = *cur_->controller;
    poseAt(cur_->clip, time_, baseline_, scratch_);
    if (auto st = ctl.update(baseline_, step, edited_); !st) say(st.error().message, true);
    if (physicsOn_) {
      // The simulated body, and the reference it tracks at the same simulated time (kinematic).
      physicsSource_->step(edited_, step, shownEdited_);
      physicsSource_->referencePose(shownReference_);
    } else {
      editedSource_->step(edited_, step, shownEdited_);
      referenceSource_->step(baseline_, step, shownReference_);
    }
    clock_ += step;
    const eemc::Classification k = classification();
    if (k.keyframes > 0) history_.push_back({clock_, k.live, confirmed_});
    while (!history_.empty() && history_.front().t < clock_ - kPlotSeconds) history_.pop_front();
  }
  void scrub(double t) {
    time_ = std::clamp(t, 0.0, cur_->duration());
    restartStream(false);
  }

  void plot() {
    const ImVec2 size(ImGui::GetContentRegionAvail().x, 100.0f);
    const ImVec2 p0 = ImGui::GetCursorScreenPos(), p1(p0.x + size.x, p0.y + size.y);
    ImDrawList* dl = ImGui::GetWindowDrawList();
    dl->AddRectFilled(p0, p1, IM_COL32(28, 30, 36, 255));
    auto yOf = [&](double v) { return p0.y + static_cast<float>((1.0 - (v + 1.0) * 0.5) * size.y); };
    auto xOf = [&](double t) { return p0.x + static_cast<float>((t - (clock_ - kPlotSeconds)) / kPlotSeconds * size.x); };
    dl->AddLine(ImVec2(p0.x, yOf(0.0)), ImVec2(p1.x, yOf(0.0)), IM_COL32(90, 90, 90, 255));
    const ImU32 colours[3] = {IM_COL32(255, 110, 110, 255), IM_COL32(110, 220, 110, 255), IM_COL32(120, 160, 255, 255)};
    for (int axis = 0; axis < 3; ++axis) {
      auto value = [axis](const Pad& p) { return axis == 0 ? p.p : (axis == 1 ? p.a : p.d); };
      std::vector<ImVec2> line;
      for (const auto& s : history_) line.emplace_back(xOf(s.t), yOf(value(s.pad)));
      if (line.size() > 1) dl->AddPolyline(line.data(), static_cast<int>(line.size()), colours[axis], 0, 2.0f);
      // The target over time, dashed.
      for (std::size_t i = 0; i + 1 < history_.size(); i += 2) {
        if (!history_[i].target) continue;
        const float y = yOf(value(*history_[i].target));
        dl->AddLine(ImVec2(xOf(history_[i].t), y), ImVec2(xOf(history_[i + 1].t), y), colours[axis] & IM_COL32(255, 255, 255, 150), 1.0f);
      }
    }
    dl->AddText(ImVec2(p0.x + 4, p0.y + 2), IM_COL32(200, 200, 200, 255), "+1");
    dl->AddText(ImVec2(p0.x + 4, p1.y - 16), IM_COL32(200, 200, 200, 255), "-1");
    dl->AddText(ImVec2(p1.x - 150, p0.y + 2), colours[0], "P");
    dl->AddText(ImVec2(p1.x - 138, p0.y + 2), colours[1], "A");
    dl->AddText(ImVec2(p1.x - 126, p0.y + 2), colours[2], "D");
    dl->AddText(ImVec2(p1.x - 112, p0.y + 2), IM_COL32(170, 170, 170, 255), "- - target");
    ImGui::Dummy(size);
    ImGui::TextDisabled("live estimate, last %.0f s of motion", kPlotSeconds);
  }

  void exportEdit() {
    if (!confirmed_) return say("export: Confirm a target emotion first (the export is the full edit, as `eemc edit` writes)", true);
    eemc::ControllerSettings s;
    s.intensity = intensity_;
    s.transitionSeconds = transition_;
    auto r = eemc::restyleClip(cur_->clip, models_, *confirmed_, s);
    if (!r) return say("export: " + r.error().message, true);
    if (auto st = eemc::writeBvhFile(exportPath_, r->clip); !st) return say("export: " + st.error().message, true);
    const auto nearest = eemc::nearestEmotionLabel(r->after);
    char buf[256];
    std::snprintf(buf, sizeof buf, " (clip-final %+.2f %+.2f %+.2f, %s)", r->after.p, r->after.a, r->after.d,
                  std::string(nearest.label->display).c_str());
    say(std::string("wrote ") + exportPath_ + buf, false);
  }

  struct Sample {
    double t;
    Pad pad;
    std::optional<Pad> target;
  };
  static constexpr double kPlotSeconds = 10.0;

  std::shared_ptr<const eemc::ModelBundle> models_;
  std::unique_ptr<Loaded> cur_;
  std::unique_ptr<CharacterSource> editedSource_, referenceSource_;
  std::unique_ptr<PhysicsSource> physicsSource_;  // nullptr when the viewer is built without physics
  bool physicsOn_ = false;
  Pose baseline_, edited_, shownEdited_, shownReference_, scratch_;
  eemc::render::FigureFrame frameEdited_, frameReference_;
  double time_ = 0.0, sinceLoop_ = 1e9, clock_ = 0.0;
  int loops_ = 0;
  bool playing_ = true, follow_ = true;
  float speed_ = 1.0f, intensity_ = 1.0f, transition_ = 0.5f;
  float pad_[3] = {0.05f, -0.05f, 0.0f};
  std::optional<Pad> confirmed_;
  std::string confirmedName_;
  std::optional<eemc::Classification> lastShown_, lastBase_;
  std::deque<Sample> history_;
  OrbitCamera camera_;
  std::optional<std::string> pendingOpen_;
  char openPath_[1024] = {}, exportPath_[1024] = {};
  std::string message_;
  bool messageError_ = false;
};

// An offscreen target for screenshots: multisampled colour + depth, resolved into a plain one.
struct Offscreen {
  GLuint msFbo = 0, msColour = 0, msDepth = 0, fbo = 0, colour = 0;
  int w = 0, h = 0;
  Offscreen() = default;
  Offscreen(const Offscreen&) = delete;
  Offscreen& operator=(const Offscreen&) = delete;
  ~Offscreen() {  // while the context is current (it outlives the scope that holds this)
    if (fbo) glDeleteFramebuffers(1, &fbo);
    if (msFbo) glDeleteFramebuffers(1, &msFbo);
    for (GLuint* rb : {&colour, &msColour, &msDepth})
      if (*rb) glDeleteRenderbuffers(1, rb);
  }
  bool create(int width, int height) {
    w = width;
    h = height;
    GLint maxSamples = 0;
    glGetIntegerv(GL_MAX_SAMPLES, &maxSamples);
    const GLsizei samples = std::min(4, static_cast<int>(maxSamples));
    glGenRenderbuffers(1, &msColour);
    glBindRenderbuffer(GL_RENDERBUFFER, msColour);
    glRenderbufferStorageMultisample(GL_RENDERBUFFER, samples, GL_RGBA8, w, h);
    glGenRenderbuffers(1, &msDepth);
    glBindRenderbuffer(GL_RENDERBUFFER, msDepth);
    glRenderbufferStorageMultisample(GL_RENDERBUFFER, samples, GL_DEPTH_COMPONENT24, w, h);
    glGenFramebuffers(1, &msFbo);
    glBindFramebuffer(GL_FRAMEBUFFER, msFbo);
    glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_RENDERBUFFER, msColour);
    glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_DEPTH_ATTACHMENT, GL_RENDERBUFFER, msDepth);
    if (glCheckFramebufferStatus(GL_FRAMEBUFFER) != GL_FRAMEBUFFER_COMPLETE) return false;
    glGenRenderbuffers(1, &colour);
    glBindRenderbuffer(GL_RENDERBUFFER, colour);
    glRenderbufferStorage(GL_RENDERBUFFER, GL_RGBA8, w, h);
    glGenFramebuffers(1, &fbo);
    glBindFramebuffer(GL_FRAMEBUFFER, fbo);
    glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_RENDERBUFFER, colour);
    const bool ok = glCheckFramebufferStatus(GL_FRAMEBUFFER) == GL_FRAMEBUFFER_COMPLETE;
    glBindFramebuffer(GL_FRAMEBUFFER, 0);
    return ok;
  }
  eemc::render::Image read() {
    glBindFramebuffer(GL_READ_FRAMEBUFFER, msFbo);
    glBindFramebuffer(GL_DRAW_FRAMEBUFFER, fbo);
    glBlitFramebuffer(0, 0, w, h, 0, 0, w, h, GL_COLOR_BUFFER_BIT, GL_NEAREST);
    glBindFramebuffer(GL_READ_FRAMEBUFFER, fbo);
    std::vector<std::uint8_t> rgba(static_cast<std::size_t>(w) * h * 4);
    glPixelStorei(GL_PACK_ALIGNMENT, 1);
    glReadPixels(0, 0, w, h, GL_RGBA, GL_UNSIGNED_BYTE, rgba.data());
    glBindFramebuffer(GL_FRAMEBUFFER, 0);
    eemc::render::Image img(w, h);
    for (int y = 0; y < h; ++y)
      for (int x = 0; x < w; ++x) {
        const std::uint8_t* p = &rgba[(static_cast<std::size_t>(h - 1 - y) * w + x) * 4];  // GL rows are bottom-up
        img.set(x, y, {p[0], p[1], p[2]});
      }
    return img;
  }
};

std::string glfwError;
void onGlfwError(int, const char* description) { glfwError = description ? description : "unknown GLFW error"; }
void onDrop(GLFWwindow* window, int count, const char** paths) {
  if (count > 0) static_cast<App*>(glfwGetWindowUserPointer(window))->requestOpen(paths[0]);
}

constexpr const char* kUsage =
    "usage: eemc-viewer [FILE.bvh] [--models DIR] [--emotion NAME]\n"
    "       eemc-viewer [FILE.bvh] --screenshot OUT.png [--frames N] [--emotion NAME] [--size WxH] [--export EDIT.bvh] [--physics]\n";
int usage(const std::string& message) {
  std::fprintf(stderr, "eemc-viewer: usage error: %s\n%s", message.c_str(), kUsage);
  return 2;
}

int run(int argc, char** argv) {
  Options o;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto value = [&](std::string& out) {
      if (i + 1 >= argc) return false;
      out = argv[++i];
      return true;
    };
    std::string v;
    if (a == "-h" || a == "--help") {
      std::printf("%s", kUsage);
      return 0;
    }
    if (a == "--screenshot") {
      if (!value(o.screenshot)) return usage("--screenshot needs a file");
    } else if (a == "--emotion") {
      if (!value(o.emotion)) return usage("--emotion needs a name");
    } else if (a == "--models") {
      if (!value(o.models)) return usage("--models needs a directory");
    } else if (a == "--export") {
      if (!value(o.exportPath)) return usage("--export needs a file");
    } else if (a == "--physics")
      o.physics = true;
    else if (a == "--frames") {
      if (!value(v)) return usage("--frames needs a number");
      char* end = nullptr;
      const long n = std::strtol(v.c_str(), &end, 10);
      if (end == v.c_str() || *end || n < 1 || n > 100000) return usage("--frames must be an integer in [1, 100000]");
      o.frames = static_cast<int>(n);
      o.framesGiven = true;
    } else if (a == "--size") {
      if (!value(v) || std::sscanf(v.c_str(), "%dx%d", &o.width, &o.height) != 2 || o.width < 640 || o.height < 480 || o.width > 4096 ||
          o.height > 4096)
        return usage("--size must be WIDTHxHEIGHT, at least 640x480");
    } else if (!a.empty() && a[0] == '-')
      return usage("unknown option " + a);
    else if (o.file.empty())
      o.file = a;
    else
      return usage("one BVH file at most");
  }
  if (o.framesGiven && o.screenshot.empty()) return usage("--frames goes with --screenshot");
  if (!o.exportPath.empty() && (o.screenshot.empty() || o.emotion.empty())) return usage("--export goes with --screenshot and --emotion");
  std::optional<eemc::EmotionPreset> preset;
  if (!o.emotion.empty()) {
    auto p = eemc::findEmotionPreset(o.emotion);
    if (!p) {
      std::fprintf(stderr, "eemc-viewer: error: %s\n", p.error().message.c_str());
      return 1;
    }
    preset = *p;
  }
  std::string models = o.models;
  if (models.empty()) {
    const char* env = std::getenv("EEMC_MODELS");
    models = env && *env ? env : std::string(EEMC_SOURCE_DIR) + "/models";
  }
  if (std::filesystem::is_directory(models)) models += "/eemc-models.json";
  auto bundle = eemc::loadModelBundle(models);
  if (!bundle) {
    std::fprintf(stderr, "eemc-viewer: error: %s\n", bundle.error().message.c_str());
    return 1;
  }
  App app(std::make_shared<const eemc::ModelBundle>(std::move(bundle).value()));
  if (auto st = app.open(o.file); !st) {
    std::fprintf(stderr, "eemc-viewer: error: %s\n", st.error().message.c_str());
    return 1;
  }
  if (preset) {
    app.setSliders(preset->pad);
    if (auto st = app.confirm(preset->pad, std::string(preset->name)); !st) return 1;
  }
  if (o.physics && !app.setPhysics(true)) return 1;  // the message names the cause (e.g. built without Bullet)

  const bool headless = !o.screenshot.empty();
  glfwSetErrorCallback(onGlfwError);
  if (!glfwInit()) {
    std::fprintf(stderr,
                 "eemc-viewer: error: cannot initialise GLFW (%s); no display? For headless screenshots run under "
                 "xvfb-run -a -s \"-screen 0 %dx%dx24\"\n",
                 glfwError.c_str(), o.width, o.height);
    return 1;
  }
  glfwWindowHint(GLFW_CONTEXT_VERSION_MAJOR, 3);
  glfwWindowHint(GLFW_CONTEXT_VERSION_MINOR, 3);
  glfwWindowHint(GLFW_OPENGL_PROFILE, GLFW_OPENGL_CORE_PROFILE);
  glfwWindowHint(GLFW_OPENGL_FORWARD_COMPAT, GLFW_TRUE);
  glfwWindowHint(GLFW_SAMPLES, headless ? 0 : 4);
  if (headless) glfwWindowHint(GLFW_VISIBLE, GLFW_FALSE);
  GLFWwindow* window = glfwCreateWindow(o.width, o.height, "EEMC viewer", nullptr, nullptr);
  if (!window) {
    std::fprintf(stderr, "eemc-viewer: error: cannot create an OpenGL 3.3 core window (%s)\n", glfwError.c_str());
    glfwTerminate();
    return 1;
  }
  glfwMakeContextCurrent(window);
  glfwSwapInterval(headless ? 0 : 1);
  glfwSetWindowUserPointer(window, &app);
  glfwSetDropCallback(window, onDrop);

  IMGUI_CHECKVERSION();
  ImGui::CreateContext();
  ImGui::GetIO().IniFilename = nullptr;  // never writes imgui.ini into the working directory
  ImGui::StyleColorsDark();
  ImGui_ImplGlfw_InitForOpenGL(window, true);
  ImGui_ImplOpenGL3_Init("#version 330 core");

  int status = 0;
  {
    Scene scene;
    std::string error;
    if (!scene.init(error)) {
      std::fprintf(stderr, "eemc-viewer: error: %s\n", error.c_str());
      status = 1;
    }
    int fbW = o.width, fbH = o.height;
    if (headless) {
      glfwGetFramebufferSize(window, &fbW, &fbH);
      if (fbW <= 0 || fbH <= 0) fbW = o.width, fbH = o.height;
    }
    Offscreen offscreen;
    if (!status && headless && !offscreen.create(fbW, fbH)) {
      std::fprintf(stderr, "eemc-viewer: error: cannot create an offscreen framebuffer\n");
      status = 1;
    }
    const auto t0 = std::chrono::steady_clock::now();
    double last = glfwGetTime();
    for (int frame = 0; !status && !glfwWindowShouldClose(window); ++frame) {
      glfwPollEvents();
      app.processPendingOpen();
      if (headless) {
        if (frame > 0) app.advance(app.current().clip.frameTime);
      } else {
        const double now = glfwGetTime();
        app.advance(std::min(0.1, now - last) * app.speed());
        last = now;
        glfwGetFramebufferSize(window, &fbW, &fbH);
      }
      ImGui_ImplOpenGL3_NewFrame();
      ImGui_ImplGlfw_NewFrame();
      if (headless) ImGui::GetIO().DisplaySize = ImVec2(static_cast<float>(fbW), static_cast<float>(fbH));
      ImGui::NewFrame();
      if (!headless) app.handleInput(window);
      app.ui(fbW, fbH);
      glBindFramebuffer(GL_FRAMEBUFFER, headless ? offscreen.msFbo : 0);
      glViewport(0, 0, fbW, fbH);
      glClearColor(kSky[0], kSky[1], kSky[2], 1.0f);
      glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
      app.render3d(scene, fbW, fbH);
      ImGui::Render();
      glViewport(0, 0, fbW, fbH);
      ImGui_ImplOpenGL3_RenderDrawData(ImGui::GetDrawData());
      if (headless && frame >= o.frames) {
        const eemc::render::Image img = offscreen.read();
        if (auto st = eemc::render::writePngFile(o.screenshot, img); !st) {
          std::fprintf(stderr, "eemc-viewer: error: %s\n", st.error().message.c_str());
          status = 1;
          break;
        }
        const eemc::Classification k = app.classification();
        const double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
        std::printf(
            "eemc-viewer: %d frames of %s (t = %.2f s), target %s, synthesis %s, classification %s, "
            "live P %+.2f A %+.2f D %+.2f (%s, distance %.2f); wrote %s (%dx%d) in %.0f ms\n",
            o.frames, app.current().name.c_str(), app.time(), app.confirmed() ? app.confirmedName().c_str() : "none",
            eemc::toString(app.synthesisStatus()), eemc::toString(k.status), k.live.p, k.live.a, k.live.d,
            std::string(k.nearest.label->display).c_str(), k.nearest.distance, o.screenshot.c_str(), img.width(), img.height(), ms);
        if (app.physicsOn()) {
          const PhysicsStatus ps = app.physicsStatus();
          std::printf(
              "physics: active, simulated %.2f s, fell %s, support force %.0f N (mean %.0f N), tracking error %.1f deg, "
              "%ld control steps, %ld dropped\n",
              ps.time, ps.fell ? "yes" : "no", ps.supportForce, ps.supportForceMean, ps.trackingErrorDeg, ps.controlSteps, ps.droppedSteps);
        }
        if (!o.exportPath.empty() && !app.exportTo(o.exportPath)) status = 1;
        break;
      }
      if (!headless)
        glfwSwapBuffers(window);
      else
        glFinish();  // no swap offscreen: without it Mesa queues every frame's commands (GBs over 600 frames)
    }
  }
  ImGui_ImplOpenGL3_Shutdown();
  ImGui_ImplGlfw_Shutdown();
  ImGui::DestroyContext();
  glfwDestroyWindow(window);
  glfwTerminate();
  return status;
}

}  // namespace viewer

int main(int argc, char** argv) { return viewer::run(argc, argv); }

// eemc render (arguments: kCommands in commands.hpp): a contact sheet of K evenly spaced poses per clip
// (capsule figures, side view by default), one row per clip. No GL needed.
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <sstream>

#include <eemc/bvh/bvh.hpp>

#include "cli_output.hpp"
#include "cli_util.hpp"
#include "commands.hpp"
#include "render/contact_sheet.hpp"
#include "render/png.hpp"

namespace eemc::cli {

namespace {
constexpr Option kOptions[] = {{"-o", "OUT.png", "the PNG to write", OptionKind::kText, 0, 0, {}, {}, 0, true},
                               {"--frames", "K", "poses per clip", OptionKind::kInteger, 1, render::kMaxSheetFrames},
                               {"--labels", "A,B,...", "one label per clip"},
                               {"--ghost", "", "draw the first clip faintly behind each of the others", OptionKind::kSwitch},
                               {"--view", "", "camera", OptionKind::kChoice, 0, 0, "side|front"},
                               {"--cell", "WxH", "pixels per pose, e.g. 130x230"},
                               {"--title", "TEXT", "a line above the sheet"}};
}  // namespace

static int runRender(int argc, char** argv) {
  Args args = parseArgs(argc, argv, kRenderCommand);
  if (!args.error.empty()) return usageError(args.error);
  if (args.positional.empty()) return usageError("render needs at least one input BVH file");
  const auto out = args.get("-o");
  BvhReadOptions readOptions;
  if (auto e = parseBvhReadOptions(args, readOptions); !e.empty()) return usageError(e);
  render::SheetOptions options;
  args.integer("--frames", options.frames);
  if (auto c = args.get("--cell")) {
    const auto x = c->find('x');
    if (x == std::string::npos || !parseInt(c->substr(0, x), options.cellWidth) || !parseInt(c->substr(x + 1), options.cellHeight))
      return usageError("--cell must be WIDTHxHEIGHT in pixels, e.g. 130x230");
  }
  if (static_cast<int>(args.positional.size()) > render::kMaxSheetClips)
    return usageError("render takes at most " + std::to_string(render::kMaxSheetClips) + " clips");
  std::vector<std::string> labels;
  if (auto l = args.get("--labels")) {
    std::stringstream ss(*l);
    std::string part;
    while (std::getline(ss, part, ',')) {
      if (part.size() > 60) return usageError("--labels: each label is limited to 60 characters");
      labels.push_back(part);
    }
    if (labels.size() != args.positional.size())
      return usageError("--labels needs one comma-separated label per input (" + std::to_string(args.positional.size()) + "), got " +
                        std::to_string(labels.size()));
  }
  options.ghostFirst = args.has("--ghost");
  if (auto v = args.get("--view")) {
    options.view = *v == "front" ? render::SheetView::kFront : render::SheetView::kSide;
  }
  if (auto t = args.get("--title")) {
    if (t->size() > 200) return usageError("--title is limited to 200 characters");
    options.title = *t;
  }

  const auto t0 = std::chrono::steady_clock::now();
  std::vector<BvhClip> clips;
  clips.reserve(args.positional.size());
  for (const auto& path : args.positional) {
    auto clip = readBvhFile(path, readOptions);
    if (!clip) return fail(clip.error());
    clips.push_back(std::move(clip).value());
  }
  std::vector<render::SheetClip> sheet;
  for (std::size_t i = 0; i < clips.size(); ++i)
    sheet.push_back({&clips[i], labels.empty() ? std::filesystem::path(args.positional[i]).stem().string() : labels[i]});
  auto image = render::renderContactSheet(sheet, options);
  if (!image) {
    if (image.error().code == ErrorCode::kInvalidArgument) return usageError(image.error().message);
    return fail(image.error());
  }
  if (auto st = render::writePngFile(*out, *image, cliWriteOptions()); !st) return fail(st.error());
  const double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  std::printf("wrote %s (%dx%d, %zu clip%s x %d frames, %.0f ms)\n", out->c_str(), image->width(), image->height(), clips.size(),
              clips.size() == 1 ? "" : "s", options.frames, ms);
  return 0;
}

extern const Command kRenderCommand{"render", "IN.bvh [IN2.bvh ...]", "contact sheet of evenly spaced poses per clip", kOptions, true, runRender};

}  // namespace eemc::cli

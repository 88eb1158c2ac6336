// eemc-viewer-check SHOT.png [--panel-width W] [--min-edited N] [--min-reference N] [--min-panel F]:
// checks a viewer screenshot is not trivial. The scene (left of the UI panel) must hold pixels of
// the edited character (orange) and of the reference (blue); the panel (right W pixels) must be
// mostly ImGui's dark window background with light text on it. Prints the counts; exit 0 if all
// pass, 1 if not (or the file is not a readable PNG).
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>

#include "render/png_read.hpp"

int main(int argc, char** argv) {
  if (argc < 2) {
    std::fprintf(stderr, "usage: eemc-viewer-check SHOT.png [--panel-width W] [--min-edited N] [--min-reference N] [--min-panel F]\n");
    return 2;
  }
  int panelWidth = 400;
  long minEdited = 1500, minReference = 1500;
  double minPanel = 0.5;
  for (int i = 2; i + 1 < argc; i += 2) {
    if (!std::strcmp(argv[i], "--panel-width"))
      panelWidth = std::atoi(argv[i + 1]);
    else if (!std::strcmp(argv[i], "--min-edited"))
      minEdited = std::atol(argv[i + 1]);
    else if (!std::strcmp(argv[i], "--min-reference"))
      minReference = std::atol(argv[i + 1]);
    else if (!std::strcmp(argv[i], "--min-panel"))
      minPanel = std::atof(argv[i + 1]);
    else {
      std::fprintf(stderr, "eemc-viewer-check: unknown option %s\n", argv[i]);
      return 2;
    }
  }
  auto img = eemc::render::readPngFile(argv[1]);
  if (!img) {
    std::fprintf(stderr, "eemc-viewer-check: %s\n", img.error().message.c_str());
    return 1;
  }
  const int w = img->width(), h = img->height(), sceneW = w - panelWidth;
  if (sceneW <= 0) {
    std::fprintf(stderr, "eemc-viewer-check: image narrower than the panel\n");
    return 1;
  }
  long edited = 0, reference = 0, panelDark = 0, panelText = 0, sceneOther = 0;
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const auto p = img->at(x, y);
      const int r = p.r, g = p.g, b = p.b;
      if (x < sceneW) {
        if (r > 110 && r - b > 70 && r - g > 25)
          ++edited;  // lit orange capsules
        else if (b > 90 && b - r > 45 && b - g > 20)
          ++reference;  // lit blue capsules
        else
          ++sceneOther;
      } else {
        if (r < 45 && g < 45 && b < 50)
          ++panelDark;  // ImGui window background
        else if (r > 215 && g > 215 && b > 215)
          ++panelText;  // light text (ImGui draws it white)
      }
    }
  const double panelArea = static_cast<double>(panelWidth) * h;
  const double darkShare = panelDark / panelArea;
  const bool ok = edited >= minEdited && reference >= minReference && darkShare >= minPanel && panelText >= 800;
  std::printf(
      "eemc-viewer-check: %dx%d; scene: edited-character pixels %ld (min %ld), reference pixels %ld (min %ld), other %ld; "
      "panel: dark background %.1f%% (min %.0f%%), text pixels %ld (min 800) -> %s\n",
      w, h, edited, minEdited, reference, minReference, sceneOther, 100.0 * darkShare, 100.0 * minPanel, panelText, ok ? "PASS" : "FAIL");
  return ok ? 0 : 1;
}

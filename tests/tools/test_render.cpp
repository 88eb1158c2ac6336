// The software renderer behind `eemc render` and the viewer's screenshots: PNG encoding (decoded
// back by an independent reader), the anti-aliased rasteriser, the 5x7 font and contact sheets.
#include <cmath>
#include <cstdint>
#include <set>

#include <catch2/catch.hpp>

#include <eemc/bvh/bvh.hpp>
#include <eemc/offline/sample_motion.hpp>

#include "render/contact_sheet.hpp"
#include "render/png.hpp"
#include "render/png_read.hpp"
#include "support/png_test_decode.hpp"
#include "support/shared_data.hpp"

using namespace eemc;
using namespace eemc::render;

namespace {
// Pixels whose colour is not the background.
int inkCount(const Image& img, Rgb background, Rect r) {
  int n = 0;
  for (int y = r.y0; y < r.y1; ++y)
    for (int x = r.x0; x < r.x1; ++x) n += !(img.at(x, y) == background);
  return n;
}
}  // namespace

TEST_CASE("PNG: encodes RGB losslessly, every chunk CRC and the IHDR check out", "[render][png]") {
  // Gradients, noise, flat areas and edges, so that every scanline filter gets chosen somewhere.
  Image img(67, 41, {255, 255, 255});
  std::uint32_t seed = 12345;
  for (int y = 0; y < img.height(); ++y)
    for (int x = 0; x < img.width(); ++x) {
      seed = seed * 1664525u + 1013904223u;
      if (y < 10)
        img.set(x, y, {static_cast<std::uint8_t>(x * 3), static_cast<std::uint8_t>(y * 20), 7});
      else if (y < 20)
        img.set(x, y, {static_cast<std::uint8_t>(seed >> 24), static_cast<std::uint8_t>(seed >> 16), static_cast<std::uint8_t>(seed >> 8)});
      else if (y < 30)
        img.set(x, y, {static_cast<std::uint8_t>(x * y), static_cast<std::uint8_t>(255 - x), static_cast<std::uint8_t>((x + y) * 5)});
    }
  auto png = encodePng(img);
  REQUIRE(png.ok());
  const test::DecodedPng d = test::decodePng(*png);
  CHECK(d.width == 67);
  CHECK(d.height == 41);
  CHECK(d.chunks == 3);
  CHECK(d.rgb == img.data());

  std::set<int> filters;
  const auto raw = pngFilteredScanlines(img);
  for (int y = 0; y < img.height(); ++y) filters.insert(raw[static_cast<std::size_t>(y) * (67 * 3 + 1)]);
  CHECK(filters.size() >= 3);

  // A corrupted byte is caught by the CRC (the reader is not just trusting the writer).
  std::string bad = *png;
  bad[20] ^= 0x01;  // inside IHDR's data
  const auto* b = reinterpret_cast<const std::uint8_t*>(bad.data());
  CHECK(test::bitwiseCrc32(b + 12, 17) != ((std::uint32_t(b[29]) << 24) | (std::uint32_t(b[30]) << 16) | (std::uint32_t(b[31]) << 8) | b[32]));
}

TEST_CASE("PNG: empty images are refused; files are written whole or not at all", "[render][png][errors]") {
  CHECK_FALSE(encodePng(Image()).ok());
  const std::string good = test::tmpPath("render_unit.png");
  std::filesystem::remove(good);
  REQUIRE(writePngFile(good, Image(5, 4, {1, 2, 3})).ok());
  const auto d = test::decodePngFile(good);
  CHECK(d.width == 5);
  CHECK(d.at(4, 3) == std::array<std::uint8_t, 3>{1, 2, 3});
  const auto st = writePngFile("/nonexistent-dir/x.png", Image(5, 4));
  REQUIRE_FALSE(st.ok());
  CHECK_THAT(st.error().message, Catch::Contains("/nonexistent-dir/x.png"));
  CHECK_FALSE(std::filesystem::exists("/nonexistent-dir/x.png"));
}

TEST_CASE("Rasteriser: discs and capsules have the right area, an anti-aliased rim and respect the clip", "[render][raster]") {
  const Rgb bg{255, 255, 255}, ink{0, 0, 0};
  Image img(100, 100, bg);
  fillDisc(img, {50.0, 50.0}, 20.0, ink);
  double covered = 0.0;
  int partial = 0;
  for (int y = 0; y < 100; ++y)
    for (int x = 0; x < 100; ++x) {
      const double c = 1.0 - img.at(x, y).r / 255.0;
      covered += c;
      partial += c > 0.05 && c < 0.95;
    }
  CHECK(covered == Approx(kPi * 400.0).epsilon(0.01));
  CHECK(partial > 60);  // a one-pixel soft rim all around (circumference ~126 px)
  CHECK(img.at(50, 50) == ink);
  CHECK(img.at(50, 29) == bg);  // outside radius + 0.5
  CHECK(img.at(80, 80) == bg);

  // A horizontal capsule of radius 5 and length 40: area = 2*r*len + pi*r^2.
  Image cap(100, 40, bg);
  fillCapsule(cap, {30.0, 20.0}, {70.0, 20.0}, 5.0, ink);
  double area = 0.0;
  for (int y = 0; y < 40; ++y)
    for (int x = 0; x < 100; ++x) area += 1.0 - cap.at(x, y).r / 255.0;
  CHECK(area == Approx(2 * 5.0 * 40.0 + kPi * 25.0).epsilon(0.01));

  // Half opacity blends halfway; the clip rectangle stops drawing; off-image geometry is harmless.
  Image half(10, 10, bg);
  fillRect(half, {0, 0, 10, 10}, {0, 0, 0});
  fillDisc(half, {5.0, 5.0}, 3.0, {255, 255, 255}, 0.5);
  CHECK(int(half.at(5, 5).r) == Approx(128).margin(1));
  Image clipped(40, 40, bg);
  clipped.setClip({0, 0, 20, 40});
  fillCapsule(clipped, {0.0, 20.0}, {40.0, 20.0}, 4.0, ink);
  CHECK(inkCount(clipped, bg, {20, 0, 40, 40}) == 0);
  CHECK(inkCount(clipped, bg, {0, 0, 20, 40}) > 100);
  clipped.resetClip();
  fillCapsule(clipped, {-500.0, -500.0}, {-400.0, 900.0}, 3.0, ink);
  fillCapsule(clipped, {NAN, 0.0}, {5.0, 5.0}, 3.0, ink);
  CHECK(inkCount(clipped, bg, {20, 0, 40, 40}) == 0);
}

TEST_CASE("Font: every glyph is 5x7, printable ASCII letters and digits are drawn, text advances 6 px", "[render][font]") {
  for (const auto& g : kFont5x7)
    for (auto row : g.rows) REQUIRE(row.size() == 5);
  for (char c = '0'; c <= '9'; ++c) CHECK(glyph5x7(c).c == c);
  for (char c = 'A'; c <= 'Z'; ++c) CHECK(glyph5x7(c).c == c);
  for (char c = 'a'; c <= 'z'; ++c) CHECK(glyph5x7(c).c == c);
  CHECK(glyph5x7('\x01').c == '?');
  const Rgb bg{255, 255, 255};
  Image img(40, 20, bg);
  CHECK(drawText(img, 1, 1, "Hi", {0, 0, 0}, 2) == textWidth("Hi", 2));
  int expected = 0;
  for (char c : std::string("Hi"))
    for (auto row : glyph5x7(c).rows)
      for (char p : row) expected += p == '#';
  CHECK(inkCount(img, bg, {0, 0, 40, 20}) == expected * 4);
}

TEST_CASE("Contact sheet: one row per clip, a figure in every cell, side view, frame choice", "[render][sheet]") {
  CHECK(evenlySpacedFrames(241, 5) == std::vector<int>{0, 60, 120, 180, 240});
  CHECK(evenlySpacedFrames(10, 1) == std::vector<int>{4});
  CHECK(evenlySpacedFrames(3, 3) == std::vector<int>{0, 1, 2});

  const BvhClip walk = makeSampleWalk({.seconds = 2.0});
  const SheetClip clips[] = {{&walk, "baseline"}, {&walk, "copy"}};
  SheetOptions o;
  o.frames = 4;
  o.ghostFirst = true;
  auto sheet = renderContactSheet(clips, o);
  REQUIRE(sheet.ok());
  const Image& img = *sheet;
  const int labelW = img.width() - 4 * o.cellWidth;
  CHECK(labelW >= 80);
  CHECK(img.height() > 2 * o.cellHeight);
  const int top = img.height() - 22 - 2 * o.cellHeight;
  for (int r = 0; r < 2; ++r)
    for (int i = 0; i < 4; ++i) {
      const Rect cell{labelW + i * o.cellWidth, top + r * o.cellHeight + 2, labelW + (i + 1) * o.cellWidth, top + (r + 1) * o.cellHeight - 20};
      int figure = 0, minX = 1 << 30, maxX = -1, minY = 1 << 30, maxY = -1;
      const FigureColours& c = r == 0 ? kBaselineColours : kEditColours;
      for (int y = cell.y0; y < cell.y1; ++y)
        for (int x = cell.x0; x < cell.x1; ++x) {
          const Rgb p = img.at(x, y);
          if (p == c.far || p == c.centre || p == c.nearSide) {
            ++figure;
            minX = std::min(minX, x), maxX = std::max(maxX, x), minY = std::min(minY, y), maxY = std::max(maxY, y);
          }
        }
      INFO("row " << r << " column " << i);
      CHECK(figure > 800);
      // Side view of an upright walker: much taller than wide, standing on the ground line.
      CHECK(maxY - minY > 150);
      CHECK(maxX - minX < 0.6 * (maxY - minY));
    }
  // The identical copy hides its ghost entirely... except for anti-aliased rims: nearly no ghost grey.
  int ghost = 0;
  for (int y = top + o.cellHeight; y < top + 2 * o.cellHeight; ++y)
    for (int x = labelW; x < img.width(); ++x) ghost += img.at(x, y) == kGhostColours.centre;
  CHECK(ghost < 50);
}

namespace {
// Height in pixels of the figure drawn in the first cell of row r.
int figureHeight(const Image& img, const SheetOptions& o, int rows, int r) {
  const int labelW = img.width() - o.frames * o.cellWidth;
  const int top = img.height() - 22 - rows * o.cellHeight;
  const FigureColours& c = r == 0 ? kBaselineColours : kEditColours;
  int minY = 1 << 30, maxY = -1;
  for (int y = top + r * o.cellHeight + 2; y < top + (r + 1) * o.cellHeight; ++y)
    for (int x = labelW; x < labelW + o.cellWidth; ++x) {
      const Rgb p = img.at(x, y);
      if (p == c.far || p == c.centre || p == c.nearSide) minY = std::min(minY, y), maxY = std::max(maxY, y);
    }
  return maxY - minY;
}
}  // namespace

TEST_CASE("Contact sheet: a clip of a very different size does not shrink the others", "[render][sheet]") {
  const BvhClip walk = makeSampleWalk({.seconds = 1.0});
  BvhReadOptions asMetres;  // the centimetre file read as metres: a 100x giant
  asMetres.metresPerFileUnit = 1.0;
  const BvhClip giant = readBvhString(writeBvhString(walk), "giant.bvh", asMetres).value();
  SheetOptions o;
  o.frames = 1;
  const SheetClip pair[] = {{&walk, "walk"}, {&walk, "same"}};
  const SheetClip mixed[] = {{&walk, "walk"}, {&giant, "giant"}};
  auto a = renderContactSheet(pair, o), b = renderContactSheet(mixed, o);
  REQUIRE(a.ok());
  REQUIRE(b.ok());
  const int normal = figureHeight(*a, o, 2, 0);
  CHECK(normal > 150);
  CHECK(std::abs(figureHeight(*b, o, 2, 0) - normal) <= 1);
  CHECK(std::abs(figureHeight(*b, o, 2, 1) - normal) <= 3);  // drawn at its own scale, about as tall
}

TEST_CASE("Contact sheet: bad requests fail with a message", "[render][sheet][errors]") {
  const BvhClip walk = makeSampleWalk({.seconds = 0.2});  // 7 frames
  const SheetClip one[] = {{&walk, "short"}};
  SheetOptions o;
  o.frames = 8;
  auto tooMany = renderContactSheet(one, o);
  REQUIRE_FALSE(tooMany.ok());
  CHECK_THAT(tooMany.error().message, Catch::Contains("exceeds the clip's 7 frames"));
  o.frames = 0;
  CHECK_FALSE(renderContactSheet(one, o).ok());
  o.frames = 2;
  o.cellWidth = 5;
  CHECK_FALSE(renderContactSheet(one, o).ok());
  CHECK_FALSE(renderContactSheet(std::span<const SheetClip>(), SheetOptions{}).ok());
}

TEST_CASE("PNG reader (used by the viewer check) reads back what the writer wrote and rejects damage", "[render][png]") {
  Image img(9, 7, {10, 20, 30});
  fillDisc(img, {4.0, 3.0}, 3.0, {250, 100, 0});
  auto png = encodePng(img);
  REQUIRE(png.ok());
  auto back = decodePng(*png);
  REQUIRE(back.ok());
  CHECK(back->data() == img.data());
  std::string bad = *png;
  bad[bad.size() / 2] ^= 0x40;
  CHECK_FALSE(decodePng(bad).ok());
  CHECK_FALSE(decodePng("not a png").ok());
  CHECK_FALSE(decodePng(png->substr(0, 40)).ok());
}

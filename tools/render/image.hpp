#pragma once
// An 8-bit RGB image and a small anti-aliased software rasteriser: filled rectangles, thick lines
// with round caps (capsules), discs and 5x7 bitmap text. Everything clips to the image and to an
// optional clip rectangle. Used by `eemc render` and the viewer's screenshots; no GL needed.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <string_view>
#include <vector>

#include "font5x7.hpp"

namespace eemc::render {

struct Rgb {
  std::uint8_t r = 0, g = 0, b = 0;
  friend bool operator==(const Rgb&, const Rgb&) = default;
};

struct Point2 {
  double x = 0.0, y = 0.0;  // pixels; y grows downwards; pixel (i, j) covers [i, i+1) x [j, j+1)
};

struct Rect {
  int x0 = 0, y0 = 0, x1 = 0, y1 = 0;  // half-open: [x0, x1) x [y0, y1)
};

class Image {
 public:
  Image() = default;
  Image(int width, int height, Rgb background = {255, 255, 255})
      : width_(std::max(0, width)), height_(std::max(0, height)), pixels_(static_cast<std::size_t>(width_) * height_ * 3, 0) {
    fill(background);
    resetClip();
  }

  int width() const { return width_; }
  int height() const { return height_; }
  const std::vector<std::uint8_t>& data() const { return pixels_; }  // rows top to bottom, RGB
  std::vector<std::uint8_t>& data() { return pixels_; }

  Rgb at(int x, int y) const {
    const std::uint8_t* p = &pixels_[index(x, y)];
    return {p[0], p[1], p[2]};
  }
  void set(int x, int y, Rgb c) {
    std::uint8_t* p = &pixels_[index(x, y)];
    p[0] = c.r;
    p[1] = c.g;
    p[2] = c.b;
  }
  // Source-over blend of `c` with coverage alpha in [0, 1]; ignores pixels outside the clip.
  void blend(int x, int y, Rgb c, double alpha) {
    if (x < clip_.x0 || y < clip_.y0 || x >= clip_.x1 || y >= clip_.y1 || !(alpha > 0.0)) return;
    alpha = std::min(alpha, 1.0);
    std::uint8_t* p = &pixels_[index(x, y)];
    auto mix = [alpha](std::uint8_t dst, std::uint8_t src) {
      return static_cast<std::uint8_t>(std::lround(dst + (static_cast<double>(src) - dst) * alpha));
    };
    p[0] = mix(p[0], c.r);
    p[1] = mix(p[1], c.g);
    p[2] = mix(p[2], c.b);
  }
  void fill(Rgb c) {
    for (std::size_t i = 0; i < pixels_.size(); i += 3) {
      pixels_[i] = c.r;
      pixels_[i + 1] = c.g;
      pixels_[i + 2] = c.b;
    }
  }

  // Drawing is limited to `r` (intersected with the image) until resetClip().
  void setClip(Rect r) { clip_ = {std::max(0, r.x0), std::max(0, r.y0), std::min(width_, r.x1), std::min(height_, r.y1)}; }
  void resetClip() { clip_ = {0, 0, width_, height_}; }
  const Rect& clip() const { return clip_; }

 private:
  std::size_t index(int x, int y) const { return (static_cast<std::size_t>(y) * width_ + x) * 3; }

  int width_ = 0, height_ = 0;
  std::vector<std::uint8_t> pixels_;
  Rect clip_;
};

inline void fillRect(Image& img, Rect r, Rgb c) {
  const Rect& k = img.clip();
  for (int y = std::max(r.y0, k.y0); y < std::min(r.y1, k.y1); ++y)
    for (int x = std::max(r.x0, k.x0); x < std::min(r.x1, k.x1); ++x) img.set(x, y, c);
}

// A capsule: every point within `radius` pixels of the segment a-b, with a one-pixel
// anti-aliased edge (coverage = clamp(radius + 0.5 - distance, 0, 1), sampled at pixel centres).
inline void fillCapsule(Image& img, Point2 a, Point2 b, double radius, Rgb c, double opacity = 1.0) {
  if (!(radius > 0.0) || !std::isfinite(a.x) || !std::isfinite(a.y) || !std::isfinite(b.x) || !std::isfinite(b.y)) return;
  const double pad = radius + 1.0;
  const Rect& k = img.clip();
  const int x0 = std::max(k.x0, static_cast<int>(std::floor(std::min(a.x, b.x) - pad)));
  const int x1 = std::min(k.x1, static_cast<int>(std::ceil(std::max(a.x, b.x) + pad)) + 1);
  const int y0 = std::max(k.y0, static_cast<int>(std::floor(std::min(a.y, b.y) - pad)));
  const int y1 = std::min(k.y1, static_cast<int>(std::ceil(std::max(a.y, b.y) + pad)) + 1);
  const double dx = b.x - a.x, dy = b.y - a.y, len2 = dx * dx + dy * dy;
  for (int y = y0; y < y1; ++y) {
    for (int x = x0; x < x1; ++x) {
      const double px = x + 0.5 - a.x, py = y + 0.5 - a.y;
      const double t = len2 > 0.0 ? std::clamp((px * dx + py * dy) / len2, 0.0, 1.0) : 0.0;
      const double ex = px - t * dx, ey = py - t * dy;
      const double cover = std::clamp(radius + 0.5 - std::sqrt(ex * ex + ey * ey), 0.0, 1.0);
      if (cover > 0.0) img.blend(x, y, c, cover * opacity);
    }
  }
}

inline void fillDisc(Image& img, Point2 centre, double radius, Rgb c, double opacity = 1.0) { fillCapsule(img, centre, centre, radius, c, opacity); }

inline void drawLine(Image& img, Point2 a, Point2 b, double width, Rgb c, double opacity = 1.0) { fillCapsule(img, a, b, 0.5 * width, c, opacity); }

// 5x7 text, each font pixel drawn as a scale x scale block; (x, y) is the top-left corner.
// Returns the advance width in pixels (6 font columns per character).
inline int textWidth(std::string_view s, int scale) { return static_cast<int>(s.size()) * 6 * scale; }
inline int drawText(Image& img, int x, int y, std::string_view s, Rgb c, int scale = 1) {
  int pen = x;
  for (char ch : s) {
    const Glyph5x7& g = glyph5x7(ch);
    for (int row = 0; row < 7; ++row)
      for (int col = 0; col < 5; ++col)
        if (g.rows[row][col] == '#') fillRect(img, {pen + col * scale, y + row * scale, pen + (col + 1) * scale, y + (row + 1) * scale}, c);
    pen += 6 * scale;
  }
  return pen - x;
}

}  // namespace eemc::render

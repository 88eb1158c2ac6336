#pragma once
#include <charconv>
#include <cmath>
#include <fstream>
#include <limits>
#include <sstream>

#include <eemc/heading_frame.hpp>

namespace eemc {
namespace detail {

// Line-aware tokenizer over the whole file; every error it reports carries "file:line".
class BvhLexer {
 public:
  BvhLexer(std::string_view text, const std::string& source) : text_(text), source_(source) {}

  bool atEnd() {
    skipSpace();
    return pos_ >= text_.size();
  }
  int line() const { return line_; }
  std::size_t remainingBytes() const { return text_.size() - pos_; }

  // Next whitespace-separated token; empty at end of input.
  std::string_view next() {
    skipSpace();
    const std::size_t start = pos_;
    while (pos_ < text_.size() && !isSpace(text_[pos_])) ++pos_;
    return text_.substr(start, pos_ - start);
  }
  std::string_view peek() {
    const std::size_t p = pos_;
    const int l = line_;
    auto t = next();
    pos_ = p;
    line_ = l;
    return t;
  }
  // Remainder of the current line, trimmed (joint names may contain spaces).
  std::string_view restOfLine() {
    while (pos_ < text_.size() && (text_[pos_] == ' ' || text_[pos_] == '\t')) ++pos_;
    const std::size_t start = pos_;
    while (pos_ < text_.size() && text_[pos_] != '\n' && text_[pos_] != '\r') ++pos_;
    std::size_t end = pos_;
    while (end > start && (text_[end - 1] == ' ' || text_[end - 1] == '\t')) --end;
    return text_.substr(start, end - start);
  }
  // Tokens of the next non-empty line; false at end of input.
  template <class Fn>
  bool forEachTokenOfNextLine(Fn&& fn) {
    while (pos_ < text_.size() && isSpace(text_[pos_])) {
      if (text_[pos_] == '\n') ++line_;
      ++pos_;
    }
    if (pos_ >= text_.size()) return false;
    while (pos_ < text_.size() && text_[pos_] != '\n') {
      while (pos_ < text_.size() && (text_[pos_] == ' ' || text_[pos_] == '\t' || text_[pos_] == '\r')) ++pos_;
      const std::size_t start = pos_;
      while (pos_ < text_.size() && !isSpace(text_[pos_])) ++pos_;
      if (pos_ > start && !fn(text_.substr(start, pos_ - start))) return true;
    }
    return true;
  }

  Error error(const std::string& what) const {
    return makeError(ErrorCode::kParseError, source_ + ":" + std::to_string(line_) + ": " + what);
  }

 private:
  static bool isSpace(char c) { return c == ' ' || c == '\t' || c == '\r' || c == '\n' || c == '\f' || c == '\v'; }
  void skipSpace() {
    while (pos_ < text_.size() && isSpace(text_[pos_])) {
      if (text_[pos_] == '\n') ++line_;
      ++pos_;
    }
  }

  std::string_view text_;
  const std::string& source_;
  std::size_t pos_ = 0;
  int line_ = 1;
};

inline bool iequals(std::string_view a, std::string_view b) {
  if (a.size() != b.size()) return false;
  for (std::size_t i = 0; i < a.size(); ++i)
    if (std::tolower(static_cast<unsigned char>(a[i])) != std::tolower(static_cast<unsigned char>(b[i]))) return false;
  return true;
}

// Strict finite number: no trailing garbage, no nan/inf.
inline std::optional<double> parseFiniteNumber(std::string_view token) {
  if (!token.empty() && token.front() == '+') token.remove_prefix(1);
  double v = 0.0;
  auto [ptr, ec] = std::from_chars(token.data(), token.data() + token.size(), v);
  if (ec != std::errc() || ptr != token.data() + token.size() || !std::isfinite(v)) return std::nullopt;
  return v;
}

inline std::string describeBadNumber(std::string_view token) {
  if (token.empty()) return "expected a number, got end of file";
  std::string t(token.substr(0, 40));
  double v = 0.0;
  std::string_view s = token;
  if (!s.empty() && s.front() == '+') s.remove_prefix(1);
  auto [ptr, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
  if (ec == std::errc() && ptr == s.data() + s.size() && !std::isfinite(v)) return "value '" + t + "' is not finite";
  return "expected a number, got '" + t + "'";
}

class BvhParser {
 public:
  BvhParser(std::string_view text, const std::string& source) : lex_(text, source) {}

  Result<BvhClip> parse(const BvhReadOptions& options) {
    if (lex_.atEnd()) return lex_.error("empty file");
    auto head = lex_.next();
    if (!iequals(head, "HIERARCHY")) return lex_.error("expected HIERARCHY, got '" + std::string(head.substr(0, 40)) + "'");
    auto root = lex_.next();
    if (!iequals(root, "ROOT")) return lex_.error("expected ROOT, got '" + std::string(root.substr(0, 40)) + "'");
    if (auto st = parseJoint(-1); !st) return st.error();
    auto tok = lex_.next();
    if (iequals(tok, "ROOT")) return lex_.error("more than one ROOT hierarchy is not supported");
    if (tok.empty()) return lex_.error("missing MOTION section");
    if (!iequals(tok, "MOTION")) return lex_.error("expected MOTION after the hierarchy, got '" + std::string(tok.substr(0, 40)) + "'");

    if (!iequals(lex_.next(), "Frames:")) return lex_.error("expected 'Frames:'");
    auto framesTok = lex_.next();
    auto frames = parseFiniteNumber(framesTok);
    if (!frames || *frames != std::floor(*frames) || *frames < 1 || *frames > 1e9)
      return lex_.error("frame count must be a whole number between 1 and 1e9, got '" + std::string(framesTok.substr(0, 40)) + "'");
    if (!iequals(lex_.next(), "Frame") || !iequals(lex_.next(), "Time:")) return lex_.error("expected 'Frame Time:'");
    auto ftTok = lex_.next();
    auto frameTime = parseFiniteNumber(ftTok);
    if (!frameTime) return lex_.error("frame time: " + describeBadNumber(ftTok));
    if (!(*frameTime > 0.0)) return lex_.error("frame time must be positive, got " + std::string(ftTok));

    // Everything but the channel values is known now: build and validate the skeleton first.
    double scale = 1.0;
    if (options.metresPerFileUnit) {
      scale = *options.metresPerFileUnit;
      if (!(scale > 0.0) || !std::isfinite(scale)) return lex_.error("metres per file unit must be positive");
    } else {
      scale = detectUnitScale();
    }
    for (auto& j : joints_) {
      j.restOffset *= scale;
      if (j.endSite) *j.endSite *= scale;
    }
    auto skeleton = Skeleton::create(std::move(joints_), CanonicalFrame{Axis::kY, 1.0});
    if (!skeleton) return lex_.error(skeleton.error().message);

    BvhClip clip;
    clip.skeleton = std::move(skeleton.value());
    clip.frameCount = static_cast<int>(*frames);
    clip.frameTime = *frameTime;
    clip.metresPerFileUnit = scale;
    const std::size_t channels = static_cast<std::size_t>(clip.skeleton.channelCount());
    const std::size_t total = channels * static_cast<std::size_t>(clip.frameCount);
    // Never trust the declared count for the allocation: each value needs at least two bytes.
    clip.values.reserve(std::min(total, lex_.remainingBytes() / 2 + 1));

    for (int f = 0; f < clip.frameCount; ++f) {
      std::size_t got = 0;
      std::optional<Error> bad;
      const bool hadLine = lex_.forEachTokenOfNextLine([&](std::string_view t) {
        auto v = parseFiniteNumber(t);
        if (!v) { bad = lex_.error("frame " + std::to_string(f) + ": " + describeBadNumber(t)); return false; }
        if (got < channels) clip.values.push_back(*v);
        ++got;
        return true;
      });
      if (bad) return *bad;
      if (!hadLine)
        return lex_.error("file ends after " + std::to_string(f) + " frames; 'Frames:' declares " + std::to_string(clip.frameCount));
      if (got != channels)
        return lex_.error("frame " + std::to_string(f) + " has " + std::to_string(got) + " values; the hierarchy declares " +
                          std::to_string(channels) + " channels");
    }
    if (!lex_.atEnd()) return lex_.error("more frame data than 'Frames:' declares (" + std::to_string(clip.frameCount) + ")");
    return clip;
  }

 private:
  // Leg length in file units decides: a human leg is under 5 m but over 5 cm.
  double detectUnitScale() const {
    std::vector<std::string> names;
    for (const auto& j : joints_) names.push_back(j.name);
    auto roles = mapRolesAutomatically(names);
    double length = 0.0;
    if (roles) {
      // Rest-pose distances: sum offsets along each chain from hip to ankle.
      auto chain = [&](Role from, Role to) {
        Vec3 d(0.0);
        for (int j = roles->joints[index(to)]; j >= 0 && j != roles->joints[index(from)]; j = joints_[j].parent) d += joints_[j].restOffset;
        return glm::length(d);
      };
      length = 0.5 * (chain(Role::kLeftHip, Role::kLeftKnee) + chain(Role::kLeftKnee, Role::kLeftAnkle) +
                      chain(Role::kRightHip, Role::kRightKnee) + chain(Role::kRightKnee, Role::kRightAnkle));
    } else {
      for (const auto& j : joints_) length = std::max(length, glm::length(j.restOffset));
      length *= 2.0;  // longest bone is roughly half a leg
    }
    return length > 5.0 ? 0.01 : 1.0;
  }

  Status parseJoint(int parent) {
    JointDesc joint;
    joint.parent = parent;
    joint.name = std::string(lex_.restOfLine());
    if (joint.name.empty()) return lex_.error("joint without a name");
    if (joint.name == "{") return lex_.error("joint without a name");
    for (const auto& j : joints_)
      if (j.name == joint.name) return lex_.error("duplicate joint name '" + joint.name + "'");
    if (lex_.next() != "{") return lex_.error("expected '{' after joint '" + joint.name + "'");
    const int self = static_cast<int>(joints_.size());
    if (self >= 10000) return lex_.error("more than 10000 joints");
    joints_.push_back(std::move(joint));
    bool haveOffset = false;
    for (;;) {
      auto tok = lex_.next();
      if (tok.empty()) return lex_.error("file ends inside joint '" + joints_[self].name + "' (unbalanced braces)");
      if (tok == "}") break;
      if (iequals(tok, "OFFSET")) {
        Vec3 o;
        if (auto st = readVec3(o, "OFFSET of '" + joints_[self].name + "'"); !st) return st;
        joints_[self].restOffset = o;
        haveOffset = true;
      } else if (iequals(tok, "CHANNELS")) {
        auto nTok = lex_.next();
        auto n = parseFiniteNumber(nTok);
        if (!n || *n < 0 || *n > 6 || *n != std::floor(*n))
          return lex_.error("CHANNELS count must be 0 to 6, got '" + std::string(nTok.substr(0, 40)) + "'");
        joints_[self].channels.clear();
        for (int c = 0; c < static_cast<int>(*n); ++c) {
          auto name = lex_.next();
          auto ch = parseChannelName(name);
          if (!ch) return lex_.error("unknown channel '" + std::string(name.substr(0, 40)) + "' in joint '" + joints_[self].name + "'");
          for (Channel prev : joints_[self].channels)
            if (prev == *ch) return lex_.error("channel " + std::string(name) + " listed twice in joint '" + joints_[self].name + "'");
          joints_[self].channels.push_back(*ch);
        }
      } else if (iequals(tok, "JOINT")) {
        if (auto st = parseJoint(self); !st) return st;
      } else if (iequals(tok, "End")) {
        if (!iequals(lex_.next(), "Site")) return lex_.error("expected 'End Site'");
        if (lex_.next() != "{") return lex_.error("expected '{' after End Site");
        if (!iequals(lex_.next(), "OFFSET")) return lex_.error("expected OFFSET in End Site");
        Vec3 o;
        if (auto st = readVec3(o, "End Site OFFSET"); !st) return st;
        joints_[self].endSite = o;
        if (lex_.next() != "}") return lex_.error("expected '}' closing End Site (unbalanced braces)");
      } else if (iequals(tok, "MOTION")) {
        return lex_.error("MOTION inside joint '" + joints_[self].name + "' (unbalanced braces)");
      } else {
        return lex_.error("unexpected '" + std::string(tok.substr(0, 40)) + "' in joint '" + joints_[self].name + "'");
      }
    }
    if (!haveOffset) return lex_.error("joint '" + joints_[self].name + "' has no OFFSET");
    return {};
  }

  Status readVec3(Vec3& out, const std::string& what) {
    for (int i = 0; i < 3; ++i) {
      auto t = lex_.next();
      auto v = parseFiniteNumber(t);
      if (!v) return lex_.error(what + ": " + describeBadNumber(t));
      out[i] = *v;
    }
    return {};
  }

  BvhLexer lex_;
  std::vector<JointDesc> joints_;
};

}  // namespace detail

inline Result<BvhClip> readBvhString(std::string_view text, const std::string& sourceName, const BvhReadOptions& options) {
  return detail::BvhParser(text, sourceName).parse(options);
}

inline Result<BvhClip> readBvhFile(const std::string& path, const BvhReadOptions& options) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return makeError(ErrorCode::kIoError, path + ": cannot open file");
  std::ostringstream buffer;
  buffer << in.rdbuf();
  if (in.bad()) return makeError(ErrorCode::kIoError, path + ": read failed");
  return readBvhString(buffer.str(), path, options);
}

}  // namespace eemc

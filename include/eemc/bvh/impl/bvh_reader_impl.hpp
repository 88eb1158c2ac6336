#pragma once
#include <algorithm>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <limits>
#include <new>
#include <system_error>
#include <unordered_set>
#include <utility>
#if defined(__unix__) || defined(__APPLE__)
#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>
#endif

#include <eemc/core/heading_frame.hpp>
#include <eemc/core/impl/number_text.hpp>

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
      while (pos_ < text_.size() && text_[pos_] != '\n' && isSpace(text_[pos_])) ++pos_;  // \f and \v too, or this would spin
      const std::size_t start = pos_;
      while (pos_ < text_.size() && !isSpace(text_[pos_])) ++pos_;
      if (pos_ > start && !fn(text_.substr(start, pos_ - start))) return true;
    }
    return true;
  }

  Error error(const std::string& what) const {
    return makeError(ErrorCode::kParseError, escapeControlCharacters(source_ + ":" + std::to_string(line_) + ": " + what));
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
  if (!detail::parseWholeNumber(token, v) || !std::isfinite(v)) return std::nullopt;
  return v;
}

inline std::string describeBadNumber(std::string_view token) {
  if (token.empty()) return "expected a number, got end of file";
  std::string t(token.substr(0, 40));
  double v = 0.0;
  std::string_view s = token;
  if (!s.empty() && s.front() == '+') s.remove_prefix(1);
  if (detail::parseWholeNumber(s, v) && !std::isfinite(v)) return "value '" + t + "' is not finite";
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
    if (auto st = parseHierarchy(); !st) return st.error();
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
    if (!(*frameTime >= kMinFrameTime && *frameTime <= kMaxFrameTime))
      return lex_.error("frame time must be between 1e-5 and 10 s, got " + std::string(ftTok.substr(0, 40)));

    // Everything but the channel values is known now: build and validate the skeleton first.
    double scale = 1.0;
    std::string unitsReason = "given";
    if (options.metresPerFileUnit) {
      scale = *options.metresPerFileUnit;
      if (!(scale > 0.0) || !std::isfinite(scale)) return lex_.error("metres per file unit must be positive");
    } else {
      auto detected = detectUnitScale();
      if (!detected) return detected.error();
      scale = detected->metres;
      unitsReason = std::move(detected->reason);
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
    clip.unitsReason = std::move(unitsReason);
    const std::size_t channels = static_cast<std::size_t>(clip.skeleton.channelCount());
    const std::size_t total = channels * static_cast<std::size_t>(clip.frameCount);
    // Never trust the declared count for the allocation: each value needs at least two bytes.
    clip.values.reserve(std::min(total, lex_.remainingBytes() / 2 + 1));

    for (int f = 0; f < clip.frameCount; ++f) {
      std::size_t got = 0;
      std::optional<Error> bad;
      const bool hadLine = lex_.forEachTokenOfNextLine([&](std::string_view t) {
        auto v = parseFiniteNumber(t);
        if (!v) {
          bad = lex_.error("frame " + std::to_string(f) + ": " + describeBadNumber(t));
          return false;
        }
        if (!(std::abs(*v) <= kMaxAbsValue)) {
          bad = lex_.error("frame " + std::to_string(f) + ": value " + std::string(t.substr(0, 40)) + " is beyond +-1e7");
          return false;
        }
        if (got < channels) clip.values.push_back(*v);
        ++got;
        return true;
      });
      if (bad) return *bad;
      if (!hadLine) return lex_.error("file ends after " + std::to_string(f) + " frames; 'Frames:' declares " + std::to_string(clip.frameCount));
      if (got != channels)
        return lex_.error("frame " + std::to_string(f) + " has " + std::to_string(got) + " values; the hierarchy declares " +
                          std::to_string(channels) + " channels");
    }
    if (!lex_.atEnd()) return lex_.error("more frame data than 'Frames:' declares (" + std::to_string(clip.frameCount) + ")");
    return clip;
  }

 private:
  // The leg (hip to ankle, summed over the chain) in file units decides: the first of the usual units
  // that makes it an adult's leg wins, else the first that makes it anyone's. Skeletons without the leg
  // roles use twice the longest bone.
  struct DetectedUnit {
    double metres = 1.0;
    std::string reason;
  };
  Result<DetectedUnit> detectUnitScale() const {
    std::vector<std::string> names;
    for (const auto& j : joints_) names.push_back(j.name);
    auto roles = mapRolesAutomatically(names);
    double length = 0.0;
    if (roles) {
      auto chain = [&](Role from, Role to) {
        Vec3 d(0.0);
        for (int j = roles->joints[index(to)]; j >= 0 && j != roles->joints[index(from)]; j = joints_[static_cast<std::size_t>(j)].parent)
          d += joints_[static_cast<std::size_t>(j)].restOffset;
        return glm::length(d);
      };
      length = 0.5 * (chain(Role::kLeftHip, Role::kLeftKnee) + chain(Role::kLeftKnee, Role::kLeftAnkle) + chain(Role::kRightHip, Role::kRightKnee) +
                      chain(Role::kRightKnee, Role::kRightAnkle));
    } else {
      for (const auto& j : joints_) length = std::max(length, glm::length(j.restOffset));
      length *= 2.0;  // longest bone is roughly half a leg
    }
    struct Unit {
      const char* name;
      double metres;
    };
    // CMU's unit last: its adult range (11-22 units) lies between the inch's and the centimetre's.
    static constexpr Unit kUnits[] = {{"centimetres", 0.01},  {"metres", 1.0},  {"inches", 0.0254},
                                      {"millimetres", 0.001}, {"feet", 0.3048}, {"CMU units (1/0.45 inch)", kCmuMetresPerUnit}};
    char leg[64];
    std::snprintf(leg, sizeof leg, "%.4g", length);
    const char* measured = roles ? "leg (hip to ankle)" : "twice the longest bone";
    // An adult leg first (so 32 units is 32 inches, not a toddler's 32 cm), then anyone's.
    for (const bool adult : {true, false})
      for (const Unit& u : kUnits) {
        const double metres = length * u.metres;
        if (metres >= (adult ? kMinAdultLegMetres : kMinLegMetres) && metres <= (adult ? kMaxAdultLegMetres : kMaxLegMetres)) {
          char reason[256];  // the longest reason is 220 bytes
          std::snprintf(reason, sizeof reason, "detected: the %s is %s file units, %.3g m in %s, %s", measured, leg, metres, u.name,
                        adult ? "an adult's leg (0.6-1.25 m)" : "a plausible leg (0.4-1.6 m), shorter or longer than an adult's");
          return DetectedUnit{u.metres, reason};
        }
      }
    std::string tried;
    for (const Unit& u : kUnits) {
      char one[64];
      std::snprintf(one, sizeof one, "%s%.3g m as %s", tried.empty() ? "" : ", ", length * u.metres, u.name);
      tried += one;
    }
    return lex_.error(std::string("cannot tell the units: the leg is ") + leg + " file units long (" + tried +
                      "), none a plausible human leg of 0.4 to 1.6 m; give the units (--units, BvhReadOptions::metresPerFileUnit)");
  }

  // Joint name and its opening brace, after ROOT or JOINT. "JOINT Head {" on one line is accepted.
  Status openJoint(int parent) {
    JointDesc joint;
    joint.parent = parent;
    std::string_view name = lex_.restOfLine();
    bool braceRead = false;
    if (!name.empty() && name.back() == '{') {
      name.remove_suffix(1);
      while (!name.empty() && (name.back() == ' ' || name.back() == '\t')) name.remove_suffix(1);
      braceRead = true;
    }
    joint.name = std::string(name);
    if (joint.name.empty()) return lex_.error("joint without a name");
    if (!names_.insert(joint.name).second) return lex_.error("duplicate joint name '" + joint.name + "'");
    if (!braceRead && lex_.next() != "{") return lex_.error("expected '{' after joint '" + joint.name + "'");
    if (joints_.size() >= kMaxJoints) return lex_.error("more than 10000 joints");
    joints_.push_back(std::move(joint));
    haveOffset_.push_back(false);
    return {};
  }

  // ROOT's joint and everything under it, with an explicit stack of open joints: no recursion, so no
  // nesting depth can overflow a small (game thread) stack.
  Status parseHierarchy() {
    if (auto st = openJoint(-1); !st) return st;
    std::vector<int> open{0};
    while (!open.empty()) {
      const int self = open.back();
      const auto j = static_cast<std::size_t>(self);
      auto tok = lex_.next();
      if (tok.empty()) return lex_.error("file ends inside joint '" + joints_[j].name + "' (unbalanced braces)");
      if (tok == "}") {
        if (!haveOffset_[j]) return lex_.error("joint '" + joints_[j].name + "' has no OFFSET");
        open.pop_back();
      } else if (iequals(tok, "OFFSET")) {
        Vec3 o;
        if (auto st = readVec3(o, "OFFSET of '" + joints_[j].name + "'"); !st) return st;
        joints_[j].restOffset = o;
        haveOffset_[j] = true;
      } else if (iequals(tok, "CHANNELS")) {
        auto nTok = lex_.next();
        auto n = parseFiniteNumber(nTok);
        if (!n || *n < 0 || *n > 6 || *n != std::floor(*n))
          return lex_.error("CHANNELS count must be 0 to 6, got '" + std::string(nTok.substr(0, 40)) + "'");
        joints_[j].channels.clear();
        for (int c = 0; c < static_cast<int>(*n); ++c) {
          auto name = lex_.next();
          auto ch = parseChannelName(name);
          if (!ch) return lex_.error("unknown channel '" + std::string(name.substr(0, 40)) + "' in joint '" + joints_[j].name + "'");
          for (Channel prev : joints_[j].channels)
            if (prev == *ch) return lex_.error("channel " + std::string(name) + " listed twice in joint '" + joints_[j].name + "'");
          joints_[j].channels.push_back(*ch);
        }
      } else if (iequals(tok, "JOINT")) {
        if (auto st = openJoint(self); !st) return st;
        open.push_back(static_cast<int>(joints_.size()) - 1);
      } else if (iequals(tok, "End")) {
        if (!iequals(lex_.next(), "Site")) return lex_.error("expected 'End Site'");
        if (lex_.next() != "{") return lex_.error("expected '{' after End Site");
        if (!iequals(lex_.next(), "OFFSET")) return lex_.error("expected OFFSET in End Site");
        Vec3 o;
        if (auto st = readVec3(o, "End Site OFFSET"); !st) return st;
        joints_[j].endSite = o;
        if (lex_.next() != "}") return lex_.error("expected '}' closing End Site (unbalanced braces)");
      } else if (iequals(tok, "MOTION")) {
        return lex_.error("MOTION inside joint '" + joints_[j].name + "' (unbalanced braces)");
      } else {
        return lex_.error("unexpected '" + std::string(tok.substr(0, 40)) + "' in joint '" + joints_[j].name + "'");
      }
    }
    return {};
  }

  Status readVec3(Vec3& out, const std::string& what) {
    for (int i = 0; i < 3; ++i) {
      auto t = lex_.next();
      auto v = parseFiniteNumber(t);
      if (!v) return lex_.error(what + ": " + describeBadNumber(t));
      if (!(std::abs(*v) <= kMaxAbsValue)) return lex_.error(what + ": value " + std::string(t.substr(0, 40)) + " is beyond +-1e7");
      out[i] = *v;
    }
    return {};
  }

  // Beyond these a file is not a human capture (offsets, positions and angles in file units; 1e7 cm is
  // 100 km), and the arithmetic downstream would overflow.
  static constexpr double kMaxAbsValue = 1e7;
  static constexpr double kMinFrameTime = 1e-5, kMaxFrameTime = 10.0;
  static constexpr double kMinAdultLegMetres = 0.6, kMaxAdultLegMetres = 1.25;  // hip to ankle
  static constexpr double kMinLegMetres = 0.4, kMaxLegMetres = 1.6;
  static constexpr std::size_t kMaxJoints = 10000;

  BvhLexer lex_;
  std::vector<JointDesc> joints_;
  std::vector<bool> haveOffset_;
  std::unordered_set<std::string> names_;
};

}  // namespace detail

inline std::optional<double> parseLengthUnit(std::string_view text) {
  if (text == "m") return 1.0;
  if (text == "cm") return 0.01;
  if (text == "mm") return 0.001;
  if (text == "in") return 0.0254;
  if (text == "ft") return 0.3048;
  if (text == "cmu") return kCmuMetresPerUnit;
  const auto v = detail::parseFiniteNumber(text);
  if (v && *v > 0.0) return v;
  return std::nullopt;
}

namespace detail {
inline Error tooLargeError(const std::string& source, std::size_t limit) {
  const std::string size = limit % (std::size_t{1} << 20) == 0 ? std::to_string(limit >> 20) + " MiB" : std::to_string(limit) + " bytes";
  return makeError(ErrorCode::kUnsupported, escapeControlCharacters(source) + ": larger than the limit of " + size +
                                                " for a BVH file (raise BvhReadOptions::maxBytes, --max-bvh-mb)");
}

inline Error outOfMemoryError(const std::string& source, std::size_t limit) {
  return makeError(ErrorCode::kUnsupported,
                   escapeControlCharacters(source) + ": out of memory reading the clip (the size limit is " +
                       (limit % (std::size_t{1} << 20) == 0 ? std::to_string(limit >> 20) + " MiB" : std::to_string(limit) + " bytes") +
                       "; BvhReadOptions::maxBytes, --max-bvh-mb)");
}
}  // namespace detail

inline Result<BvhClip> readBvhString(std::string_view text, const std::string& sourceName, const BvhReadOptions& options) {
  if (text.size() > options.maxBytes) return detail::tooLargeError(sourceName, options.maxBytes);
  if (text.starts_with("\xEF\xBB\xBF")) text.remove_prefix(3);  // UTF-8 byte order mark
  try {
    return detail::BvhParser(text, sourceName).parse(options);
  } catch (const std::bad_alloc&) {  // a clip within the size limit that this machine cannot hold
    return detail::outOfMemoryError(sourceName, options.maxBytes);
  }
}

namespace detail {
#if defined(__unix__) || defined(__APPLE__)
// A file's bytes in memory from malloc: an allocation that fails is a value to report, not an
// exception (a sanitizer's allocator, which never throws, refuses it the same way).
class ByteBuffer {
 public:
  ByteBuffer() = default;
  ~ByteBuffer() { std::free(data_); }
  ByteBuffer(const ByteBuffer&) = delete;
  ByteBuffer& operator=(const ByteBuffer&) = delete;

  // Room for `n` bytes in all; false when the memory is not there (the bytes so far are kept).
  bool reserve(std::size_t n) {
    if (n <= capacity_) return true;
    void* p = std::realloc(data_, n);
    if (!p) return false;
    data_ = static_cast<char*>(p);
    capacity_ = n;
    return true;
  }
  // read() until `to` bytes are held or the input ends; 0 or the errno of the failure.
  int readUpTo(int fd, std::size_t to) {
    while (size_ < to) {
      const ::ssize_t n = ::read(fd, data_ + size_, to - size_);
      if (n < 0 && errno == EINTR) continue;
      if (n < 0) return errno;
      if (n == 0) break;
      size_ += static_cast<std::size_t>(n);
    }
    return 0;
  }
  std::size_t size() const { return size_; }
  std::size_t capacity() const { return capacity_; }
  std::string_view view() const { return {data_, size_}; }

 private:
  char* data_ = nullptr;
  std::size_t size_ = 0, capacity_ = 0;
};
#endif
}  // namespace detail

// A regular file larger than options.maxBytes is refused from its size, before a byte is read, and is
// read in one allocation of its size; anything else (a pipe, /dev/zero) is read at most maxBytes (+1
// to tell), so an endless stream is refused, not swallowed. Memory that is not there is an error.
inline Result<BvhClip> readBvhFile(const std::string& path, const BvhReadOptions& options) {
  const std::string shown = escapeControlCharacters(path);
#if defined(__unix__) || defined(__APPLE__)
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC | O_NOCTTY);
  if (fd < 0) return makeError(ErrorCode::kIoError, shown + ": cannot open file: " + std::system_category().message(errno));
  struct stat st {};
  const bool regular = ::fstat(fd, &st) == 0 && S_ISREG(st.st_mode);
  detail::ByteBuffer text;
  int error = 0;
  enum class Outcome { kRead, kTooLarge, kNoMemory, kGrew } outcome = Outcome::kRead;
  if (regular && static_cast<std::uintmax_t>(st.st_size) > options.maxBytes) {
    outcome = Outcome::kTooLarge;
  } else if (regular) {  // exactly its size and one byte more, which tells a file that grew
    const auto size = static_cast<std::size_t>(st.st_size);
    if (!text.reserve(size + 1))
      outcome = Outcome::kNoMemory;
    else if ((error = text.readUpTo(fd, size + 1)) == 0 && text.size() > size)
      outcome = Outcome::kGrew;
  } else {  // a stream: a chunk at a time, the buffer doubling, up to the limit and one byte more
    constexpr std::size_t kChunk = std::size_t{1} << 20;
    while (error == 0 && text.size() <= options.maxBytes) {
      const std::size_t want = text.size() + kChunk;
      if (want > text.capacity() && !text.reserve(std::max(want, 2 * text.capacity()))) {
        outcome = Outcome::kNoMemory;
        break;
      }
      error = text.readUpTo(fd, want);
      if (text.size() < want) break;
    }
  }
  ::close(fd);
  if (outcome == Outcome::kNoMemory) return detail::outOfMemoryError(path, options.maxBytes);
  if (outcome == Outcome::kGrew) return makeError(ErrorCode::kIoError, shown + ": the file grew while it was read");
  if (error != 0) return makeError(ErrorCode::kIoError, shown + ": read failed: " + std::system_category().message(error));
  if (outcome == Outcome::kTooLarge || text.size() > options.maxBytes) return detail::tooLargeError(path, options.maxBytes);
  return readBvhString(text.view(), path, options);
#else
  std::string text;
  try {
    std::ifstream in(path, std::ios::binary);
    if (!in) return makeError(ErrorCode::kIoError, shown + ": cannot open file");
    constexpr std::size_t kChunk = std::size_t{1} << 20;
    while (in) {
      const std::size_t have = text.size();
      if (have > options.maxBytes) return detail::tooLargeError(path, options.maxBytes);
      text.resize(have + kChunk);
      in.read(text.data() + have, static_cast<std::streamsize>(kChunk));
      text.resize(have + static_cast<std::size_t>(in.gcount()));
    }
    if (in.bad()) return makeError(ErrorCode::kIoError, shown + ": read failed");
  } catch (const std::bad_alloc&) {
    return detail::outOfMemoryError(path, options.maxBytes);
  }
  return readBvhString(text, path, options);
#endif
}

}  // namespace eemc

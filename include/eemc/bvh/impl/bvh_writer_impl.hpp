#pragma once
#include <algorithm>
#include <atomic>
#include <charconv>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <random>
#include <system_error>
#if defined(__unix__) || defined(__APPLE__)
#include <unistd.h>
#endif

namespace eemc {
namespace detail {

// Shortest text that parses back to the same double.
inline void appendNumber(std::string& out, double v) {
  char buf[32];
  auto [ptr, ec] = std::to_chars(buf, buf + sizeof buf, v);
  (void)ec;
  out.append(buf, ptr);
}

// The hierarchy, depth first, with an explicit stack (no nesting depth can overflow the call stack);
// `order` receives the joints in file order, which the channel values follow. Indentation stops
// growing at 64 levels: it is cosmetic, and would otherwise grow quadratically with depth.
inline void writeHierarchy(const BvhClip& clip, const std::vector<std::vector<int>>& children, std::vector<int>& order, std::string& out) {
  const Skeleton& s = clip.skeleton;
  const double inv = 1.0 / clip.metresPerFileUnit;
  auto indent = [&](std::size_t depth, std::size_t extra) { out.append(std::min<std::size_t>(depth, 64) + extra, '\t'); };
  std::vector<std::pair<int, std::size_t>> open;  // joint, next child to write
  auto begin = [&](int j) {
    const std::size_t depth = open.size();
    indent(depth, 0);
    out += (j == 0 ? "ROOT " : "JOINT ") + s.jointName(j) + "\n";
    indent(depth, 0);
    out += "{\n";
    indent(depth, 1);
    out += "OFFSET";
    for (int i = 0; i < 3; ++i) {
      out += ' ';
      appendNumber(out, s.restOffset(j)[i] * inv);
    }
    out += "\n";
    const auto chans = s.channels(j);
    if (!chans.empty()) {
      indent(depth, 1);
      out += "CHANNELS " + std::to_string(chans.size());
      for (Channel c : chans) {
        out += ' ';
        out += channelName(c);
      }
      out += "\n";
    }
    order.push_back(j);
    open.emplace_back(j, 0);
  };
  begin(0);
  while (!open.empty()) {
    auto& [j, next] = open.back();
    if (next < children[static_cast<std::size_t>(j)].size()) {
      begin(children[static_cast<std::size_t>(j)][next++]);
      continue;
    }
    const std::size_t depth = open.size() - 1;
    if (const auto& end = s.joint(j).endSite) {
      indent(depth, 1);
      out += "End Site\n";
      indent(depth, 1);
      out += "{\n";
      indent(depth, 2);
      out += "OFFSET";
      for (int i = 0; i < 3; ++i) {
        out += ' ';
        appendNumber(out, (*end)[i] * inv);
      }
      out += "\n";
      indent(depth, 1);
      out += "}\n";
    }
    indent(depth, 0);
    out += "}\n";
    open.pop_back();
  }
}

}  // namespace detail

inline std::string writeBvhString(const BvhClip& clip) {
  const Skeleton& s = clip.skeleton;
  std::vector<std::vector<int>> children(static_cast<std::size_t>(s.jointCount()));
  for (int j = 1; j < s.jointCount(); ++j) children[static_cast<std::size_t>(s.parent(j))].push_back(j);
  std::string out = "HIERARCHY\n";
  std::vector<int> order;  // depth-first file order; channel values follow it
  detail::writeHierarchy(clip, children, order, out);
  out += "MOTION\nFrames: " + std::to_string(clip.frameCount) + "\nFrame Time: ";
  detail::appendNumber(out, clip.frameTime);
  out += "\n";
  for (int f = 0; f < clip.frameCount; ++f) {
    const double* v = clip.frame(f);
    bool first = true;
    for (int j : order) {
      const auto off = static_cast<std::size_t>(s.channelOffset(j));
      for (std::size_t c = 0; c < s.channels(j).size(); ++c) {
        if (!first) out += ' ';
        first = false;
        detail::appendNumber(out, v[off + c]);
      }
    }
    out += "\n";
  }
  return out;
}

namespace detail {
// The temporary file a writer is filling, for removePendingTemporaryFile(): set only while one write is
// in flight (a second concurrent writer simply is not tracked).
inline std::atomic<int> pendingTemporaryState{0};  // 0 none, 1 claimed, 2 path ready
inline char pendingTemporaryPath[4096];

class PendingTemporaryFile {
 public:
  explicit PendingTemporaryFile(const std::string& path) {
    int expected = 0;
    if (path.size() >= sizeof pendingTemporaryPath || !pendingTemporaryState.compare_exchange_strong(expected, 1)) return;
    std::memcpy(pendingTemporaryPath, path.c_str(), path.size() + 1);
    pendingTemporaryState.store(2);
    owned_ = true;
  }
  ~PendingTemporaryFile() {
    if (owned_) pendingTemporaryState.store(0);
  }
  PendingTemporaryFile(const PendingTemporaryFile&) = delete;
  PendingTemporaryFile& operator=(const PendingTemporaryFile&) = delete;

 private:
  bool owned_ = false;
};
}  // namespace detail

// Removes the temporary file of a write in progress, if any. Async-signal-safe: a program that must
// leave nothing behind when interrupted calls it from its SIGINT/SIGTERM handler (the eemc CLI does).
inline void removePendingTemporaryFile() noexcept {
  if (detail::pendingTemporaryState.load() != 2) return;
#if defined(__unix__) || defined(__APPLE__)
  ::unlink(detail::pendingTemporaryPath);
#else
  std::remove(detail::pendingTemporaryPath);
#endif
}

// Shared by every writer of ours. A regular file (new or existing) is written to a temporary file beside
// it and renamed into place, keeping an existing file's permissions: never a partial file. A symbolic
// link is followed to the file it names. FIFOs and devices (/dev/null, /dev/stdout) are written
// directly, never replaced.
inline Status writeFileAtomically(const std::string& path, std::string_view contents) {
  namespace fs = std::filesystem;
  const std::string shown = escapeControlCharacters(path);
  std::error_code ec;
  // What the path ends at, as the system resolves it (this also sees through /proc's magic links, such
  // as /dev/stdout on a pipe): anything but a regular file is opened and written as it is.
  const fs::file_status existing = fs::status(path, ec);
  if (fs::exists(existing) && !fs::is_regular_file(existing)) {
    if (fs::is_directory(existing)) return makeError(ErrorCode::kIoError, shown + ": is a directory");
    std::ofstream out(path, std::ios::binary);
    if (!out) return makeError(ErrorCode::kIoError, shown + ": cannot open for writing");
    out.write(contents.data(), static_cast<std::streamsize>(contents.size()));
    out.flush();
    if (!out) return makeError(ErrorCode::kIoError, shown + ": write failed");
    return {};
  }
  // A regular file or none yet: follow symbolic links to the name to rename onto (a dangling link
  // names the file to create).
  fs::path target(path);
  for (int hops = 0; fs::is_symlink(fs::symlink_status(target, ec)); ++hops) {
    if (hops == 40) return makeError(ErrorCode::kIoError, shown + ": too many levels of symbolic links");
    const fs::path to = fs::read_symlink(target, ec);
    if (ec) return makeError(ErrorCode::kIoError, shown + ": cannot read the symbolic link");
    target = to.is_absolute() ? to : target.parent_path() / to;
  }
  // A hidden name of bounded length, so that a target name near the file system's limit still fits.
  std::random_device rd;
  const std::string name = target.filename().string();
  const fs::path tmp = target.parent_path() / ("." + name.substr(0, 200) + ".tmp" + std::to_string(rd() % 1000000));
  detail::PendingTemporaryFile pending(tmp.string());
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    if (!out) return makeError(ErrorCode::kIoError, shown + ": cannot create temporary file " + escapeControlCharacters(tmp.string()));
    out.write(contents.data(), static_cast<std::streamsize>(contents.size()));
    out.flush();
    if (!out) {
      out.close();
      fs::remove(tmp, ec);
      return makeError(ErrorCode::kIoError, shown + ": write failed");
    }
  }
  if (fs::exists(existing)) fs::permissions(tmp, existing.permissions(), fs::perm_options::replace, ec);
  fs::rename(tmp, target, ec);
  if (ec) {
    fs::remove(tmp, ec);
    return makeError(ErrorCode::kIoError, shown + ": cannot rename temporary file into place");
  }
  return {};
}

inline Status writeBvhFile(const std::string& path, const BvhClip& clip) {
  if (clip.skeleton.jointCount() == 0) return makeError(ErrorCode::kInvalidArgument, path + ": clip has no skeleton");
  if (clip.values.size() != static_cast<std::size_t>(clip.frameCount) * static_cast<std::size_t>(clip.skeleton.channelCount()))
    return makeError(ErrorCode::kInvalidArgument,
                     path + ": clip holds " + std::to_string(clip.values.size()) + " values, expected frames x channels");
  if (!(clip.frameTime > 0.0)) return makeError(ErrorCode::kInvalidArgument, path + ": frame time must be positive");
  for (double v : clip.values)
    if (!std::isfinite(v)) return makeError(ErrorCode::kInvalidArgument, path + ": clip holds a non-finite channel value");
  return writeFileAtomically(path, writeBvhString(clip));
}

}  // namespace eemc

#pragma once
#include <charconv>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <random>
#include <system_error>

namespace eemc {
namespace detail {

// Shortest text that parses back to the same double.
inline void appendNumber(std::string& out, double v) {
  char buf[32];
  auto [ptr, ec] = std::to_chars(buf, buf + sizeof buf, v);
  (void)ec;
  out.append(buf, ptr);
}

inline void writeJoint(const BvhClip& clip, int j, int depth, const std::vector<std::vector<int>>& children,
                       std::vector<int>& order, std::string& out) {
  const Skeleton& s = clip.skeleton;
  const std::string indent(depth, '\t');
  const double inv = 1.0 / clip.metresPerFileUnit;
  out += indent + (j == 0 ? "ROOT " : "JOINT ") + s.jointName(j) + "\n" + indent + "{\n";
  out += indent + "\tOFFSET";
  for (int i = 0; i < 3; ++i) { out += ' '; appendNumber(out, s.restOffset(j)[i] * inv); }
  out += "\n";
  const auto chans = s.channels(j);
  if (!chans.empty()) {
    out += indent + "\tCHANNELS " + std::to_string(chans.size());
    for (Channel c : chans) { out += ' '; out += channelName(c); }
    out += "\n";
  }
  order.push_back(j);
  for (int c : children[j]) writeJoint(clip, c, depth + 1, children, order, out);
  if (const auto& end = s.joint(j).endSite) {
    out += indent + "\tEnd Site\n" + indent + "\t{\n" + indent + "\t\tOFFSET";
    for (int i = 0; i < 3; ++i) { out += ' '; appendNumber(out, (*end)[i] * inv); }
    out += "\n" + indent + "\t}\n";
  }
  out += indent + "}\n";
}

}  // namespace detail

inline std::string writeBvhString(const BvhClip& clip) {
  const Skeleton& s = clip.skeleton;
  std::vector<std::vector<int>> children(s.jointCount());
  for (int j = 1; j < s.jointCount(); ++j) children[s.parent(j)].push_back(j);
  std::string out = "HIERARCHY\n";
  std::vector<int> order;  // depth-first file order; channel values follow it
  detail::writeJoint(clip, 0, 0, children, order, out);
  out += "MOTION\nFrames: " + std::to_string(clip.frameCount) + "\nFrame Time: ";
  detail::appendNumber(out, clip.frameTime);
  out += "\n";
  for (int f = 0; f < clip.frameCount; ++f) {
    const double* v = clip.frame(f);
    bool first = true;
    for (int j : order) {
      const int off = s.channelOffset(j);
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

// Shared by every writer of ours: temporary file in the target's directory, then rename.
inline Status writeFileAtomically(const std::string& path, std::string_view contents) {
  namespace fs = std::filesystem;
  const fs::path target(path);
  std::random_device rd;
  const fs::path tmp = target.parent_path() / (target.filename().string() + ".tmp" + std::to_string(rd() % 1000000));
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    if (!out) return makeError(ErrorCode::kIoError, path + ": cannot create temporary file " + tmp.string());
    out.write(contents.data(), static_cast<std::streamsize>(contents.size()));
    out.flush();
    if (!out) {
      std::error_code ec;
      fs::remove(tmp, ec);
      return makeError(ErrorCode::kIoError, path + ": write failed");
    }
  }
  std::error_code ec;
  fs::rename(tmp, target, ec);
  if (ec) {
    fs::remove(tmp, ec);
    return makeError(ErrorCode::kIoError, path + ": cannot rename temporary file into place");
  }
  return {};
}

inline Status writeBvhFile(const std::string& path, const BvhClip& clip) {
  if (clip.skeleton.jointCount() == 0) return makeError(ErrorCode::kInvalidArgument, path + ": clip has no skeleton");
  if (clip.values.size() != static_cast<std::size_t>(clip.frameCount) * clip.skeleton.channelCount())
    return makeError(ErrorCode::kInvalidArgument, path + ": clip holds " + std::to_string(clip.values.size()) +
                                                      " values, expected frames x channels");
  if (!(clip.frameTime > 0.0)) return makeError(ErrorCode::kInvalidArgument, path + ": frame time must be positive");
  for (double v : clip.values)
    if (!std::isfinite(v)) return makeError(ErrorCode::kInvalidArgument, path + ": clip holds a non-finite channel value");
  return writeFileAtomically(path, writeBvhString(clip));
}

}  // namespace eemc

#pragma once
#include <algorithm>
#include <cerrno>
#include <charconv>
#include <cstdint>
#include <cstdio>
#include <exception>
#include <filesystem>
#include <fstream>
#include <optional>
#include <random>
#include <system_error>
#if defined(__unix__) || defined(__APPLE__)
#include <fcntl.h>
#include <sys/stat.h>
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

// The system's words for an errno value ("Permission denied").
inline std::string systemErrorText(int e) { return std::system_category().message(e); }

// ".NAME.tmp" and 20 random characters (100 bits from std::random_device): a hidden name no one can
// plant in advance. The target's name is cut to 200 bytes so the whole fits a 255-byte file name.
inline Result<std::filesystem::path> temporaryNameBeside(const std::filesystem::path& target) {
  static constexpr char kAlphabet[] = "abcdefghijklmnopqrstuvwxyz234567";
  std::string name(1, '.');  // appended: GCC 12 warns falsely (-Wstringop-overflow) on "." + string
  name += target.filename().string().substr(0, 200);
  name += ".tmp";
  try {
    std::random_device rd;
    for (int word = 0; word < 5; ++word) {
      const std::uint32_t bits = rd();
      for (int k = 0; k < 4; ++k) name += kAlphabet[(bits >> (5 * k)) & 31u];
    }
  } catch (const std::exception&) {
    return makeError(ErrorCode::kIoError, "no random source for a temporary file name");
  }
  return target.parent_path() / name;
}

// Tells the watcher (if any) about a temporary file before it exists, and that it is gone when this ends.
class WatchedTemporary {
 public:
  WatchedTemporary(TemporaryFileWatcher* watcher, std::string path) : watcher_(watcher), path_(std::move(path)) {
    if (watcher_) watcher_->pending(path_.c_str());  // valid until settled(), as promised
  }
  ~WatchedTemporary() {
    if (watcher_) watcher_->settled();
  }
  WatchedTemporary(const WatchedTemporary&) = delete;
  WatchedTemporary& operator=(const WatchedTemporary&) = delete;

 private:
  TemporaryFileWatcher* watcher_;
  std::string path_;
};

#if defined(__unix__) || defined(__APPLE__)
// Linux's fs.protected_symlinks rule, kept here whatever the system's setting: a link in a sticky,
// world-writable directory (/tmp) is followed only when this user or the directory's owner owns it, so
// another user cannot point our output at a file of theirs choosing.
inline bool mayFollowLink(const std::filesystem::path& link) {
  struct stat l {
  }, d{};
  const std::filesystem::path parent = link.parent_path().empty() ? std::filesystem::path(".") : link.parent_path();
  if (::lstat(link.c_str(), &l) != 0 || ::stat(parent.c_str(), &d) != 0) return true;  // nothing to follow, or the OS will say why
  const bool shared = (d.st_mode & S_ISVTX) && (d.st_mode & S_IWOTH);
  return !shared || l.st_uid == ::geteuid() || l.st_uid == d.st_uid;
}

// All of `contents` to `fd`; 0 or the errno of the failure.
inline int writeAll(int fd, std::string_view contents) {
  while (!contents.empty()) {
    const ::ssize_t n = ::write(fd, contents.data(), contents.size());
    if (n < 0) {
      if (errno == EINTR) continue;
      return errno;
    }
    contents.remove_prefix(static_cast<std::size_t>(n));
  }
  return 0;
}

// A FIFO or a device named by `path` (through any links): opened without O_CREAT or O_TRUNC and
// written as it is. Returns nullopt when `path` is a regular file after all (it changed since the
// caller looked), for the atomic path to handle.
inline std::optional<Status> writeInPlaceIfSpecial(const std::string& path, const std::string& shown, std::string_view contents) {
  const int fd = ::open(path.c_str(), O_WRONLY | O_NOCTTY | O_CLOEXEC);
  if (fd < 0) return Status(makeError(ErrorCode::kIoError, shown + ": cannot open for writing: " + systemErrorText(errno)));
  struct stat st {};
  if (::fstat(fd, &st) != 0 || S_ISREG(st.st_mode)) {
    ::close(fd);
    return std::nullopt;
  }
  int e = writeAll(fd, contents);
  if (::close(fd) != 0 && e == 0 && errno != EINTR) e = errno;
  if (e != 0) return Status(makeError(ErrorCode::kIoError, shown + ": write failed: " + systemErrorText(e)));
  return Status{};
}

// The rest of an atomic write, on the exclusively created temporary `fd`: the replaced file's owner
// and mode (when `replaced`), the contents, then the rename. On any failure the temporary is removed.
inline Status fillAndRename(int fd, const std::filesystem::path& tmp, const std::filesystem::path& target, const struct stat* replaced,
                            std::string_view contents, const std::string& shown) {
  auto abandon = [&](const std::string& what, int e) {
    if (fd >= 0) ::close(fd);
    ::unlink(tmp.c_str());
    return Status(makeError(ErrorCode::kIoError, shown + ": " + what + ": " + systemErrorText(e)));
  };
  if (replaced) {
    // The owner where we may set it (root, or a group we belong to), then the mode, which a change of
    // owner may clear. Only the rwx bits: a set-id bit on a file now owned by someone else is no
    // permission to keep.
    if (replaced->st_uid != ::geteuid() || replaced->st_gid != ::getegid()) (void)!::fchown(fd, replaced->st_uid, replaced->st_gid);
    if (::fchmod(fd, replaced->st_mode & 0777) != 0) return abandon("cannot set the permissions of the temporary file", errno);
  }
  if (const int e = writeAll(fd, contents); e != 0) return abandon("write failed", e);
  const int closed = ::close(fd);
  fd = -1;
  if (closed != 0 && errno != EINTR) return abandon("write failed", errno);
  if (::rename(tmp.c_str(), target.c_str()) != 0) return abandon("cannot rename the temporary file into place", errno);
  return {};
}
#else
inline bool mayFollowLink(const std::filesystem::path&) { return true; }
#endif

}  // namespace detail

// Shared by every writer of ours. A regular file (new or existing) is written to a temporary file beside
// it and renamed into place: never a partial file. The temporary is created exclusively under a random
// name (O_CREAT | O_EXCL | O_NOFOLLOW), so a link planted in the directory is never followed; an existing
// file's permission bits (rwx, never set-id) and, where allowed, owner are set on the open descriptor. A
// symbolic link at `path` is resolved here, link by link, and the file it names is replaced; FIFOs and
// devices (/dev/null, /dev/stdout) are written directly, never replaced.
inline Status writeFileAtomically(const std::string& path, std::string_view contents, const FileWriteOptions& options) {
  namespace fs = std::filesystem;
  const std::string shown = escapeControlCharacters(path);
  std::error_code ec;
  // The links at `path`, resolved here link by link: `target` is the name to rename onto (a dangling
  // link names the file to create).
  fs::path target(path);
  for (int hops = 0; fs::is_symlink(fs::symlink_status(target, ec)); ++hops) {
    if (hops == 40) return makeError(ErrorCode::kIoError, shown + ": too many levels of symbolic links");
    if (!detail::mayFollowLink(target))
      return makeError(ErrorCode::kIoError, shown + ": " + escapeControlCharacters(target.string()) +
                                                " is a symbolic link of another user in a shared (sticky, world-writable) directory: not followed");
    const fs::path to = fs::read_symlink(target, ec);
    if (ec) return makeError(ErrorCode::kIoError, shown + ": cannot read the symbolic link");
    target = to.is_absolute() ? to : target.parent_path() / to;
  }
  // What the path ends at, as the system resolves it (this also sees through /proc's magic links, such
  // as /dev/stdout on a pipe): anything but a regular file is opened and written as it is.
  const fs::file_status existing = fs::status(path, ec);
  if (fs::exists(existing) && !fs::is_regular_file(existing)) {
    if (fs::is_directory(existing)) return makeError(ErrorCode::kIoError, shown + ": is a directory");
#if defined(__unix__) || defined(__APPLE__)
    if (auto done = detail::writeInPlaceIfSpecial(path, shown, contents)) return *done;
#else
    std::ofstream out(path, std::ios::binary);
    if (!out) return makeError(ErrorCode::kIoError, shown + ": cannot open for writing");
    out.write(contents.data(), static_cast<std::streamsize>(contents.size()));
    out.flush();
    if (!out) return makeError(ErrorCode::kIoError, shown + ": write failed");
    return {};
#endif
  }
  // A regular file or none yet: written beside `target` and renamed onto it.
  const fs::path dir = target.parent_path().empty() ? fs::path(".") : target.parent_path();
  const std::string shownDir = escapeControlCharacters(dir.string());
#if defined(__unix__) || defined(__APPLE__)
  struct stat old {};
  const bool replacing = ::lstat(target.c_str(), &old) == 0 && S_ISREG(old.st_mode);
  for (int attempt = 0;; ++attempt) {
    auto name = detail::temporaryNameBeside(target);
    if (!name) return makeError(ErrorCode::kIoError, shown + ": " + name.error().message);
    const fs::path tmp = std::move(name).value();
    // Named to the watcher before it exists, so that no moment has it on disk and unknown to a handler;
    // settled again when this iteration ends, whatever became of it.
    const detail::WatchedTemporary watched(options.watcher, tmp.string());
    // Mode 0666 less the umask, as any new file; an existing file's mode is set below.
    const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_NOFOLLOW | O_CLOEXEC, 0666);
    if (fd >= 0) return detail::fillAndRename(fd, tmp, target, replacing ? &old : nullptr, contents, shown);
    const int e = errno;
    if (e == EEXIST && attempt < 16) continue;  // someone else's file of that name: draw again
    std::string why = detail::systemErrorText(e);
    if (e == EACCES || e == EPERM || e == EROFS)
      why += " (the file is written to a temporary file beside it, then renamed into place: its directory must be writable)";
    return makeError(ErrorCode::kIoError, shown + ": cannot create a temporary file in " + shownDir + ": " + why);
  }
#else
  auto name = detail::temporaryNameBeside(target);
  if (!name) return makeError(ErrorCode::kIoError, shown + ": " + name.error().message);
  const fs::path tmp = std::move(name).value();
  detail::WatchedTemporary watched(options.watcher, tmp.string());
  {
    // "x": exclusive creation (C11), never an existing file or link.
    std::FILE* out = std::fopen(tmp.string().c_str(), "wbx");
    if (!out) return makeError(ErrorCode::kIoError, shown + ": cannot create a temporary file in " + shownDir);
    const bool wrote = std::fwrite(contents.data(), 1, contents.size(), out) == contents.size();
    if (std::fclose(out) != 0 || !wrote) {
      fs::remove(tmp, ec);
      return makeError(ErrorCode::kIoError, shown + ": write failed");
    }
  }
  if (fs::exists(existing)) fs::permissions(tmp, existing.permissions() & fs::perms::all, fs::perm_options::replace, ec);
  fs::rename(tmp, target, ec);
  if (ec) {
    fs::remove(tmp, ec);
    return makeError(ErrorCode::kIoError, shown + ": cannot rename the temporary file into place");
  }
  return {};
#endif
}

inline Status writeBvhFile(const std::string& path, const BvhClip& clip, const FileWriteOptions& options) {
  if (clip.skeleton.jointCount() == 0) return makeError(ErrorCode::kInvalidArgument, path + ": clip has no skeleton");
  if (clip.values.size() != static_cast<std::size_t>(clip.frameCount) * static_cast<std::size_t>(clip.skeleton.channelCount()))
    return makeError(ErrorCode::kInvalidArgument,
                     path + ": clip holds " + std::to_string(clip.values.size()) + " values, expected frames x channels");
  if (!(clip.frameTime > 0.0)) return makeError(ErrorCode::kInvalidArgument, path + ": frame time must be positive");
  for (double v : clip.values)
    if (!std::isfinite(v)) return makeError(ErrorCode::kInvalidArgument, path + ": clip holds a non-finite channel value");
  return writeFileAtomically(path, writeBvhString(clip), options);
}

}  // namespace eemc

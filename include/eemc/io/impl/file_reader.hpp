#pragma once
// Internal: a whole file into memory, for the model readers; a binary file mapped read-only where the
// system can (no copy, and the pages come from the file cache rather than fresh memory).
#include <algorithm>
#include <cerrno>
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <functional>
#include <span>
#include <string>
#include <system_error>
#include <utility>
#include <vector>

#if defined(__unix__) || defined(__APPLE__)
#include <fcntl.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <unistd.h>
#define EEMC_HAVE_MMAP 1
#else
#define EEMC_HAVE_MMAP 0
#endif

#include <eemc/core/result.hpp>
#include <eemc/io/impl/model_file_limit.hpp>

namespace eemc::detail {

inline std::string byteCountText(std::uintmax_t n) {
  return n % (std::uintmax_t{1} << 20) == 0 ? std::to_string(n >> 20) + " MiB" : std::to_string(n) + " bytes";
}

inline Error tooLargeModelFile(const std::filesystem::path& path, std::uintmax_t size, std::uintmax_t maxBytes) {
  return makeError(ErrorCode::kUnsupported, escapeControlCharacters(path.string()) + ": " + std::to_string(size) + " bytes, more than the limit of " +
                                                byteCountText(maxBytes) + " for a model file (ModelBundleLoadOptions::maxFileBytes)");
}

#if EEMC_HAVE_MMAP
// The file open for reading, refused unless it is a regular file of at most `maxBytes` (checked on the
// open descriptor, so what was checked is what is read). The caller closes `fd`.
struct CheckedFile {
  int fd = -1;
  std::uintmax_t size = 0;
};
inline Result<CheckedFile> openCheckedFile(const std::filesystem::path& path, std::uintmax_t maxBytes) {
  const std::string shown = escapeControlCharacters(path.string());
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC | O_NOCTTY | O_NONBLOCK);  // a FIFO must not block the open
  if (fd < 0) return makeError(ErrorCode::kIoError, shown + ": cannot open: " + std::system_category().message(errno));
  struct stat st {};
  if (::fstat(fd, &st) != 0 || !S_ISREG(st.st_mode)) {
    ::close(fd);
    return makeError(ErrorCode::kIoError, shown + ": not a regular file");
  }
  const auto size = static_cast<std::uintmax_t>(st.st_size);
  if (size > maxBytes) {
    ::close(fd);
    return tooLargeModelFile(path, size, maxBytes);
  }
  return CheckedFile{fd, size};
}
#endif

inline Result<std::string> readTextFile(const std::filesystem::path& path, std::uintmax_t maxBytes = kMaxModelFileBytes) {
#if EEMC_HAVE_MMAP
  auto file = openCheckedFile(path, maxBytes);
  if (!file) return file.error();
  std::string text(static_cast<std::size_t>(file->size), '\0');
  std::size_t got = 0;
  while (got < text.size()) {
    const ::ssize_t n = ::read(file->fd, text.data() + got, text.size() - got);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) break;
    got += static_cast<std::size_t>(n);
  }
  ::close(file->fd);
  if (got != text.size()) return makeError(ErrorCode::kIoError, escapeControlCharacters(path.string()) + ": read failed");
  return text;
#else
  std::error_code ec;
  auto size = std::filesystem::file_size(path, ec);
  if (ec) return makeError(ErrorCode::kIoError, path.string() + ": cannot open: " + ec.message());
  if (size > maxBytes) return tooLargeModelFile(path, size, maxBytes);
  std::ifstream in(path, std::ios::binary);
  if (!in) return makeError(ErrorCode::kIoError, path.string() + ": cannot open for reading");
  std::string text(static_cast<std::size_t>(size), '\0');
  in.read(text.data(), static_cast<std::streamsize>(size));
  if (in.gcount() != static_cast<std::streamsize>(size)) {
    return makeError(ErrorCode::kIoError, path.string() + ": read failed");
  }
  return text;
#endif
}

// A file's bytes for as long as this lives: mapped where mmap exists, else read into memory. A file
// larger than `maxBytes` is refused from its size; `checkHead`, when given, sees the first `headBytes`
// bytes and the file's size before the rest is mapped, and may refuse the file from them.
class FileBytes {
 public:
  using HeadCheck = std::function<Status(std::span<const std::byte> head, std::uintmax_t fileSize)>;

  static Result<FileBytes> open(const std::filesystem::path& path, std::uintmax_t maxBytes = kMaxModelFileBytes, std::size_t headBytes = 0,
                                const HeadCheck& checkHead = {}) {
    FileBytes f;
#if EEMC_HAVE_MMAP
    auto file = openCheckedFile(path, maxBytes);
    if (!file) return file.error();
    const int fd = file->fd;
    if (checkHead) {
      std::vector<std::byte> head(static_cast<std::size_t>(std::min<std::uintmax_t>(headBytes, file->size)));
      const ::ssize_t n = head.empty() ? 0 : ::pread(fd, head.data(), head.size(), 0);
      if (n != static_cast<::ssize_t>(head.size())) {
        ::close(fd);
        return makeError(ErrorCode::kIoError, escapeControlCharacters(path.string()) + ": read failed");
      }
      if (auto st = checkHead(head, file->size); !st) {
        ::close(fd);
        return st.error();
      }
    }
    if (file->size > 0) {
      int flags = MAP_PRIVATE;
#ifdef MAP_POPULATE
      flags |= MAP_POPULATE;
#endif
      void* p = ::mmap(nullptr, static_cast<std::size_t>(file->size), PROT_READ, flags, fd, 0);
      ::close(fd);
      if (p != MAP_FAILED) {
        f.map_ = p;
        f.bytes_ = std::span<const std::byte>(static_cast<const std::byte*>(p), static_cast<std::size_t>(file->size));
        return f;
      }
    } else {
      ::close(fd);
    }
#endif
    auto text = readTextFile(path, maxBytes);  // empty, or no mapping: read it (and say why it cannot be read)
    if (!text) return text.error();
    f.copy_ = std::move(text).value();
    f.bytes_ = std::as_bytes(std::span<const char>(f.copy_));
#if !EEMC_HAVE_MMAP
    if (checkHead) {
      if (auto st = checkHead(f.bytes_.first(std::min(headBytes, f.bytes_.size())), f.bytes_.size()); !st) return st.error();
    }
#endif
    return f;
  }

  FileBytes(FileBytes&& o) noexcept : map_(std::exchange(o.map_, nullptr)), copy_(std::move(o.copy_)), bytes_(o.bytes_) {
    if (!map_) bytes_ = std::as_bytes(std::span<const char>(copy_));
  }
  FileBytes& operator=(FileBytes&&) = delete;
  FileBytes(const FileBytes&) = delete;
  ~FileBytes() {
#if EEMC_HAVE_MMAP
    if (map_) ::munmap(map_, bytes_.size());
#endif
  }

  std::span<const std::byte> bytes() const { return bytes_; }

 private:
  FileBytes() = default;
  void* map_ = nullptr;
  std::string copy_;
  std::span<const std::byte> bytes_;
};

}  // namespace eemc::detail

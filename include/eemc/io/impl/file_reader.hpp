#pragma once
// Internal: a whole file into memory, for the model readers; a binary file mapped read-only where the
// system can (no copy, and the pages come from the file cache rather than fresh memory).
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <span>
#include <string>
#include <system_error>
#include <utility>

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

namespace eemc::detail {

inline Result<std::string> readTextFile(const std::filesystem::path& path, std::uintmax_t maxBytes = std::uintmax_t{1} << 31) {
  std::error_code ec;
  auto size = std::filesystem::file_size(path, ec);
  if (ec) return makeError(ErrorCode::kIoError, path.string() + ": cannot open: " + ec.message());
  if (size > maxBytes) return makeError(ErrorCode::kIoError, path.string() + ": file too large");
  std::ifstream in(path, std::ios::binary);
  if (!in) return makeError(ErrorCode::kIoError, path.string() + ": cannot open for reading");
  std::string text(static_cast<std::size_t>(size), '\0');
  in.read(text.data(), static_cast<std::streamsize>(size));
  if (in.gcount() != static_cast<std::streamsize>(size)) {
    return makeError(ErrorCode::kIoError, path.string() + ": read failed");
  }
  return text;
}

// A file's bytes for as long as this lives: mapped where mmap exists, else read into memory.
class FileBytes {
 public:
  static Result<FileBytes> open(const std::filesystem::path& path) {
    FileBytes f;
#if EEMC_HAVE_MMAP
    const int fd = ::open(path.c_str(), O_RDONLY);
    struct stat st {};
    if (fd >= 0 && ::fstat(fd, &st) == 0 && S_ISREG(st.st_mode) && st.st_size > 0) {
      int flags = MAP_PRIVATE;
#ifdef MAP_POPULATE
      flags |= MAP_POPULATE;
#endif
      void* p = ::mmap(nullptr, static_cast<std::size_t>(st.st_size), PROT_READ, flags, fd, 0);
      ::close(fd);
      if (p != MAP_FAILED) {
        f.map_ = p;
        f.bytes_ = std::span<const std::byte>(static_cast<const std::byte*>(p), static_cast<std::size_t>(st.st_size));
        return f;
      }
    } else if (fd >= 0) {
      ::close(fd);
    }
#endif
    auto text = readTextFile(path);  // no mapping: read it (and say why it cannot be read)
    if (!text) return text.error();
    f.copy_ = std::move(text).value();
    f.bytes_ = std::as_bytes(std::span<const char>(f.copy_));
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

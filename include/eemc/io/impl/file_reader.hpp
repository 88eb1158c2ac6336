#pragma once
// Internal: a whole file into memory, for the model readers.
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <string>
#include <system_error>

#include <eemc/result.hpp>

namespace eemc::detail {

inline Result<std::string> readTextFile(const std::filesystem::path& path,
                                        std::uintmax_t maxBytes = std::uintmax_t{1} << 31) {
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

}  // namespace eemc::detail

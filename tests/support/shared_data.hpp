#pragma once
// Locating the shared Bandai-Namco locomotion data for tests. A missing directory is a test
// failure (REQUIRE), never a silent skip.
#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <vector>

#include <catch2/catch.hpp>

#include <eemc/bvh/bvh.hpp>

#include "eemc_data_dir.hpp"

namespace eemc::test {

inline std::string sharedDataDir() { return tools::sharedDataDirectory(); }

// Every BVH under the data directory, sorted; fails the calling test when there are none.
inline std::vector<std::string> sharedBvhFiles() {
  const std::string dir = sharedDataDir();
  INFO("shared data directory: " << dir << " (set EEMC_DATA to override)");
  REQUIRE(std::filesystem::is_directory(dir));
  std::vector<std::string> files;
  for (const auto& e : std::filesystem::recursive_directory_iterator(dir))
    if (e.is_regular_file() && e.path().extension() == ".bvh") files.push_back(e.path().string());
  std::sort(files.begin(), files.end());
  REQUIRE(!files.empty());
  return files;
}

inline std::string sharedClip(const std::string& name) {
  const std::string dataset = name.rfind("dataset-1", 0) == 0 ? "dataset-1" : "dataset-2";
  const std::string path = sharedDataDir() + "/" + dataset + "/data/" + name;
  INFO("shared clip: " << path);
  REQUIRE(std::filesystem::is_regular_file(path));
  return path;
}

// A clip of the shared data, read (the test stops when it is missing or malformed).
inline BvhClip readSharedClip(const std::string& name = "dataset-1_walk_normal_001.bvh") {
  auto clip = readBvhFile(sharedClip(name));
  INFO((clip.ok() ? std::string() : clip.error().message));
  REQUIRE(clip.ok());
  return std::move(clip).value();
}

#ifdef EEMC_CLI_PATH
// The eemc program built beside the tests.
inline std::string cliPath() { return std::string(EEMC_CLI_PATH); }
#endif

inline std::string tmpPath(const std::string& name) {
  std::string path = EEMC_TEST_TMP_DIR "/";  // one literal, then append: GCC 12 warns falsely (-Warray-bounds) on dir + "/" + name
  path += name;
  return path;
}

// Runs a shell command, returning its exit status and standard output (stderr merged when asked).
struct CommandResult {
  int status = -1;
  std::string output;
};
inline CommandResult runCommand(const std::string& command, bool mergeStderr = true) {
  CommandResult r;
  FILE* pipe = popen((command + (mergeStderr ? " 2>&1" : "")).c_str(), "r");
  REQUIRE(pipe != nullptr);
  char buf[4096];
  std::size_t n;
  while ((n = fread(buf, 1, sizeof buf, pipe)) > 0) r.output.append(buf, n);
  const int raw = pclose(pipe);
  r.status = WIFEXITED(raw) ? WEXITSTATUS(raw) : -1;
  return r;
}

}  // namespace eemc::test

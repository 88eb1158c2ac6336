#include <csignal>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <regex>
#include <string>

#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <catch2/catch.hpp>

#include "cli_output.hpp"
#include "support/shared_data.hpp"

using eemc::test::cliPath;
using eemc::test::runCommand;

namespace {

std::size_t temporariesIn(const std::filesystem::path& dir) {
  std::size_t n = 0;
  for (const auto& e : std::filesystem::directory_iterator(dir)) n += e.path().filename().string().find(".tmp") != std::string::npos;
  return n;
}

// In a child: the CLI's handlers installed, a temporary file announced as a write would announce it,
// then `sig` raised. Returns the child's wait status.
int raiseDuringWrite(int sig, const std::string& tmp, bool ignoredBefore) {
  const pid_t child = ::fork();
  REQUIRE(child >= 0);
  if (child == 0) {
    const struct rlimit noCore { 0, 0 };
    ::setrlimit(RLIMIT_CORE, &noCore);  // SIGQUIT and SIGABRT would dump core
    if (ignoredBefore) std::signal(sig, SIG_IGN);
    eemc::cli::installInterruptCleanup();
    eemc::cli::interruptCleanup.pending(tmp.c_str());
    { std::ofstream(tmp) << "partial"; }
    std::raise(sig);
    ::_exit(0);
  }
  int status = 0;
  ::waitpid(child, &status, 0);
  return status;
}
}  // namespace

TEST_CASE("CLI: the interrupt cleanup removes the temporary file of a write in flight, and only that", "[cli][errors]") {
  const std::string tmp = eemc::test::tmpPath(".pending.bvh.tmp1");
  { std::ofstream(tmp) << "partial"; }
  eemc::cli::InterruptCleanup cleanup;
  cleanup.pending(tmp.c_str());
  cleanup.removePending();
  CHECK_FALSE(std::filesystem::exists(tmp));
  // Once the write has settled, nothing is tracked: the same name is left alone.
  cleanup.settled();
  { std::ofstream(tmp) << "someone else's"; }
  cleanup.removePending();
  CHECK(std::filesystem::exists(tmp));
  std::filesystem::remove(tmp);
}

TEST_CASE("CLI: every terminating signal during a write leaves no temporary file, and still ends the process", "[cli][errors]") {
  for (const int sig : eemc::cli::kTerminatingSignals) {
    INFO("signal " << sig << " (" << strsignal(sig) << ")");
    const std::string tmp = eemc::test::tmpPath(".signalled.bvh.tmp" + std::to_string(sig));
    const int status = raiseDuringWrite(sig, tmp, false);
    CHECK(WIFSIGNALED(status));
    CHECK(WTERMSIG(status) == sig);
    CHECK_FALSE(std::filesystem::exists(tmp));
  }
  // A signal the caller ignored (nohup ignores SIGHUP) stays ignored.
  const std::string tmp = eemc::test::tmpPath(".nohup.bvh.tmp");
  const int status = raiseDuringWrite(SIGHUP, tmp, true);
  CHECK(WIFEXITED(status));
  CHECK(std::filesystem::exists(tmp));
  std::filesystem::remove(tmp);
}

TEST_CASE("CLI: a write over the file size limit is an error line, and leaves nothing", "[cli][errors]") {
  namespace fs = std::filesystem;
  const fs::path dir = eemc::test::tmpPath("fsize-limit");
  fs::remove_all(dir);
  fs::create_directories(dir);
  // ulimit -f counts 512- or 1024-byte blocks; 20 s of walk is some 300 kB either way.
  auto r = runCommand("ulimit -f 8 && " + cliPath() + " sample-walk --seconds 20 -o " + (dir / "walk.bvh").string());
  CHECK(r.status == 1);
  CHECK_THAT(r.output, Catch::StartsWith("eemc: error: ") && Catch::Contains("File too large"));
  CHECK_FALSE(fs::exists(dir / "walk.bvh"));
  CHECK(temporariesIn(dir) == 0);
}

TEST_CASE("CLI: every command writes through cli_output.hpp", "[cli]") {
  // A direct call to a library writer would skip the interrupt cleanup.
  const std::regex direct(R"(\b(writeFileAtomically|writeBvhFile|writeLmaCsvFile)\s*\(|writePngFile\([^;]*\)\s*;)");
  const std::regex withOptions(R"(writePngFile\([^;]*cliWriteOptions\(\)\))");
  std::size_t files = 0;
  for (const auto& e : std::filesystem::directory_iterator(std::string(EEMC_SOURCE_DIR) + "/tools/eemc")) {
    if (e.path().extension() != ".cpp") continue;
    ++files;
    std::ifstream in(e.path());
    std::string line;
    for (int n = 1; std::getline(in, line); ++n) {
      INFO(e.path().filename().string() << ":" << n << ": " << line);
      CHECK((!std::regex_search(line, direct) || std::regex_search(line, withOptions)));
    }
  }
  CHECK(files > 10);
}

TEST_CASE("CLI: running out of memory while reading a clip is an error line, not an abort", "[cli][errors]") {
  // --max-bvh-mb allows 1 GiB, the memory does not: the limit is the address space (ulimit -v), or
  // under AddressSanitizer, which reserves terabytes of address space, its largest allocation (it
  // warns on stderr first, hence Contains). Were the limit not to apply, 1 GiB is all it would read.
#if defined(__SANITIZE_ADDRESS__)
  const std::string limited = "ASAN_OPTIONS=allocator_may_return_null=1:max_allocation_size_mb=64 ";
#else
  const std::string limited = "ulimit -v 400000 && ";
#endif
  const auto r = runCommand(limited + cliPath() + " info --max-bvh-mb 1024 /dev/zero");
  CHECK(r.status == 1);
  CHECK_THAT(r.output, Catch::Contains("eemc: error: /dev/zero: out of memory reading the clip (the size limit is 1024 MiB"));
  CHECK_THAT(r.output, !Catch::Contains("terminate called"));
}

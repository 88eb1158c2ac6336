// Errors as values: Result<T>, Status, the error codes' names, and messages made safe to print.
#include <csignal>
#include <cstdio>
#include <memory>
#include <set>
#include <string>

#include <sys/wait.h>
#include <unistd.h>

#include <catch2/catch.hpp>

#include <eemc/core/result.hpp>

using namespace eemc;

namespace {

// Runs `f` in a child process and returns what it wrote to stderr, and whether abort() ended it.
struct Ended {
  std::string stderrText;
  bool aborted = false;
};
template <class F>
Ended inChild(F&& f) {
  int pipeEnds[2];
  REQUIRE(pipe(pipeEnds) == 0);
  std::fflush(nullptr);
  const pid_t child = fork();
  REQUIRE(child >= 0);
  if (child == 0) {
    std::signal(SIGABRT, SIG_DFL);  // not the test framework's handler: the parent checks the signal
    dup2(pipeEnds[1], STDERR_FILENO);
    close(pipeEnds[0]);
    f();
    _exit(0);  // f returned: no abort
  }
  close(pipeEnds[1]);
  Ended ended;
  char buffer[512];
  for (ssize_t got; (got = read(pipeEnds[0], buffer, sizeof buffer)) > 0;) ended.stderrText.append(buffer, static_cast<std::size_t>(got));
  close(pipeEnds[0]);
  int status = 0;
  REQUIRE(waitpid(child, &status, 0) == child);
  ended.aborted = WIFSIGNALED(status) && WTERMSIG(status) == SIGABRT;
  return ended;
}

}  // namespace

TEST_CASE("Result: holds a value or an error, never both", "[result]") {
  Result<std::string> good(std::string("walk"));
  REQUIRE(good.ok());
  CHECK(static_cast<bool>(good));
  CHECK(*good == "walk");
  CHECK(good->size() == 4);
  CHECK(std::move(good).value() == "walk");

  Result<int> bad = makeError(ErrorCode::kNotFound, "role map: no joint 'Hips'");
  REQUIRE_FALSE(bad.ok());
  CHECK(bad.error().code == ErrorCode::kNotFound);
  CHECK(bad.error().message == "role map: no joint 'Hips'");

  Status fine;
  CHECK(fine.ok());
  CHECK(Status::success().ok());
  Status failed = makeError(ErrorCode::kIoError, "out.bvh: rename failed");
  REQUIRE_FALSE(failed.ok());
  CHECK(failed.error().code == ErrorCode::kIoError);
}

TEST_CASE("Result: value_or gives the value, or the fallback on an error", "[result]") {
  Result<std::string> good(std::string("walk"));
  Result<std::string> bad = makeError(ErrorCode::kNotFound, "no clip");
  CHECK(good.value_or("none") == "walk");
  CHECK(bad.value_or("none") == "none");
  CHECK(Result<int>(7).value_or(0) == 7);
  CHECK(Result<int>(makeError(ErrorCode::kParseError, "x")).value_or(-1) == -1);
  Result<std::unique_ptr<int>> owned(std::make_unique<int>(3));  // move-only: the rvalue overload
  CHECK(*std::move(owned).value_or(nullptr) == 3);
  CHECK(Result<std::unique_ptr<int>>(makeError(ErrorCode::kIoError, "x")).value_or(nullptr) == nullptr);
}

TEST_CASE("Result: value() on an error aborts with the error's message, in every build type", "[result][errors]") {
  const Ended value = inChild([] {
    Result<int> bad = makeError(ErrorCode::kNotFound, "role map: no joint 'Hips'");
    std::printf("%d\n", bad.value());
  });
  CHECK(value.aborted);
  CHECK(value.stderrText == "eemc: Result::value() on an error (not found): role map: no joint 'Hips'\n");
  const Ended arrow = inChild([] {
    Result<std::string> bad = makeError(ErrorCode::kParseError, "walk.bvh:12: expected a number");
    std::printf("%zu\n", bad->size());
  });
  CHECK(arrow.aborted);
  CHECK_THAT(arrow.stderrText, Catch::Contains("walk.bvh:12: expected a number"));
  const Ended moved = inChild([] {
    Result<std::string> bad = makeError(ErrorCode::kIoError, "out.bvh: rename failed");
    std::printf("%s\n", std::move(bad).value().c_str());
  });
  CHECK(moved.aborted);
  CHECK_THAT(moved.stderrText, Catch::Contains("I/O error): out.bvh: rename failed"));
  // Asking a success for its error is the same mistake.
  const Ended noError = inChild([] { std::printf("%s\n", Status{}.error().message.c_str()); });
  CHECK(noError.aborted);
  CHECK(noError.stderrText == "eemc: Status::error() on a success: there is no error to read\n");
  const Ended good = inChild([] {
    Result<int> fine(4);
    if (fine.value() != 4) std::abort();
  });
  CHECK_FALSE(good.aborted);
  CHECK(good.stderrText.empty());
}

TEST_CASE("Result: every error code has its own name", "[result]") {
  std::set<std::string> names;
  for (ErrorCode c : {ErrorCode::kInvalidArgument, ErrorCode::kParseError, ErrorCode::kValidationError, ErrorCode::kIoError, ErrorCode::kNotFound,
                      ErrorCode::kUnsupported})
    names.insert(toString(c));
  CHECK(names.size() == 6);
  CHECK(names.count("error") == 0);
}

TEST_CASE("Result: control characters in a message are escaped, everything else kept", "[result][errors]") {
  CHECK(escapeControlCharacters("walk.bvh:12: bad \x1b[31mred\x7f") == "walk.bvh:12: bad \\x1b[31mred\\x7f");
  CHECK(escapeControlCharacters("line\nbreak\ttab") == "line\\x0abreak\\x09tab");
  CHECK(escapeControlCharacters("UTF-8 stays: \xc3\xa9") == "UTF-8 stays: \xc3\xa9");
}

// Errors as values: Result<T>, Status, the error codes' names, and messages made safe to print.
#include <set>
#include <string>

#include <catch2/catch.hpp>

#include <eemc/core/result.hpp>

using namespace eemc;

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

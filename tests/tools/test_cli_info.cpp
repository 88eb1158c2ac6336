#include <chrono>
#include <filesystem>
#include <fstream>
#include <initializer_list>
#include <map>
#include <set>
#include <sstream>
#include <string>
#include <string_view>
#include <thread>
#include <vector>

#include <signal.h>
#include <spawn.h>
#include <sys/stat.h>
#include <sys/wait.h>

extern char** environ;

#include <catch2/catch.hpp>
#include <nlohmann/json.hpp>

#include <eemc/bvh/bvh.hpp>
#include <eemc/offline/sample_motion.hpp>

#include "cli_util.hpp"
#include "support/shared_data.hpp"

using eemc::test::cliPath;
using eemc::test::runCommand;

TEST_CASE("CLI info: text and JSON describe a Bandai clip", "[cli]") {
  const std::string clip = eemc::test::sharedClip("dataset-1_walk_normal_001.bvh");
  auto text = runCommand(std::string(EEMC_CLI_PATH) + " info " + clip);
  REQUIRE(text.status == 0);
  CHECK_THAT(text.output, Catch::Contains("frames:      195"));
  CHECK_THAT(text.output, Catch::Contains("all 15 found (bandai-namco names)"));
  CHECK_THAT(text.output, Catch::Contains("L = 0.8"));

  auto json = runCommand(std::string(EEMC_CLI_PATH) + " info --json " + clip, false);
  REQUIRE(json.status == 0);
  const auto j = nlohmann::json::parse(json.output);
  CHECK(j["frames"] == 195);
  CHECK(j["joints"].size() == 22);
  CHECK(j["roles"]["l_wrist"] == "Hand_L");
  CHECK(j["body_scale"].get<double>() > 0.7);
  CHECK(j["frame_time"].get<double>() == Approx(1.0 / 30).epsilon(1e-5));
}

TEST_CASE("CLI info: bad input exits non-zero with one line naming file and line", "[cli][errors]") {
  const std::string path = eemc::test::tmpPath("cli_bad.bvh");
  std::ofstream(path) << "HIERARCHY\nROOT a\n{\n OFFSET 0 0 0\n CHANNELS 3 Xposition Yposition Qposition\n}\n";
  auto r = runCommand(std::string(EEMC_CLI_PATH) + " info " + path);
  CHECK(r.status == 1);
  CHECK(r.output == "eemc: error: " + path + ":5: unknown channel 'Qposition' in joint 'a'\n");
  auto usage = runCommand(std::string(EEMC_CLI_PATH) + " info");
  CHECK(usage.status == 2);
  auto unknown = runCommand(std::string(EEMC_CLI_PATH) + " frobnicate");
  CHECK(unknown.status == 2);
}

TEST_CASE("CLI sample-walk writes a clip that info reads", "[cli][sample]") {
  const std::string path = eemc::test::tmpPath("cli_sample.bvh");
  auto w = runCommand(std::string(EEMC_CLI_PATH) + " sample-walk --seconds 2 -o " + path);
  REQUIRE(w.status == 0);
  auto r = runCommand(std::string(EEMC_CLI_PATH) + " info --json " + path, false);
  REQUIRE(r.status == 0);
  const auto j = nlohmann::json::parse(r.output);
  CHECK(j["frames"] == 61);
  CHECK(j["role_convention"] == "bandai-namco");
}

TEST_CASE("CLI: generated pages name files in the source tree relative to it", "[cli]") {
  const std::string source = EEMC_SOURCE_DIR;
  CHECK(eemc::cli::pathForDocs(source + "/models/eemc-models.json") == "models/eemc-models.json");
  CHECK(eemc::cli::pathForDocs(source + "/models/../models/eemc-models.json") == "models/eemc-models.json");
  CHECK(eemc::cli::pathForDocs("/elsewhere/bundle/eemc-models.json") == "/elsewhere/bundle/eemc-models.json");
  CHECK(eemc::cli::pathForDocs(source + "/../outside.json") == source + "/../outside.json");
}

namespace {
// The CLI and its words, joined by spaces (appending, not operator+ chains, which GCC 12 warns about falsely).
std::string cliCommand(std::initializer_list<std::string_view> words) {
  std::string c = cliPath();
  for (const std::string_view w : words) {
    c += ' ';
    c += w;
  }
  return c;
}
std::string slurp(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), {});
}
// The bundled walk written in other units.
std::string writeWalkInUnits(const std::string& name, double metresPerUnit) {
  eemc::BvhClip c = eemc::makeSampleWalk();
  c.setFileUnits(metresPerUnit);
  const std::string path = eemc::test::tmpPath(name);
  REQUIRE(eemc::writeBvhFile(path, c).ok());
  return path;
}
}  // namespace

TEST_CASE("CLI: numbers are numbers, and nothing after them", "[cli][errors]") {
  using namespace eemc::cli;
  eemc::Pad pad;
  CHECK(parsePadList("0.1,-0.2,0.3", pad));
  CHECK(pad.a == Approx(-0.2));
  for (const char* bad : {"0,0,0,", "0,0", ",0,0", "0,,0", "0,0,0,0", "0,0,x", " 0,0,0", "0,0,nan", "0,0,inf"}) {
    INFO(bad);
    CHECK_FALSE(parsePadList(bad, pad));
  }
  double v = 0;
  CHECK(parseNumber("1e-3", v));
  CHECK(v == 1e-3);
  for (const char* bad : {"5abc", "", " 1", "inf", "nan", "1e999", "0x"}) {
    INFO(bad);
    CHECK_FALSE(parseNumber(bad, v));
  }
  int i = 0;
  CHECK_FALSE(parseInt("99999999999999999999", i));
  CHECK_FALSE(parseInt("3.5", i));

  const std::string walk = eemc::test::tmpPath("cli_numbers.bvh");
  REQUIRE(runCommand(cliPath() + " sample-walk --seconds 2 -o " + walk).status == 0);
  auto trailing = runCommand(cliPath() + " edit " + walk + " --pad 0,0,0, -o " + eemc::test::tmpPath("never.bvh"));
  CHECK(trailing.status == 2);
  CHECK_THAT(trailing.output, Catch::Contains("--pad"));
  auto garbage = runCommand(cliPath() + " edit " + walk + " --emotion sad --intensity 0.5abc -o " + eemc::test::tmpPath("never.bvh"));
  CHECK(garbage.status == 2);
  CHECK_THAT(garbage.output, Catch::Contains("--intensity must be a number in [0, 1], got '0.5abc'"));
  for (const char* cmd : {" sample-walk --seconds 1e-9 -o ", " physics --seconds 1e-9 --emotion sad -o ", " physics --gain-scale 5abc -o "}) {
    INFO(cmd);
    auto r =
        runCommand(cliPath() + cmd + eemc::test::tmpPath("never.bvh") + (std::string(cmd).find("physics") != std::string::npos ? " " + walk : ""));
    const bool noPhysics = r.output.find("built without Bullet") != std::string::npos;
    CHECK((r.status == 2 || noPhysics));
  }
  CHECK_FALSE(std::filesystem::exists(eemc::test::tmpPath("never.bvh")));
}

TEST_CASE("CLI: every command that reads BVH takes --units and --max-bvh-mb", "[cli][errors]") {
  const std::string out = " -o " + eemc::test::tmpPath("never.out");
  for (const std::string& cmd :
       std::vector<std::string>{"info X.bvh", "features X.bvh" + out, "classify X.bvh", "edit X.bvh --emotion sad" + out, "evaluate-edits" + out,
                                "physics X.bvh" + out, "evaluate-physics" + out, "render X.bvh" + out, "learn-expression" + out}) {
    INFO(cmd);
    const std::string command = cliPath().append(" ").append(cmd);
    auto units = runCommand(command + " --units furlong");
    CHECK(units.output.find("unknown option") == std::string::npos);
    const bool noPhysics = units.output.find("built without Bullet") != std::string::npos;
    if (!noPhysics) {
      CHECK(units.status == 2);
      CHECK_THAT(units.output, Catch::Contains("--units must be m, cm, mm, in, ft"));
    }
    auto size = runCommand(cliCommand({cmd, "--max-bvh-mb 0"}));
    if (!noPhysics) CHECK_THAT(size.output, Catch::Contains("--max-bvh-mb must be a whole number in [1, 65536]"));
  }
}

TEST_CASE("CLI: units are detected, given, or asked for; endless input is refused", "[cli][errors]") {
  const std::string inches = writeWalkInUnits("cli_inches.bvh", 0.0254);
  auto detected = runCommand(cliPath() + " info --json " + inches, false);
  REQUIRE(detected.status == 0);
  CHECK(nlohmann::json::parse(detected.output)["metres_per_file_unit"].get<double>() == 0.0254);
  CHECK(nlohmann::json::parse(detected.output)["body_scale"].get<double>() == Approx(0.82).epsilon(1e-6));
  auto forced = runCommand(cliPath() + " info --json --units cm " + inches, false);
  REQUIRE(forced.status == 0);
  CHECK(nlohmann::json::parse(forced.output)["metres_per_file_unit"].get<double>() == 0.01);

  // CMU's unit (1/0.45 inch) is detected, and info says why.
  const std::string cmu = writeWalkInUnits("cli_cmu.bvh", 0.82 / 14.8);
  auto cmuInfo = runCommand(cliPath() + " info --json " + cmu, false);
  REQUIRE(cmuInfo.status == 0);
  const auto cmuJson = nlohmann::json::parse(cmuInfo.output);
  CHECK(cmuJson["metres_per_file_unit"].get<double>() == Approx(0.0254 / 0.45).epsilon(1e-12));
  CHECK_THAT(cmuJson["units_reason"].get<std::string>(), Catch::Contains("CMU units"));
  CHECK(cmuJson["body_scale"].get<double>() == Approx(0.82 * (0.0254 / 0.45) / (0.82 / 14.8)).epsilon(1e-6));
  auto cmuText = runCommand(cliPath() + " info --units cmu " + cmu, false);
  REQUIRE(cmuText.status == 0);
  CHECK_THAT(cmuText.output, Catch::Contains("m per file unit (given with --units)"));
  // A body no unit makes human is still refused, asking for the units.
  const std::string toy = writeWalkInUnits("cli_toy.bvh", 0.82 / 300.0);
  auto refused = runCommand(cliPath() + " classify " + toy);
  CHECK(refused.status == 1);
  CHECK_THAT(refused.output, Catch::Contains("cannot tell the units"));
  auto given = runCommand(cliPath() + " info --json --units 0.00273333 " + toy, false);
  REQUIRE(given.status == 0);
  CHECK(nlohmann::json::parse(given.output)["body_scale"].get<double>() == Approx(0.82).epsilon(1e-4));

  auto endless = runCommand(cliPath() + " info /dev/zero --max-bvh-mb 1");
  CHECK(endless.status == 1);
  CHECK_THAT(endless.output, Catch::Contains("/dev/zero: larger than the limit of 1 MiB"));
}

TEST_CASE("CLI: a clip shorter than one feature window is an error, not a Neutral reading", "[cli][errors]") {
  const std::string tiny = eemc::test::tmpPath("cli_tiny.bvh");
  REQUIRE(runCommand(cliPath() + " sample-walk --seconds 0.1 -o " + tiny).status == 0);
  for (const char* cmd : {" classify ", " features "}) {
    auto r = runCommand(cliPath() + cmd + tiny);
    CHECK(r.status == 1);
    CHECK_THAT(r.output, Catch::Contains("shorter than one feature window"));
  }
}

TEST_CASE("CLI: -o writes through symbolic links and into FIFOs, and keeps an existing file's mode", "[cli][errors]") {
  namespace fs = std::filesystem;
  const fs::path dir = eemc::test::tmpPath("cli_targets");
  fs::remove_all(dir);
  fs::create_directories(dir);
  const std::string write = cliPath() + " sample-walk --seconds 1 -o ";
  REQUIRE(runCommand(write + (dir / "plain.bvh").string()).status == 0);
  const std::string expected = slurp((dir / "plain.bvh").string());

  fs::create_symlink("named.bvh", dir / "link.bvh");
  REQUIRE(runCommand(write + (dir / "link.bvh").string()).status == 0);
  CHECK(fs::is_symlink(fs::symlink_status(dir / "link.bvh")));
  CHECK(slurp((dir / "named.bvh").string()) == expected);

  fs::permissions(dir / "plain.bvh", fs::perms::owner_read | fs::perms::group_read, fs::perm_options::replace);
  REQUIRE(runCommand(write + (dir / "plain.bvh").string()).status == 0);
  CHECK(fs::status(dir / "plain.bvh").permissions() == (fs::perms::owner_read | fs::perms::group_read));

  const fs::path fifo = dir / "pipe";
  REQUIRE(mkfifo(fifo.c_str(), 0600) == 0);
  std::string got;
  std::thread reader([&] { got = slurp(fifo.string()); });
  const auto r = runCommand(write + fifo.string());
  if (r.status != 0) std::ofstream(fifo.string()) << "";  // release the reader
  reader.join();
  CHECK(r.status == 0);
  CHECK(fs::is_fifo(fs::status(fifo)));
  CHECK(got == expected);

  REQUIRE(runCommand(write + "/dev/null").status == 0);
  CHECK(fs::is_character_file(fs::status("/dev/null")));
  // /dev/stdout on a pipe: a link into /proc that names no file on disk; the clip goes down the pipe.
  const auto piped = runCommand(write + "/dev/stdout", false);
  CHECK(piped.status == 0);
  CHECK(piped.output.rfind("HIERARCHY", 0) == 0);

  const std::string longName = (dir / (std::string(250, 'w') + ".bvh")).string();
  CHECK(runCommand(write + longName).status == 0);
  CHECK(fs::exists(longName));
}

TEST_CASE("CLI: control characters from a file are escaped before they reach the terminal", "[cli][errors]") {
  const std::string path = eemc::test::tmpPath("cli_escape.bvh");
  std::ofstream(path) << "HIERARCHY\nROOT Hips\x1b]0;owned\x07\n{\n OFFSET 0 0 0\n CHANNELS 3 Xposition Yposition Qposition\n}\n";
  auto r = runCommand(cliPath() + " info " + path);
  CHECK(r.status == 1);
  CHECK(r.output.find('\x1b') == std::string::npos);
  CHECK(r.output.find('\x07') == std::string::npos);
  CHECK_THAT(r.output, Catch::Contains("Hips\\x1b]0;owned\\x07"));
}

TEST_CASE("CLI: interrupted while writing, it leaves neither the output nor its temporary file", "[cli][errors]") {
  namespace fs = std::filesystem;
  const fs::path dir = eemc::test::tmpPath("cli_interrupted");
  // The write of a 46 MB walk takes tens of milliseconds: catch it in the act, then SIGTERM. A run that
  // finishes before it is caught proves nothing and is retried.
  bool caught = false;
  for (int attempt = 0; attempt < 10 && !caught; ++attempt) {
    fs::remove_all(dir);
    fs::create_directories(dir);
    const std::string target = (dir / "big.bvh").string();
    std::string exe = cliPath();
    char* argv[] = {exe.data(),
                    const_cast<char*>("sample-walk"),
                    const_cast<char*>("--seconds"),
                    const_cast<char*>("3600"),
                    const_cast<char*>("-o"),
                    const_cast<char*>(target.c_str()),
                    nullptr};
    pid_t pid = 0;
    REQUIRE(posix_spawn(&pid, exe.c_str(), nullptr, nullptr, argv, environ) == 0);
    int status = 0;
    for (;;) {
      bool temporary = false;
      for (const auto& e : fs::directory_iterator(dir)) temporary |= e.path().filename().string().find(".tmp") != std::string::npos;
      if (temporary) {
        kill(pid, SIGTERM);
        waitpid(pid, &status, 0);
        caught = WIFSIGNALED(status) && WTERMSIG(status) == SIGTERM;
        break;
      }
      if (waitpid(pid, &status, WNOHANG) == pid) break;  // finished first
      std::this_thread::sleep_for(std::chrono::microseconds(200));
    }
    if (caught) {
      std::vector<std::string> left;
      for (const auto& e : fs::directory_iterator(dir)) left.push_back(e.path().filename().string());
      INFO("attempt " << attempt);
      CHECK(left.empty());
    }
  }
  CHECK(caught);
}

TEST_CASE("CLI options: the parser checks what each declaration says", "[cli][errors]") {
  using namespace eemc::cli;
  static constexpr Option options[] = {
      {"--target", "NAME", "", OptionKind::kText, 0, 0, {}, {}, 1, true},
      {"--pad", "P,A,D", "", OptionKind::kText, 0, 0, {}, {}, 1, true},
      {"--out", "F", "", OptionKind::kText, 0, 0, {}, "-o", 0, true},
      {"--gain", "X", "", OptionKind::kNumber, 0.5, 2.0},
      {"--count", "N", "", OptionKind::kInteger, 1, 9},
      {"--mode", "", "", OptionKind::kChoice, 0, 0, "fast|slow"},
      {"--loud", "", "", OptionKind::kSwitch},
  };
  const Command command{"try", "IN", "", options, false, nullptr};
  auto parse = [&](std::vector<std::string> words) {
    words.insert(words.begin(), "try");
    std::vector<char*> argv;
    for (auto& w : words) argv.push_back(w.data());
    return parseArgs(static_cast<int>(argv.size()), argv.data(), command);
  };
  CHECK(synopsis(command) == "IN (--target NAME | --pad P,A,D) -o|--out F [--gain X] [--count N] [--mode fast|slow] [--loud]");
  const Args good = parse({"in", "--pad", "0,0,0", "-o", "f", "--gain", "2", "--count", "3", "--mode", "slow", "--loud"});
  REQUIRE(good.error.empty());
  double gain = 0.0;
  int count = 0;
  good.number("--gain", gain);
  good.integer("--count", count);
  CHECK(gain == 2.0);
  CHECK(count == 3);
  CHECK(good.get("--out") == "f");  // stored under its declared name, whichever spelling was used
  CHECK(good.has("--loud"));
  CHECK(good.positional == std::vector<std::string>{"in"});
  const std::pair<std::vector<std::string>, std::string> bad[] = {
      {{"--pad", "0,0,0", "-o", "f", "--gain", "2.5"}, "--gain must be a number in [0.5, 2], got '2.5'"},
      {{"--pad", "0,0,0", "-o", "f", "--gain", "1x"}, "--gain must be a number in [0.5, 2], got '1x'"},
      {{"--pad", "0,0,0", "-o", "f", "--count", "0"}, "--count must be a whole number in [1, 9], got '0'"},
      {{"--pad", "0,0,0", "-o", "f", "--count", "2.5"}, "--count must be a whole number in [1, 9]"},
      {{"--pad", "0,0,0", "-o", "f", "--mode", "medium"}, "--mode must be one of fast,slow, got 'medium'"},
      {{"--pad", "0,0,0", "-o", "f", "--gain"}, "option --gain needs a value"},
      {{"--pad", "0,0,0", "-o", "f", "--gain", "9", "--what"}, "unknown option --what"},  // unknown options first
      {{"--pad", "0,0,0", "--target", "x", "-o", "f"}, "try takes one of --target NAME or --pad P,A,D, not both"},
      {{"-o", "f"}, "try needs one of --target NAME or --pad P,A,D"},
      {{"--pad", "0,0,0"}, "try needs -o|--out F"},
  };
  for (const auto& [words, message] : bad) {
    INFO(message);
    CHECK_THAT(parse(words).error, Catch::Contains(message));
  }
}

TEST_CASE("CLI: every ranged option of every command refuses a value outside its declared range", "[cli][errors]") {
  const auto help = runCommand(cliPath() + " --help");
  REQUIRE(help.status == 0);
  std::vector<std::string> names;
  std::istringstream lines(help.output);
  for (std::string line; std::getline(lines, line);)
    if (line.rfind("  ", 0) == 0 && line.rfind("   ", 0) != 0 && line.rfind("  --", 0) != 0) names.push_back(line.substr(2, line.find(' ', 2) - 2));
  REQUIRE(names.size() == 16);
  int ranged = 0;
  for (const auto& name : names) {
    const auto one = runCommand(cliPath() + " " + name + " --help");
    std::istringstream options(one.output);
    for (std::string line; std::getline(options, line);) {
      const auto in = line.find("(in [");
      if (line.rfind("  -", 0) != 0 || in == std::string::npos) continue;
      const std::string option = line.substr(2, line.find(' ', 2) - 2);
      const std::string range = line.substr(in + 4, line.find(']', in) - in - 3);  // "[lo, hi]"
      const double hi = std::stod(range.substr(range.find(',') + 1));
      const auto r = runCommand(cliCommand({name, option, std::to_string(hi * 2.0 + 1.0)}));
      INFO(name << " " << option << " " << range);
      ++ranged;
      if (r.output.find("built without Bullet") != std::string::npos) continue;
      CHECK(r.status == 2);
      CHECK_THAT(r.output, Catch::Contains(option + " must be a") && Catch::Contains("in " + range));
    }
  }
  CHECK(ranged >= 10);
}

TEST_CASE("CLI: --help for every command; the usage lists only options the command takes; the README lists every command", "[cli]") {
  const auto help = runCommand(cliPath() + " --help");
  REQUIRE(help.status == 0);
  // "  name arguments" lines, each followed by an indented summary.
  std::map<std::string, std::string> commands;
  std::istringstream lines(help.output);
  for (std::string line; std::getline(lines, line);) {
    if (line.rfind("  ", 0) != 0 || line.rfind("   ", 0) == 0 || line.rfind("  --", 0) == 0) continue;
    const auto space = line.find(' ', 2);
    commands[line.substr(2, space - 2)] = space == std::string::npos ? "" : line.substr(space + 1);
  }
  REQUIRE(commands.size() == 16);
  for (const auto& [name, arguments] : commands) {
    INFO(name);
    const auto one = runCommand(cliPath() + " " + name + " --help");
    CHECK(one.status == 0);
    CHECK_THAT(one.output, Catch::StartsWith("usage: eemc " + name + " " + arguments));
    // Every option the usage names is one the parser knows.
    std::istringstream words(arguments);
    for (std::string w; words >> w;) {
      const auto start = w.find_first_not_of("[(");
      if (start == std::string::npos || w[start] != '-') continue;  // positional arguments and values
      std::string option = w.substr(start);
      option = option.substr(0, option.find_first_of("|] ,"));
      if (option.size() < 2) continue;
      // The parser reads left to right: reaching the trailing unknown option proves it took this one,
      // and stops the command before it does anything.
      const auto r = runCommand(cliCommand({name, option, "x --zz-not-an-option"}));
      INFO(option);
      if (r.output.find("built without Bullet") == std::string::npos) CHECK_THAT(r.output, Catch::Contains("unknown option --zz-not-an-option"));
    }
  }
  // The README's command list names exactly these commands.
  std::ifstream readme(std::string(EEMC_SOURCE_DIR) + "/README.md");
  std::set<std::string> listed;
  bool inBlock = false;
  for (std::string line; std::getline(readme, line);) {
    if (line == "## Command line")
      inBlock = true;
    else if (inBlock && line.rfind("## ", 0) == 0)
      break;
    else if (inBlock && line.rfind("eemc ", 0) == 0)
      listed.insert(line.substr(5, line.find(' ', 5) - 5));
  }
  std::set<std::string> names;
  for (const auto& [name, arguments] : commands) names.insert(name);
  CHECK(listed == names);
}

TEST_CASE("CLI labels: the table as JSON, entry for entry the library's", "[cli]") {
  const auto r = runCommand(cliPath() + " labels --json", false);
  REQUIRE(r.status == 0);
  const auto j = nlohmann::json::parse(r.output);
  REQUIRE(j.size() == eemc::kEmotionLabels.size());
  for (std::size_t i = 0; i < j.size(); ++i) {
    const eemc::EmotionLabel& l = eemc::kEmotionLabels[i];
    INFO(l.key);
    CHECK(j[i]["key"] == std::string(l.key));
    CHECK(j[i]["display"] == std::string(l.display));
    CHECK(j[i]["pad"][0].get<double>() == Approx(l.pad.p).margin(1e-6));
    CHECK(j[i]["pad"][1].get<double>() == Approx(l.pad.a).margin(1e-6));
    CHECK(j[i]["pad"][2].get<double>() == Approx(l.pad.d).margin(1e-6));
    std::string styles;
    for (const auto& s : j[i]["source_styles"]) styles += (styles.empty() ? "" : ", ") + s.get<std::string>();
    CHECK(styles == std::string(l.sourceStyles));
  }
  CHECK(j[0]["pad"][0].dump() == "0.05");  // as the table writes it, not as a float widened
}

#include <cmath>
#include <filesystem>
#include <fstream>
#include <utility>

#include <pthread.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>
#include <thread>

#include <catch2/catch.hpp>

#include <eemc/bvh/bvh.hpp>
#include <eemc/offline/role_track.hpp>
#include <eemc/offline/sample_motion.hpp>

#include "support/shared_data.hpp"

using namespace eemc;

namespace {

const char* kTiny =
    "HIERARCHY\n"
    "ROOT Hips\n{\n\tOFFSET 0 0 0\n\tCHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation\n"
    "\tJOINT Leg\n\t{\n\t\tOFFSET 0 -40 0\n\t\tCHANNELS 3 Xrotation Yrotation Zrotation\n"
    "\t\tEnd Site\n\t\t{\n\t\t\tOFFSET 0 -40 0\n\t\t}\n\t}\n}\n"
    "MOTION\nFrames: 2\nFrame Time: 0.0333333\n"
    "1 90 3 10 20 30 5 6 7\n"
    "2 91 4 11 21 31 8 9 10\n";

std::string withReplaced(std::string text, const std::string& from, const std::string& to) {
  auto pos = text.find(from);
  REQUIRE(pos != std::string::npos);
  return text.replace(pos, from.size(), to);
}

std::string parseError(const std::string& text) {
  auto r = readBvhString(text, "bad.bvh");
  REQUIRE_FALSE(r.ok());
  return r.error().message;
}

double maxAbsDiff(const std::vector<double>& a, const std::vector<double>& b) {
  REQUIRE(a.size() == b.size());
  double m = 0.0;
  for (std::size_t i = 0; i < a.size(); ++i) m = std::max(m, std::abs(a[i] - b[i]));
  return m;
}

}  // namespace

TEST_CASE("BVH: a small file parses with channels, offsets, end sites and units", "[bvh]") {
  auto clip = readBvhString(kTiny, "tiny.bvh");
  REQUIRE(clip.ok());
  const Skeleton& s = clip->skeleton;
  CHECK(s.jointCount() == 2);
  CHECK(s.channelCount() == 9);
  CHECK(clip->frameCount == 2);
  CHECK(clip->frameTime == Approx(0.0333333));
  CHECK(clip->metresPerFileUnit == 0.01);  // an 80-unit leg is centimetres
  CHECK(s.restOffset(1).y == Approx(-0.40));
  REQUIRE(s.joint(1).endSite.has_value());
  CHECK(s.joint(1).endSite->y == Approx(-0.40));
  const Pose p = clip->pose(1);
  CHECK(p.translations[0].x == Approx(0.02));
  CHECK(p.translations[0].y == Approx(0.91));
  // Zrotation Xrotation Yrotation compose as Rz * Rx * Ry.
  const Quat expected = axisAngle({0, 0, 1}, degToRad(11)) * axisAngle({1, 0, 0}, degToRad(21)) * axisAngle({0, 1, 0}, degToRad(31));
  CHECK(std::abs(glm::dot(p.rotations[0], expected)) == Approx(1.0).margin(1e-12));
}

TEST_CASE("BVH: tabs, CRLF line ends and explicit units are accepted", "[bvh]") {
  std::string crlf;
  for (char c : std::string(kTiny)) {
    if (c == '\n')
      crlf += "\r\n";
    else
      crlf += c;
  }
  auto a = readBvhString(kTiny, "a.bvh");
  auto b = readBvhString(crlf, "b.bvh");
  REQUIRE(a.ok());
  REQUIRE(b.ok());
  CHECK(a->values == b->values);
  BvhReadOptions metres;
  metres.metresPerFileUnit = 1.0;
  auto m = readBvhString(kTiny, "m.bvh", metres);
  REQUIRE(m.ok());
  CHECK(m->skeleton.restOffset(1).y == Approx(-40.0));
}

TEST_CASE("BVH: position channels of a non-root joint replace its offset", "[bvh]") {
  const std::string text = withReplaced(kTiny, "CHANNELS 3 Xrotation Yrotation Zrotation", "CHANNELS 4 Yposition Xrotation Yrotation Zrotation");
  const std::string data =
      withReplaced(withReplaced(text, "1 90 3 10 20 30 5 6 7", "1 90 3 10 20 30 -35 5 6 7"), "2 91 4 11 21 31 8 9 10", "2 91 4 11 21 31 -30 8 9 10");
  auto clip = readBvhString(data, "pos.bvh");
  REQUIRE(clip.ok());
  const Pose p = clip->pose(1);
  CHECK(p.translations[1].y == Approx(-0.30));
  CHECK(p.translations[1].x == Approx(0.0));  // X keeps the offset's value
  // poses(): every frame, in order, as pose(f) gives it.
  const std::vector<Pose> all = clip->poses();
  REQUIRE(all.size() == static_cast<std::size_t>(clip->frameCount));
  for (int f = 0; f < clip->frameCount; ++f) {
    CHECK(all[f].translations == clip->pose(f).translations);
    CHECK(all[f].rotations == clip->pose(f).rotations);
  }
}

TEST_CASE("BVH: every rotation order round-trips through pose and back", "[bvh]") {
  const int orders[6][3] = {{0, 1, 2}, {0, 2, 1}, {1, 0, 2}, {1, 2, 0}, {2, 0, 1}, {2, 1, 0}};
  const double angles[][3] = {{10, 20, 30}, {-170, 85, 100}, {45, -89.9, -120}, {0, 90, 0}, {30, -90, 60}, {179, 1, -179}};
  for (const auto& order : orders) {
    for (const auto& a : angles) {
      const int axes[3] = {order[0], order[1], order[2]};
      const Quat q = composeEulerDegrees(axes, a);
      const auto back = decomposeEulerDegrees(q, {order[0], order[1], order[2]});
      const Quat q2 = composeEulerDegrees(axes, back);
      INFO("order " << order[0] << order[1] << order[2] << " angles " << a[0] << " " << a[1] << " " << a[2]);
      CHECK(std::abs(glm::dot(q, q2)) == Approx(1.0).margin(1e-12));
      CHECK(std::abs(back[1]) <= 90.0 + 1e-9);
    }
  }
}

TEST_CASE("BVH: malformed input gives one clear error naming file and line", "[bvh][errors]") {
  SECTION("empty file") { CHECK_THAT(parseError(""), Catch::Contains("bad.bvh:1: empty file")); }
  SECTION("truncated file") {
    const std::string t(kTiny);
    CHECK_THAT(parseError(t.substr(0, t.find("JOINT Leg") + 12)), Catch::Contains("bad.bvh:"));
    CHECK_THAT(parseError(t.substr(0, t.find("JOINT Leg") + 12)), Catch::Contains("file ends"));
  }
  SECTION("missing MOTION") {
    const std::string t(kTiny);
    CHECK_THAT(parseError(t.substr(0, t.find("MOTION"))), Catch::Contains("missing MOTION"));
  }
  SECTION("frame count larger than the data") {
    CHECK_THAT(parseError(withReplaced(kTiny, "Frames: 2", "Frames: 3")), Catch::Contains("file ends after 2 frames; 'Frames:' declares 3"));
  }
  SECTION("more data than declared") { CHECK_THAT(parseError(withReplaced(kTiny, "Frames: 2", "Frames: 1")), Catch::Contains("more frame data")); }
  SECTION("non-numeric value") {
    CHECK_THAT(parseError(withReplaced(kTiny, "8 9 10", "8 abc 10")), Catch::Contains("bad.bvh:20: frame 1: expected a number, got 'abc'"));
  }
  SECTION("NaN and inf values") {
    CHECK_THAT(parseError(withReplaced(kTiny, "8 9 10", "8 nan 10")), Catch::Contains("not finite"));
    CHECK_THAT(parseError(withReplaced(kTiny, "8 9 10", "8 inf 10")), Catch::Contains("not finite"));
    CHECK_THAT(parseError(withReplaced(kTiny, "OFFSET 0 -40 0\n\t\tCHANNELS", "OFFSET 0 NaN 0\n\t\tCHANNELS")), Catch::Contains("OFFSET of 'Leg'"));
  }
  SECTION("wrong number of values on a frame line") {
    CHECK_THAT(parseError(withReplaced(kTiny, "8 9 10", "8 9")), Catch::Contains("frame 1 has 8 values; the hierarchy declares 9 channels"));
  }
  SECTION("unknown channel name") {
    CHECK_THAT(parseError(withReplaced(kTiny, "Xrotation Yrotation Zrotation", "Xrotation Wrotation Zrotation")),
               Catch::Contains("bad.bvh:9: unknown channel 'Wrotation'"));
  }
  SECTION("unbalanced braces") {
    CHECK_THAT(parseError(withReplaced(kTiny, "\t\t}\n\t}\n}\n", "\t\t}\n\t}\n")), Catch::Contains("unbalanced braces"));
    CHECK_THAT(parseError(withReplaced(kTiny, "\t\t{\n\t\t\tOFFSET 0 -40 0\n\t\t}", "\t\t{\n\t\t\tOFFSET 0 -40 0\n")),
               Catch::Contains("unbalanced braces"));
  }
  SECTION("zero, negative, tiny or huge frame time") {
    for (const char* t : {"0", "-0.1", "1e-9", "1e300", "11"})
      CHECK_THAT(parseError(withReplaced(kTiny, "Frame Time: 0.0333333", std::string("Frame Time: ") + t)),
                 Catch::Contains("frame time must be between 1e-5 and 10 s"));
  }
  SECTION("finite but absurd values") {
    CHECK_THAT(parseError(withReplaced(kTiny, "OFFSET 0 -40 0\n\t\tCHANNELS", "OFFSET 0 1e308 0\n\t\tCHANNELS")),
               Catch::Contains("OFFSET of 'Leg': value 1e308 is beyond +-1e7"));
    CHECK_THAT(parseError(withReplaced(kTiny, "8 9 10", "8 9 2e7")), Catch::Contains("frame 1: value 2e7 is beyond +-1e7"));
  }
  SECTION("control characters in names are escaped in the message") {
    const std::string e = parseError(
        withReplaced(withReplaced(kTiny, "JOINT Leg", "JOINT \x1b[31mLeg"), "Xrotation Yrotation Zrotation", "Xrotation Wrotation Zrotation"));
    CHECK_THAT(e, Catch::Contains("\\x1b[31m"));
    CHECK(e.find('\x1b') == std::string::npos);
  }
  SECTION("duplicate joint names") {
    CHECK_THAT(parseError(withReplaced(kTiny, "JOINT Leg", "JOINT Hips")), Catch::Contains("duplicate joint name 'Hips'"));
  }
  SECTION("a 1e9 declared frame count with a tiny file does not allocate it") {
    // If the reader trusted the count it would reserve 9e9 doubles (72 GB) and die here.
    CHECK_THAT(parseError(withReplaced(kTiny, "Frames: 2", "Frames: 1000000000")), Catch::Contains("file ends after 2 frames"));
    CHECK_THAT(parseError(withReplaced(kTiny, "Frames: 2", "Frames: 99999999999")), Catch::Contains("frame count must be a whole number"));
  }
  SECTION("missing file") {
    auto r = readBvhFile("/nonexistent/x.bvh");
    REQUIRE_FALSE(r.ok());
    CHECK_THAT(r.error().message, Catch::Contains("/nonexistent/x.bvh: cannot open file"));
  }
}

TEST_CASE("BVH: valid variations from the wild are accepted", "[bvh]") {
  const auto plain = readBvhString(kTiny, "tiny.bvh");
  REQUIRE(plain.ok());
  SECTION("a UTF-8 byte order mark") {
    auto r = readBvhString("\xEF\xBB\xBF" + std::string(kTiny), "bom.bvh");
    REQUIRE(r.ok());
    CHECK(r->values == plain->values);
  }
  SECTION("the opening brace on the joint's line") {
    auto r = readBvhString(withReplaced(withReplaced(kTiny, "ROOT Hips\n{", "ROOT Hips {"), "JOINT Leg\n\t{", "JOINT Leg {"), "brace.bvh");
    REQUIRE(r.ok());
    CHECK(r->skeleton.jointName(1) == "Leg");
    CHECK(r->values == plain->values);
  }
  SECTION("form feeds and vertical tabs between values (the reader once spun on them)") {
    auto r = readBvhString(withReplaced(kTiny, "8 9 10", "8\f9\v10"), "ff.bvh");
    REQUIRE(r.ok());
    CHECK(r->values == plain->values);
  }
}

namespace {
std::string inUnits(BvhClip clip, double metresPerUnit) {
  clip.setFileUnits(metresPerUnit);
  return writeBvhString(clip);
}
}  // namespace

TEST_CASE("BVH: units are detected from the body, or asked for", "[bvh]") {
  const BvhClip walk = makeSampleWalk();  // a 0.82 m leg
  const auto base = roleTrackOf(walk);
  REQUIRE(base.ok());
  for (const auto& [name, metres] : {std::pair{"metres", 1.0},
                                     {"centimetres", 0.01},
                                     {"millimetres", 0.001},
                                     {"inches", 0.0254},
                                     {"feet", 0.3048},
                                     {"CMU units", kCmuMetresPerUnit}}) {
    INFO(name);
    auto r = readBvhString(inUnits(walk, metres), "units.bvh");
    REQUIRE(r.ok());
    CHECK(r->metresPerFileUnit == metres);
    CHECK_THAT(r->unitsReason, Catch::StartsWith("detected: the leg (hip to ankle) is"));
    CHECK_THAT(r->unitsReason, Catch::Contains(name));
    CHECK_THAT(r->unitsReason, Catch::Contains("an adult's leg"));
    auto track = roleTrackOf(*r);
    REQUIRE(track.ok());
    CHECK(track->bodyScale == Approx(base->bodyScale).epsilon(1e-9));
    CHECK(track->frames[5][index(Role::kNeck)].y == Approx(base->frames[5][index(Role::kNeck)].y).epsilon(1e-9));
  }
  // CMU's own proportions: a 0.85 m leg of 15 units (femur and tibia of about 7.5 each).
  {
    auto cmu = readBvhString(inUnits(walk, 0.82 / 14.5), "cmu.bvh");
    REQUIRE(cmu.ok());
    CHECK(cmu->metresPerFileUnit == kCmuMetresPerUnit);
    CHECK_THAT(cmu->unitsReason, Catch::Contains("14.5 file units, 0.818 m in CMU units (1/0.45 inch)"));
  }
  // A leg no usual unit makes human (a 300-unit toy): refused, naming the way out.
  const std::string odd = inUnits(walk, 0.82 / 300.0);
  auto r = readBvhString(odd, "toy.bvh");
  REQUIRE_FALSE(r.ok());
  CHECK_THAT(r.error().message, Catch::Contains("cannot tell the units: the leg is 300 file units long"));
  CHECK_THAT(r.error().message, Catch::Contains("as CMU units"));
  CHECK_THAT(r.error().message, Catch::Contains("--units"));
  BvhReadOptions given;
  given.metresPerFileUnit = 0.82 / 300.0;
  auto explicitUnits = readBvhString(odd, "toy.bvh", given);
  REQUIRE(explicitUnits.ok());
  CHECK(explicitUnits->unitsReason == "given");
  CHECK(roleTrackOf(*explicitUnits)->bodyScale == Approx(base->bodyScale).epsilon(1e-9));

  CHECK(parseLengthUnit("in") == 0.0254);
  CHECK(parseLengthUnit("cmu") == kCmuMetresPerUnit);
  CHECK(parseLengthUnit("0.056") == 0.056);
  CHECK_FALSE(parseLengthUnit("furlong"));
  CHECK_FALSE(parseLengthUnit("-1"));
  CHECK_FALSE(parseLengthUnit("0"));
}

TEST_CASE("BVH: no input can exhaust memory or the stack", "[bvh][errors]") {
  SECTION("size limit, for strings and for endless files") {
    BvhReadOptions small;
    small.maxBytes = 100;
    auto r = readBvhString(kTiny, "big.bvh", small);
    REQUIRE_FALSE(r.ok());
    CHECK_THAT(r.error().message, Catch::Contains("big.bvh: larger than the limit of 100 bytes"));
    small.maxBytes = std::size_t{1} << 20;
    REQUIRE(std::filesystem::exists("/dev/zero"));
    auto zero = readBvhFile("/dev/zero", small);
    REQUIRE_FALSE(zero.ok());
    CHECK_THAT(zero.error().message, Catch::Contains("/dev/zero: larger than the limit of 1 MiB"));
  }
  SECTION("a regular file over the limit is refused from its size, before a byte of it is read") {
    const std::string big = test::tmpPath("sparse-300MiB.bvh");
    { std::ofstream(big) << kTiny; }
    std::filesystem::resize_file(big, std::uintmax_t{300} << 20);  // sparse: no disk, and nothing to read but zeros
    auto readBytes = [] {                                          // what this process has read() so far (Linux)
      std::ifstream io("/proc/self/io");
      std::string key;
      std::uint64_t value = 0;
      while (io >> key >> value)
        if (key == "rchar:") return value;
      FAIL("no rchar in /proc/self/io");
      return std::uint64_t{0};
    };
    const std::uint64_t before = readBytes();
    auto r = readBvhFile(big);
    const std::uint64_t read = readBytes() - before;
    std::filesystem::remove(big);
    REQUIRE_FALSE(r.ok());
    CHECK_THAT(r.error().message, Catch::Contains("larger than the limit of 256 MiB"));
    CHECK(read < (std::uint64_t{1} << 20));  // /proc/self/io itself is a few hundred bytes
  }
  SECTION("5,000 nested joints parse and write on a 256 KiB stack") {
    std::string text = "HIERARCHY\nROOT J0\n{\nOFFSET 0 0 0\nCHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation\n";
    const int depth = 5000;
    for (int j = 1; j < depth; ++j) text += "JOINT J" + std::to_string(j) + "\n{\nOFFSET 0 0.1 0\n";
    text += "End Site\n{\nOFFSET 0 0.1 0\n}\n";
    for (int j = 0; j < depth; ++j) text += "}\n";
    text += "MOTION\nFrames: 1\nFrame Time: 0.01\n0 0 0 0 0 0\n";
    struct Job {
      const std::string* text;
      bool parsed = false, rewritten = false;
      int joints = 0;
    } job{&text};
    pthread_attr_t attr;
    pthread_attr_init(&attr);
    pthread_attr_setstacksize(&attr, 256 * 1024);
    pthread_t thread;
    auto body = [](void* p) -> void* {
      auto* jb = static_cast<Job*>(p);
      BvhReadOptions metres;
      metres.metresPerFileUnit = 1.0;
      auto clip = readBvhString(*jb->text, "deep.bvh", metres);
      jb->parsed = clip.ok();
      if (clip.ok()) {
        jb->joints = clip->skeleton.jointCount();
        jb->rewritten = readBvhString(writeBvhString(*clip), "deep-again.bvh", metres).ok();
      }
      return nullptr;
    };
    REQUIRE(pthread_create(&thread, &attr, body, &job) == 0);
    pthread_join(thread, nullptr);
    pthread_attr_destroy(&attr);
    CHECK(job.parsed);
    CHECK(job.joints == depth);
    CHECK(job.rewritten);
  }
}

TEST_CASE("BVH: the writer never leaves a partial file", "[bvh][errors]") {
  auto clip = readBvhString(kTiny, "tiny.bvh");
  REQUIRE(clip.ok());
  const std::string path = test::tmpPath("partial.bvh");
  std::filesystem::remove(path);
  BvhClip broken = *clip;
  broken.values[4] = std::nan("");
  CHECK_FALSE(writeBvhFile(path, broken).ok());
  CHECK_FALSE(std::filesystem::exists(path));
  CHECK_FALSE(writeBvhFile(test::tmpPath("no-such-dir/x.bvh"), *clip).ok());
  // A failed write must not clobber an existing good file either.
  REQUIRE(writeBvhFile(path, *clip).ok());
  CHECK_FALSE(writeBvhFile(path, broken).ok());
  auto again = readBvhFile(path);
  REQUIRE(again.ok());
  CHECK(again->values == clip->values);
  for (const auto& e : std::filesystem::directory_iterator(EEMC_TEST_TMP_DIR)) CHECK(e.path().string().find(".tmp") == std::string::npos);
}

TEST_CASE("BVH: the writer writes through links, into FIFOs and devices, and keeps permissions", "[bvh][errors]") {
  namespace fs = std::filesystem;
  auto clip = readBvhString(kTiny, "tiny.bvh");
  REQUIRE(clip.ok());
  const std::string expected = writeBvhString(*clip);
  auto contents = [](const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    return std::string(std::istreambuf_iterator<char>(in), {});
  };
  const fs::path dir = test::tmpPath("writer-targets");
  fs::remove_all(dir);
  fs::create_directories(dir);
  SECTION("a symbolic link stays a link; the file it names is written, even through a dangling link") {
    fs::create_symlink("named.bvh", dir / "link.bvh");
    REQUIRE(writeBvhFile((dir / "link.bvh").string(), *clip).ok());
    CHECK(fs::is_symlink(fs::symlink_status(dir / "link.bvh")));
    CHECK(contents((dir / "named.bvh").string()) == expected);
    REQUIRE(writeBvhFile((dir / "link.bvh").string(), *clip).ok());  // now to an existing file
    CHECK(fs::is_symlink(fs::symlink_status(dir / "link.bvh")));
  }
  SECTION("an existing file keeps its mode") {
    const fs::path p = dir / "readonly.bvh";
    { std::ofstream(p) << "old"; }
    fs::permissions(p, fs::perms::owner_read | fs::perms::group_read | fs::perms::others_read, fs::perm_options::replace);
    REQUIRE(writeBvhFile(p.string(), *clip).ok());
    CHECK(fs::status(p).permissions() == (fs::perms::owner_read | fs::perms::group_read | fs::perms::others_read));
    CHECK(contents(p.string()) == expected);
  }
  SECTION("a FIFO is written into, not replaced") {
    const fs::path p = dir / "pipe";
    REQUIRE(mkfifo(p.c_str(), 0600) == 0);
    std::string got;
    std::thread reader([&] { got = contents(p.string()); });
    const Status st = writeBvhFile(p.string(), *clip);
    if (!st.ok()) std::ofstream(p.string()) << "";  // the reader still waits for a writer
    reader.join();
    REQUIRE(st.ok());
    CHECK(fs::is_fifo(fs::status(p)));
    CHECK(got == expected);
  }
  SECTION("/dev/null stays a device") {
    REQUIRE(fs::is_character_file(fs::status("/dev/null")));
    REQUIRE(writeBvhFile("/dev/null", *clip).ok());
    CHECK(fs::is_character_file(fs::status("/dev/null")));
  }
  SECTION("a directory is an error") { CHECK_THAT(writeBvhFile(dir.string(), *clip).error().message, Catch::Contains("is a directory")); }
  SECTION("a name of 250 characters fits (the temporary name is bounded)") {
    const fs::path p = dir / (std::string(246, 'n') + ".bvh");
    REQUIRE(writeBvhFile(p.string(), *clip).ok());
    CHECK(contents(p.string()) == expected);
  }
  std::size_t leftovers = 0;
  for (const auto& e : fs::directory_iterator(dir)) leftovers += e.path().filename().string().find(".tmp") != std::string::npos;
  CHECK(leftovers == 0);
}

namespace {
std::string fileText(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), {});
}
unsigned modeOf(const std::filesystem::path& p) {
  struct stat st {};
  REQUIRE(::lstat(p.c_str(), &st) == 0);
  return st.st_mode & 07777u;
}

// Plants a symbolic link to `victim` at each temporary name the writer announces, before it creates
// it: an attacker who guessed the name, or won the race for it.
class LinkPlanter final : public TemporaryFileWatcher {
 public:
  LinkPlanter(std::filesystem::path victim, int plants) : victim_(std::move(victim)), left_(plants) {}
  void pending(const char* path) noexcept override {
    announced.emplace_back(path);
    existedBefore = existedBefore || std::filesystem::exists(std::filesystem::symlink_status(path));
    if (left_ > 0 && ::symlink(victim_.c_str(), path) == 0) --left_;
    ++open;
  }
  void settled() noexcept override { --open; }
  std::vector<std::string> announced;
  bool existedBefore = false;
  int open = 0;

 private:
  std::filesystem::path victim_;
  int left_;
};
}  // namespace

TEST_CASE("BVH: a link planted at the temporary name is never followed", "[bvh][errors][security]") {
  namespace fs = std::filesystem;
  auto clip = readBvhString(kTiny, "tiny.bvh");
  REQUIRE(clip.ok());
  const std::string expected = writeBvhString(*clip);
  const fs::path dir = test::tmpPath("planted-links");
  fs::remove_all(dir);
  fs::create_directories(dir / "shared");
  const fs::path victim = dir / "victim.secret", out = dir / "shared" / "out.bvh";
  { std::ofstream(victim) << "the victim's own bytes"; }
  fs::permissions(victim, fs::perms::owner_read | fs::perms::owner_write, fs::perm_options::replace);

  SECTION("links on the first names: each is refused, a fresh name is drawn, the victim stays as it was") {
    LinkPlanter planter(victim, 3);
    const Status st = writeBvhFile(out.string(), *clip, {&planter});
    REQUIRE(st.ok());
    CHECK(planter.announced.size() == 4);
    CHECK_FALSE(planter.existedBefore);  // announced before the writer creates it
    CHECK(planter.open == 0);            // and settled again, whatever became of it
    CHECK(fileText(victim) == "the victim's own bytes");
    CHECK(modeOf(victim) == 0600u);
    CHECK_FALSE(fs::is_symlink(fs::symlink_status(out)));
    CHECK(fileText(out) == expected);
    const mode_t mask = ::umask(022);
    ::umask(mask);
    CHECK(modeOf(out) == (0666u & ~static_cast<unsigned>(mask)));  // a new file's mode, not the victim's
  }
  SECTION("an existing output keeps its own mode, not the victim's") {
    { std::ofstream(out) << "old"; }
    fs::permissions(out, fs::perms::owner_read | fs::perms::group_read | fs::perms::others_read, fs::perm_options::replace);
    LinkPlanter planter(victim, 1);
    REQUIRE(writeBvhFile(out.string(), *clip, {&planter}).ok());
    CHECK(fileText(victim) == "the victim's own bytes");
    CHECK(modeOf(victim) == 0600u);
    CHECK(modeOf(out) == 0444u);
    CHECK(fileText(out) == expected);
  }
  SECTION("a dangling link creates nothing where it points") {
    const fs::path nowhere = dir / "created-through-a-link";
    LinkPlanter planter(nowhere, 2);
    REQUIRE(writeBvhFile(out.string(), *clip, {&planter}).ok());
    CHECK_FALSE(fs::exists(fs::symlink_status(nowhere)));
    CHECK(fileText(out) == expected);
  }
  SECTION("a link on every name: the write fails, and touches neither the victim nor the output") {
    { std::ofstream(out) << "old"; }
    LinkPlanter planter(victim, 1000);
    const Status st = writeBvhFile(out.string(), *clip, {&planter});
    REQUIRE_FALSE(st.ok());
    CHECK_THAT(st.error().message, Catch::Contains("cannot create a temporary file") && Catch::Contains("File exists"));
    CHECK(planter.open == 0);
    CHECK(fileText(victim) == "the victim's own bytes");
    CHECK(modeOf(victim) == 0600u);
    CHECK(fileText(out) == "old");
  }
  // The names are drawn afresh, long and random: nothing to plant in advance.
  LinkPlanter none(victim, 0);
  REQUIRE(writeBvhFile(out.string(), *clip, {&none}).ok());
  REQUIRE(writeBvhFile(out.string(), *clip, {&none}).ok());
  REQUIRE(none.announced.size() == 2);
  CHECK(none.announced[0] != none.announced[1]);
  CHECK(fs::path(none.announced[0]).filename().string().size() == std::string(".out.bvh.tmp").size() + 20);
}

TEST_CASE("BVH: the writer keeps permission bits, never set-id bits", "[bvh][errors][security]") {
  namespace fs = std::filesystem;
  auto clip = readBvhString(kTiny, "tiny.bvh");
  REQUIRE(clip.ok());
  const fs::path p = test::tmpPath("setid.bvh");
  fs::remove(p);
  { std::ofstream(p) << "old"; }
  REQUIRE(::chmod(p.c_str(), 06750) == 0);
  REQUIRE(writeBvhFile(p.string(), *clip).ok());
  CHECK(modeOf(p) == 0750u);
}

TEST_CASE("BVH: a link of another user in a shared directory is not followed", "[bvh][errors][security]") {
  namespace fs = std::filesystem;
  auto clip = readBvhString(kTiny, "tiny.bvh");
  REQUIRE(clip.ok());
  const fs::path dir = test::tmpPath("sticky");
  fs::remove_all(dir);
  fs::create_directories(dir / "shared");
  REQUIRE(::chmod((dir / "shared").c_str(), 01777) == 0);
  const fs::path victim = dir / "victim.secret", link = dir / "shared" / "out.bvh";
  { std::ofstream(victim) << "the victim's own bytes"; }
  REQUIRE(::symlink(victim.c_str(), link.c_str()) == 0);
  // Our own link there is followed, as anywhere else.
  {
    const fs::path mine = dir / "shared" / "mine.bvh", named = dir / "mine-named.bvh";
    REQUIRE(::symlink(named.c_str(), mine.c_str()) == 0);
    REQUIRE(writeBvhFile(mine.string(), *clip).ok());
    CHECK(fileText(named) == writeBvhString(*clip));
  }
  if (::geteuid() != 0) {
    WARN("not root: cannot give a link another owner; only links of our own were checked");
    return;
  }
  REQUIRE(::lchown(link.c_str(), 54321, 54321) == 0);  // the planting user's
  const Status st = writeBvhFile(link.string(), *clip);
  REQUIRE_FALSE(st.ok());
  CHECK_THAT(st.error().message, Catch::Contains("symbolic link of another user in a shared (sticky, world-writable) directory"));
  CHECK(fileText(victim) == "the victim's own bytes");
  CHECK(fs::is_symlink(fs::symlink_status(link)));
}

TEST_CASE("BVH: a file in a read-only directory is refused with the reason", "[bvh][errors]") {
  namespace fs = std::filesystem;
  auto clip = readBvhString(kTiny, "tiny.bvh");
  REQUIRE(clip.ok());
  const fs::path dir = test::tmpPath("read-only-dir");
  fs::remove_all(dir);
  fs::create_directories(dir);
  const fs::path p = dir / "writable.bvh";
  { std::ofstream(p) << "old"; }
  REQUIRE(::chmod(p.c_str(), 0666) == 0);
  REQUIRE(::chmod(dir.c_str(), 0555) == 0);
  // Root ignores directory permissions: the write runs in a child that has given them up.
  int pipeFd[2];
  REQUIRE(::pipe(pipeFd) == 0);
  const pid_t child = ::fork();
  REQUIRE(child >= 0);
  if (child == 0) {
    ::close(pipeFd[0]);
    if (::geteuid() == 0 && (::setgid(65534) != 0 || ::setuid(65534) != 0)) ::_exit(3);
    const Status st = writeBvhFile(p.string(), *clip);
    const std::string message = st.ok() ? std::string("ok") : st.error().message;
    (void)!::write(pipeFd[1], message.data(), message.size());
    ::_exit(0);
  }
  ::close(pipeFd[1]);
  std::string message;
  char buf[512];
  for (::ssize_t n; (n = ::read(pipeFd[0], buf, sizeof buf)) > 0;) message.append(buf, static_cast<std::size_t>(n));
  ::close(pipeFd[0]);
  int status = 0;
  ::waitpid(child, &status, 0);
  ::chmod(dir.c_str(), 0755);
  REQUIRE(WIFEXITED(status));
  REQUIRE(WEXITSTATUS(status) == 0);
  CHECK_THAT(message, Catch::Contains("cannot create a temporary file in") && Catch::Contains("Permission denied") &&
                          Catch::Contains("its directory must be writable"));
  CHECK(fileText(p) == "old");
}

TEST_CASE("BVH: the bundled sample walk is a valid, role-mapped clip", "[bvh][sample]") {
  const BvhClip clip = makeSampleWalk();
  CHECK(clip.skeleton.hasRoles());
  auto reread = readBvhString(writeBvhString(clip), "sample.bvh");
  REQUIRE(reread.ok());
  CHECK(reread->frameCount == clip.frameCount);
  CHECK(maxAbsDiff(reread->values, clip.values) <= 1e-9);
  auto track = roleTrackOf(*reread);
  REQUIRE(track.ok());
  CHECK(track->bodyScale == Approx(0.82));
  // Walks forward along +Z at the requested speed.
  const double dz = track->frames.back()[index(Role::kPelvis)].z - track->frames.front()[index(Role::kPelvis)].z;
  CHECK(dz / clip.duration() == Approx(SampleWalkOptions{}.speed).epsilon(1e-6));
}

TEST_CASE("BVH: every shared Bandai file loads with plausible anatomy and round-trips", "[bvh][shared]") {
  const auto files = test::sharedBvhFiles();
  CHECK(files.size() == 788);  // both datasets: walks, runs, dashes and dataset-2's 236 walk-turn-left clips
  int checked = 0;
  for (const auto& path : files) {
    INFO(path);
    auto clip = readBvhFile(path);
    REQUIRE(clip.ok());
    // Frame and joint counts as the file states them.
    std::ifstream in(path);
    std::string line;
    int joints = 0, declaredFrames = -1, dataLines = 0;
    bool motion = false;
    while (std::getline(in, line)) {
      if (!line.empty() && line.back() == '\r') line.pop_back();
      if (motion) {
        if (line.rfind("Frames:", 0) == 0)
          declaredFrames = std::stoi(line.substr(7));
        else if (line.rfind("Frame Time:", 0) != 0 && line.find_first_not_of(" \t") != std::string::npos)
          ++dataLines;
      } else if (line.find("ROOT ") != std::string::npos || line.find("JOINT ") != std::string::npos) {
        ++joints;
      } else if (line.rfind("MOTION", 0) == 0) {
        motion = true;
      }
    }
    CHECK(clip->skeleton.jointCount() == joints);
    CHECK(clip->frameCount == declaredFrames);
    CHECK(clip->frameCount == dataLines);
    REQUIRE(clip->skeleton.hasRoles());
    auto track = roleTrackOf(*clip);
    REQUIRE(track.ok());
    CHECK(track->bodyScale > 0.7);
    CHECK(track->bodyScale < 0.9);
    const auto& f0 = track->frames.front();
    const double lowerAnkle = std::min(f0[index(Role::kLeftAnkle)].y, f0[index(Role::kRightAnkle)].y);
    const double pelvisAbove = f0[index(Role::kPelvis)].y - lowerAnkle;
    CHECK(pelvisAbove > 0.55);
    CHECK(pelvisAbove < 0.95);

    // read -> write -> read reproduces every channel.
    auto again = readBvhString(writeBvhString(*clip), path + " (rewritten)");
    REQUIRE(again.ok());
    CHECK(again->frameCount == clip->frameCount);
    CHECK(again->frameTime == clip->frameTime);
    CHECK(again->skeleton.jointCount() == clip->skeleton.jointCount());
    CHECK(maxAbsDiff(again->values, clip->values) <= 1e-6);
    ++checked;
  }
  CHECK(checked == static_cast<int>(files.size()));
}

TEST_CASE("BVH: poses written back into channels reproduce the same motion", "[bvh][shared]") {
  // Exercises the Euler decomposition on real data: pose -> channels -> pose must give the same
  // world joint positions (the angles themselves may legitimately differ by equivalent triples).
  for (const char* name : {"dataset-1_walk_normal_001.bvh", "dataset-2_run_active_049.bvh", "dataset-1_dash_angry_001.bvh"}) {
    auto clip = readBvhFile(test::sharedClip(name));
    REQUIRE(clip.ok());
    BvhClip copy = *clip;
    const int n = clip->skeleton.jointCount();
    Pose pose(n);
    for (int f = 0; f < clip->frameCount; ++f) {
      clip->poseInto(f, pose);
      copy.setFrameFromPose(f, pose);
    }
    std::vector<Vec3> a(n), b(n);
    std::vector<Quat> ra(n), rb(n);
    double worst = 0.0;
    for (int f = 0; f < clip->frameCount; ++f) {
      forwardKinematics(clip->skeleton, clip->pose(f), a, ra);
      forwardKinematics(copy.skeleton, copy.pose(f), b, rb);
      for (int j = 0; j < n; ++j) worst = std::max(worst, glm::length(a[j] - b[j]));
    }
    INFO(name);
    CHECK(worst < 1e-9);
  }
}

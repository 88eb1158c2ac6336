// The binary model pack (io/model_pack.hpp): the shipped pack is the shipped JSON bundle, bit for bit in
// every reading; loading it takes few allocations; and every damaged or inconsistent pack is refused with
// an error naming the field or the byte, never a crash.
#include <catch2/catch.hpp>

#include <bit>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <string>
#include <vector>

#include <eemc/io/model_bundle_json.hpp>
#include <eemc/io/model_pack.hpp>
#include <eemc/models/emotion_labels.hpp>

#include "support/alloc_counter.hpp"
#include "support/models_test_util.hpp"
#include "support/shipped_models.hpp"

using namespace eemc;
using Catch::Contains;

namespace {

const std::string kShippedPack = std::string(EEMC_SOURCE_DIR) + "/models/eemc-models.pack";

std::span<const std::byte> bytesOf(const std::string& s) { return std::as_bytes(std::span<const char>(s)); }

const std::string& packOfShipped() {
  static const std::string bytes = writeModelPack(*test::shippedModels()).value();
  return bytes;
}

// Re-seals a tampered payload (header checksum), so the check under test is the one that fires.
void reseal(std::string& pack) {
  const std::uint64_t sum = detail::packChecksum(bytesOf(pack).subspan(32));
  for (int i = 0; i < 8; ++i) pack[24 + static_cast<std::size_t>(i)] = static_cast<char>((sum >> (8 * i)) & 0xff);
}

std::uint32_t u32At(const std::string& s, std::size_t at) {
  std::uint32_t v = 0;
  for (int i = 0; i < 4; ++i) v |= static_cast<std::uint32_t>(static_cast<unsigned char>(s[at + static_cast<std::size_t>(i)])) << (8 * i);
  return v;
}
void putU32(std::string& s, std::size_t at, std::uint32_t v) {
  for (int i = 0; i < 4; ++i) s[at + static_cast<std::size_t>(i)] = static_cast<char>((v >> (8 * i)) & 0xff);
}
void putF32(std::string& s, std::size_t at, float v) { putU32(s, at, std::bit_cast<std::uint32_t>(v)); }
void putF64(std::string& s, std::size_t at, double v) {
  const auto bits = std::bit_cast<std::uint64_t>(v);
  putU32(s, at, static_cast<std::uint32_t>(bits));
  putU32(s, at + 4, static_cast<std::uint32_t>(bits >> 32));
}

// Byte offsets of the first sections, walked the way docs/model-format.md lays them out.
struct Layout {
  std::size_t labels = 0, standardiser = 0, contextWindows = 0, forest = 0, forestTrees = 0, forestNodes = 0, forestNodeCount = 0;
};
Layout layoutOf(const std::string& p) {
  Layout l;
  std::size_t at = 32;
  auto str = [&] { at += 4 + u32At(p, at); };
  str();  // feature set version
  const std::uint32_t names = u32At(p, at);
  at += 4;
  for (std::uint32_t i = 0; i < names; ++i) str();
  l.labels = at;
  const std::uint32_t labels = u32At(p, at);
  at += 4;
  for (std::uint32_t i = 0; i < labels; ++i) {
    str();
    str();
    at += 12;
  }
  l.standardiser = at;
  const std::uint32_t n = u32At(p, at);
  at += 4 + 16 * n;
  at += 4 + 4 * u32At(p, at);  // degenerate features
  l.contextWindows = at;
  at += 4;
  l.forest = at;    // classifier.pleasure
  at += 4 + 4 + 4;  // features, max depth, base score
  str();            // objective
  at += 12;         // writer version
  l.forestTrees = at;
  at += 4 + 8 * u32At(p, at);
  l.forestNodeCount = at;
  l.forestNodes = at + 4;
  return l;
}

Error packError(const std::string& pack) {
  auto r = readModelPack(bytesOf(pack), "bad.pack");
  REQUIRE_FALSE(r.ok());
  return r.error();
}

}  // namespace

TEST_CASE("model pack: the shipped pack is the shipped JSON bundle, reading for reading", "[pack]") {
  const ModelBundle& json = *test::shippedModels();
  auto loaded = loadModelPack(kShippedPack);
  INFO((loaded.ok() ? "" : loaded.error().message) << " (rebuild it: eemc pack -o models/eemc-models.pack)");
  REQUIRE(loaded.ok());
  // Byte for byte what `eemc pack` makes of the JSON bundle today: a retrained bundle needs a new pack.
  CHECK(eemc_test::readFile(kShippedPack) == packOfShipped());
  const ModelBundle& pack = *loaded;
  CHECK(pack.sourcePath() == kShippedPack);
  CHECK(pack.classifierContextWindows() == json.classifierContextWindows());
  CHECK(pack.standardiser().mean() == json.standardiser().mean());
  CHECK(pack.standardiser().scale() == json.standardiser().scale());
  CHECK(pack.standardiser().degenerateFeatures() == json.standardiser().degenerateFeatures());
  CHECK(pack.latentForests().size() == json.latentForests().size());
  CHECK(pack.directForests().size() == json.directForests().size());
  for (std::size_t a = 0; a < 3; ++a) {
    CHECK(pack.classifier(a).nodeCount() == json.classifier(a).nodeCount());
    CHECK(pack.classifier(a).treeCount() == json.classifier(a).treeCount());
    CHECK(pack.classifier(a).maxDepth() == json.classifier(a).maxDepth());
  }
  auto wj = json.makeGeneratorWorkspace(), wp = pack.makeGeneratorWorkspace();
  for (const EmotionLabel& label : kEmotionLabels) {
    INFO(label.key);
    LmaFeatureVector gj{}, gp{}, dj{}, dp{};
    REQUIRE(json.generate(label.pad, gj, wj).ok());
    REQUIRE(pack.generate(label.pad, gp, wp).ok());
    REQUIRE(json.generateDirect(label.pad, dj).ok());
    REQUIRE(pack.generateDirect(label.pad, dp).ok());
    CHECK(gj == gp);
    CHECK(dj == dp);
    const Pad cj = json.classify(dj, gj), cp = pack.classify(dp, gp);
    CHECK(cj.p == cp.p);
    CHECK(cj.a == cp.a);
    CHECK(cj.d == cp.d);
  }
  REQUIRE(pack.hasExpressionLayer() == json.hasExpressionLayer());
  CHECK(pack.expressionLayer().kernelWidth() == json.expressionLayer().kernelWidth());
  for (std::size_t l = 0; l < kLabelCount; ++l) {
    const ExpressionStyle &a = pack.expressionLayer().style(l), &b = json.expressionLayer().style(l);
    CHECK(a.present == b.present);
    CHECK(a.clips == b.clips);
    CHECK(a.swing == b.swing);
    CHECK(a.pelvisHeight == b.pelvisHeight);
    CHECK(a.stepLengthRatio == b.stepLengthRatio);
  }
  const NeutralPace &pp = pack.expressionLayer().neutralPace(), &jp = json.expressionLayer().neutralPace();
  REQUIRE(jp.present);
  CHECK(pp.present);
  CHECK(pp.cadenceLow == jp.cadenceLow);
  CHECK(pp.cadenceHigh == jp.cadenceHigh);
  CHECK(pp.speedLow == jp.speedLow);
  CHECK(pp.speedHigh == jp.speedHigh);
  CHECK(pack.provenance().data == json.provenance().data);
  CHECK(pack.provenance().metrics == json.provenance().metrics);
  // Writing the read pack again gives the same bytes.
  CHECK(writeModelPack(pack).value() == packOfShipped());
}

TEST_CASE("model pack: loading the shipped pack takes a few hundred allocations", "[pack]") {
  const std::string bytes = eemc_test::readFile(kShippedPack);
  REQUIRE(bytes.size() > 1000);
  if (!eemc_test::allocationCountingAvailable()) return;  // a sanitizer owns malloc
  const std::uint64_t before = eemc_test::allocationCount();
  auto pack = readModelPack(bytesOf(bytes), "pack");
  const std::uint64_t allocations = eemc_test::allocationCount() - before;
  REQUIRE(pack.ok());
  INFO(allocations << " allocations");
  CHECK(allocations <= 1000);
  CHECK(allocations >= 50);  // the counter sees them: one per forest array at least
}

TEST_CASE("model pack: loadModelBundle takes a pack as well as a manifest; a missing file names its path", "[pack]") {
  CHECK(isModelPackFile(kShippedPack));
  CHECK_FALSE(isModelPackFile(std::string(EEMC_SOURCE_DIR) + "/models/eemc-models.json"));
  CHECK_FALSE(isModelPackFile("/nonexistent/x.pack"));
  auto viaManifestLoader = loadModelBundle(kShippedPack);
  REQUIRE(viaManifestLoader.ok());
  CHECK(viaManifestLoader->classifier(0).nodeCount() == test::shippedModels()->classifier(0).nodeCount());
  auto missing = loadModelPack("/nonexistent/dir/m.pack");
  REQUIRE_FALSE(missing.ok());
  CHECK(missing.error().code == ErrorCode::kIoError);
  CHECK_THAT(missing.error().message, Contains("/nonexistent/dir/m.pack"));
}

TEST_CASE("model pack: a file name as a string, a string_view or a std::filesystem::path; a NUL in it is refused", "[pack][bad-input]") {
  const std::filesystem::path asPath(kShippedPack);
  CHECK(isModelPackFile(asPath));
  CHECK(isModelPackFile(std::string_view(kShippedPack)));
  auto viaPath = loadModelPack(asPath);
  REQUIRE(viaPath.ok());
  CHECK(viaPath->sourcePath() == kShippedPack);
  CHECK(loadModelPack(std::string_view(kShippedPack)).ok());
  // The system would stop the name at the NUL: "<pack>\0x" must not open <pack>.
  const std::string withNul = kShippedPack + std::string(1, '\0') + "x";
  auto nul = loadModelPack(withNul);
  REQUIRE_FALSE(nul.ok());
  CHECK(nul.error().code == ErrorCode::kInvalidArgument);
  CHECK_THAT(nul.error().message, Contains("NUL character") && Contains("eemc-models.pack\\x00x"));
  CHECK_FALSE(isModelPackFile(withNul));
}

TEST_CASE("model pack: every damaged or inconsistent pack is an error naming the field or byte", "[pack][bad-input]") {
  const std::string good = packOfShipped();
  REQUIRE(readModelPack(bytesOf(good), "bad.pack").ok());  // control
  const Layout at = layoutOf(good);
  REQUIRE(u32At(good, at.forestNodeCount) == test::shippedModels()->classifier(0).nodeCount());  // the layout walk is right

  struct Case {
    const char* what;
    std::function<void(std::string&)> damage;
    bool reseal;
    ErrorCode code;
    std::string expect;
  };
  // The first node of classifier.pleasure is the root of its first tree (an inner node).
  const std::size_t node0 = at.forestNodes;
  const std::size_t node0Word = node0 + 4;
  const Case cases[] = {
      {"empty", [](std::string& p) { p.clear(); }, false, ErrorCode::kParseError, "too short"},
      {"not a pack", [](std::string& p) { p[0] = '{'; }, false, ErrorCode::kParseError, "no EEMCPACK magic"},
      {"newer version", [](std::string& p) { putU32(p, 8, kModelPackVersion + 1); }, false, ErrorCode::kUnsupported,
       "pack version " + std::to_string(kModelPackVersion + 1)},
      {"a version 2 pack (no neutral pace)", [](std::string& p) { putU32(p, 8, 2); }, false, ErrorCode::kUnsupported,
       "pack version 2 (this library reads 3; `eemc pack` writes it"},
      {"a version 1 pack (its forests record no role)", [](std::string& p) { putU32(p, 8, 1); }, false, ErrorCode::kUnsupported,
       "pack version 1 (this library reads 3; `eemc pack` writes it"},
      {"a forest made for another part", [&](std::string& p) { p[p.find("classifier.pleasure", at.forestNodes) + 11] = 'P'; }, true,
       ErrorCode::kValidationError, "classifier.pleasure: the forest was made for classifier.Pleasure, not classifier.pleasure"},
      {"a scale the JSON loader would have guarded", [&](std::string& p) { putF64(p, at.standardiser + 4 + 8 * 25, 1e-300); }, true,
       ErrorCode::kValidationError, "standardiser: standardiser: scale[0] must be finite, at most 1e6, and above the constant-feature guard"},
      {"a base score of 3e38", [&](std::string& p) { putF32(p, at.forest + 8, 3e38f); }, true, ErrorCode::kValidationError,
       "classifier.pleasure: the base score and the largest leaves add up to more than 1e30"},
      {"leaves of 3e36",
       [&](std::string& p) {
         const std::size_t nodes = u32At(p, at.forestNodeCount);
         for (std::size_t i = 0; i < nodes; ++i) putF32(p, at.forestNodes + 8 * nodes + 4 * i, 3e36f);
       },
       true, ErrorCode::kValidationError, "classifier.pleasure: the base score and the largest leaves add up to more than 1e30"},
      {"a base score of 5000", [&](std::string& p) { putF32(p, at.forest + 8, 5000.0f); }, true, ErrorCode::kValidationError,
       "classifier.pleasure: its base score and largest leaves add up to 5e+03, beyond the 1000"},
      {"truncated", [](std::string& p) { p.resize(p.size() / 2); }, false, ErrorCode::kParseError, "(truncated)"},
      {"a flipped bit", [](std::string& p) { p[p.size() / 3] = static_cast<char>(p[p.size() / 3] ^ 0x10); }, false, ErrorCode::kParseError,
       "checksum mismatch"},
      {"trailing bytes",
       [](std::string& p) {
         p += "xx";
         putU32(p, 16, u32At(p, 16) + 2);
       },
       true, ErrorCode::kParseError, "2 bytes after the last section"},
      {"a count past the end", [&](std::string& p) { putU32(p, at.forestTrees, 0x7fffffff); }, true, ErrorCode::kParseError,
       "classifier.pleasure: says 2147483647 entries"},
      {"a child outside its tree", [&](std::string& p) { putU32(p, node0Word, (u32At(p, node0Word) & 0x1fffu) | (400000u << 13)); }, true,
       ErrorCode::kValidationError, "classifier.pleasure: tree 0, node 0: children"},
      {"a feature outside the row", [&](std::string& p) { putU32(p, node0Word, (u32At(p, node0Word) & ~0xfffu) | 60u); }, true,
       ErrorCode::kValidationError, "feature 60 outside the 50 features"},
      {"a leaf threshold", [&](std::string& p) { putU32(p, node0Word, u32At(p, node0Word) & 0x1fffu); }, true, ErrorCode::kValidationError,
       "a leaf's threshold must be +inf"},
      {"a NaN split", [&](std::string& p) { putU32(p, node0, 0x7fc00000u); }, true, ErrorCode::kValidationError, "split threshold is not finite"},
      {"a wrong depth", [&](std::string& p) { putU32(p, at.forestTrees + 8, u32At(p, at.forestTrees + 8) + 1); }, true, ErrorCode::kValidationError,
       "tree 0 says depth"},
      {"a wrong maximum depth", [&](std::string& p) { putU32(p, at.forest + 4, 99); }, true, ErrorCode::kValidationError, "says maximum depth 99"},
      {"a forest of another width", [&](std::string& p) { putU32(p, at.forest, 3); }, true, ErrorCode::kValidationError, "outside the 3 features"},
      {"another label table", [&](std::string& p) { p[at.labels + 8] = 'N'; }, true, ErrorCode::kValidationError, "labels[0]"},
      {"another feature set", [](std::string& p) { p[32 + 4 + 4] = '9'; }, true, ErrorCode::kValidationError, "feature_set.version"},
      {"a zero scale", [&](std::string& p) { std::memset(p.data() + at.standardiser + 4 + 8 * 25, 0, 8); }, true, ErrorCode::kValidationError,
       "standardiser: means must be finite and scales finite and positive"},
      {"context windows", [&](std::string& p) { putU32(p, at.contextWindows, 601); }, true, ErrorCode::kValidationError,
       "classifier_context.windows"},
  };
  for (const Case& c : cases) {
    INFO(c.what);
    std::string pack = good;
    c.damage(pack);
    if (c.reseal) reseal(pack);
    const Error e = packError(pack);
    CHECK(e.code == c.code);
    CHECK_THAT(e.message, Contains("bad.pack: ") && Contains(c.expect));
  }
}

TEST_CASE("model pack: an empty bundle is not written", "[pack][bad-input]") {
  auto r = writeModelPack(ModelBundle{});
  REQUIRE_FALSE(r.ok());
  CHECK(r.error().code == ErrorCode::kInvalidArgument);
}

TEST_CASE("model pack: a file over the size limit, or whose header disagrees with its size, is refused before it is read", "[pack][bad-input]") {
  namespace fs = std::filesystem;
  const fs::path dir = fs::path(EEMC_TEST_TMP_DIR) / "pack_sizes";
  fs::remove_all(dir);
  fs::create_directories(dir);
  // A header that declares whatever payload the file has, then the file made 4 GiB (sparse).
  auto sparsePack = [&](const std::string& name, std::uint64_t declaredPayload, std::uintmax_t fileBytes) {
    std::string header = packOfShipped().substr(0, 32);
    for (int i = 0; i < 8; ++i) header[16 + static_cast<std::size_t>(i)] = static_cast<char>((declaredPayload >> (8 * i)) & 0xff);
    std::ofstream(dir / name, std::ios::binary) << header;
    fs::resize_file(dir / name, fileBytes);
    return dir / name;
  };
  const std::uintmax_t fourGiB = std::uintmax_t{4} << 30;
  auto huge = loadModelPack(sparsePack("huge.pack", fourGiB - 32, fourGiB));
  REQUIRE_FALSE(huge.ok());
  CHECK_THAT(huge.error().message, Contains("huge.pack: 4294967296 bytes, more than the limit of 64 MiB"));
  auto viaBundle = loadModelBundle(dir / "huge.pack");
  REQUIRE_FALSE(viaBundle.ok());
  CHECK_THAT(viaBundle.error().message, Contains("more than the limit of 64 MiB"));
  fs::remove(dir / "huge.pack");
  // Within the limit, the header is checked against the size before the payload is mapped.
  auto liar = loadModelPack(sparsePack("liar.pack", 100, std::uintmax_t{32} << 20));
  REQUIRE_FALSE(liar.ok());
  CHECK_THAT(liar.error().message, Contains("liar.pack: the header says 100 payload bytes, the file has 33554400"));
  // The caller may lower the limit; the shipped pack (about 2.6 MB) is refused under a smaller one.
  auto small = loadModelPack(kShippedPack, 1u << 20);
  REQUIRE_FALSE(small.ok());
  CHECK_THAT(small.error().message, Contains("more than the limit of 1 MiB"));
}

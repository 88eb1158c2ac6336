// Reading a JSON bundle (io/model_bundle_json.hpp): the synthetic bundle of tests/data/models/bundle (made
// by tools/fixtures/make_parity_fixtures.py with tools/train/eemc_export.py) loads from files, from memory
// and through an engine's reader, and bad manifests list every problem by file and field.
#include <catch2/catch.hpp>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <functional>
#include <map>
#include <string>
#include <vector>

#include <eemc/io/model_bundle_json.hpp>
#include <eemc/models/model_bundle.hpp>

#include "support/models_test_util.hpp"

using namespace eemc;
using eemc_test::modelData;
using Json = nlohmann::json;

namespace {
const std::string kManifest = modelData("bundle/eemc-models.json");

// A copy of the fixture manifest with model paths made absolute, written where tests may write.
Json absoluteManifest() {
  Json m = Json::parse(eemc_test::readFile(kManifest));
  const std::string dir = modelData("bundle/");
  for (auto& [k, v] : m["classifier"].items()) v = dir + v.get<std::string>();
  for (auto& v : m["generator"]["latent_forests"]) v = dir + v.get<std::string>();
  for (auto& v : m["generator"]["direct_forests"]) v = dir + v.get<std::string>();
  m["generator"]["decoder"] = dir + m["generator"]["decoder"].get<std::string>();
  return m;
}

// absoluteManifest()'s paths lie outside the written manifest's directory: opt in to them.
Result<ModelBundle> loadAbsolute(const std::string& manifest) {
  ModelBundleLoadOptions options;
  options.allowPathsOutsideBundle = true;
  return eemc::loadModelBundle(manifest, options);
}

std::string writeManifest(const Json& m, const std::string& name) {
  std::filesystem::create_directories(EEMC_TEST_TMP_DIR);
  const std::string path = std::string(EEMC_TEST_TMP_DIR) + "/" + name;
  std::ofstream(path) << m.dump(1);
  return path;
}
}  // namespace

TEST_CASE("bundle: the fixture loads with all its parts", "[bundle]") {
  auto b = eemc::loadModelBundle(kManifest);
  INFO((b.ok() ? std::string() : b.error().message));
  REQUIRE(b.ok());
  CHECK(b->standardiser().size() == kLmaFeatureCount);
  CHECK(b->standardiser().degenerateFeatures() == std::vector<std::size_t>{7});  // constant in the data
  CHECK(b->standardiser().scale()[7] == 1.0);
  for (std::size_t a = 0; a < 3; ++a) {
    CHECK(b->classifier(a).featureCount() == kLmaFeatureCount);
    CHECK(b->classifier(a).featureNames().size() == kLmaFeatureCount);
  }
  CHECK(b->latentForests().size() == 5);
  CHECK(b->decoder().inputSize() == 5);
  CHECK(b->decoder().outputSize() == 25);
  CHECK(b->hasDirectForests());
  CHECK(b->provenance().created == "2024-05-01");
  CHECK_THAT(b->provenance().data, Catch::Contains("synthetic"));
  bool found = false;
  for (const auto& [name, v] : b->provenance().metrics) found |= name == "classifier.mae.a" && v == 0.25;
  CHECK(found);
}

TEST_CASE("bundle: every problem is reported, by file and field", "[bundle][bad-input]") {
  Json m = absoluteManifest();
  REQUIRE(loadAbsolute(writeManifest(m, "bundle_ok.json")).ok());  // control: the rewrite is sound
  m["feature_set"]["version"] = "lma-v0";
  m["feature_set"]["names"][3] = "stride";
  m["labels"][4]["pad"][1] = 0.7;
  m["classifier"]["arousal"] = "/nonexistent/arousal.json";
  m["generator"]["latent_forests"].erase(4);
  m["generator"]["latent_size"] = 4;
  m["standardiser"]["std"][2] = -1.0;
  m["provenance"].erase("created");
  const std::string path = writeManifest(m, "bundle_bad.json");
  auto r = loadAbsolute(path);
  REQUIRE_FALSE(r.ok());
  const std::string& msg = r.error().message;
  using Catch::Contains;
  CHECK_THAT(msg, Contains("7 problems"));
  CHECK_THAT(msg, Contains(path + ": feature_set.version: models were trained on feature set 'lma-v0', this library computes 'lma-v1'"));
  CHECK_THAT(msg, Contains("feature_set.names[3]: 'stride', expected 'max_stride_length'"));
  CHECK_THAT(msg, Contains("labels[4].pad: arousal 0.7 differs from angry's 0.8"));
  CHECK_THAT(msg, Contains("classifier.arousal: /nonexistent/arousal.json: cannot open"));
  CHECK_THAT(msg, Contains("generator.decoder: ") && Contains("maps 5 -> 25, expected 4 -> 25"));
  CHECK_THAT(msg, Contains("standardiser: standardiser: std[2] must be finite and >= 0"));
  CHECK_THAT(msg, Contains("provenance.created: missing"));
}

TEST_CASE("bundle: shape and name checks on the models themselves", "[bundle][bad-input]") {
  Json m = absoluteManifest();
  m["classifier"]["pleasure"] = m["generator"]["latent_forests"][0];   // a 3-input forest as a classifier
  m["generator"]["latent_forests"][1] = m["classifier"]["dominance"];  // a 25-input forest as a latent one
  m["generator"]["direct_forests"].erase(0);
  auto r = loadAbsolute(writeManifest(m, "bundle_shapes.json"));
  REQUIRE_FALSE(r.ok());
  CHECK_THAT(r.error().message, Catch::Contains("classifier.pleasure: ") && Catch::Contains("has 3 input features, expected 25"));
  CHECK_THAT(r.error().message, Catch::Contains("generator.latent_forests[1]: ") && Catch::Contains("has 25 input features, expected 3"));
  CHECK_THAT(r.error().message, Catch::Contains("generator.direct_forests: 24 forests, expected one per feature (25)"));

  Json w = absoluteManifest();
  w["format"] = "something-else";
  auto f = loadAbsolute(writeManifest(w, "bundle_format.json"));
  REQUIRE_FALSE(f.ok());
  CHECK_THAT(f.error().message, Catch::Contains("format: expected \"eemc-models\""));
  auto missing = eemc::loadModelBundle(std::string(EEMC_TEST_TMP_DIR) + "/no-such-manifest.json");
  REQUIRE_FALSE(missing.ok());
  CHECK(missing.error().code == ErrorCode::kIoError);
}

TEST_CASE("bundle: loads from memory and through an engine's own reader, the same as from files", "[bundle]") {
  namespace fs = std::filesystem;
  const fs::path dir = fs::path(kManifest).parent_path();
  std::map<std::string, std::string> owned;
  for (const auto& e : fs::recursive_directory_iterator(dir))
    if (e.is_regular_file() && e.path().extension() == ".json")
      owned[fs::relative(e.path(), dir).generic_string()] = eemc_test::readFile(e.path().string());
  std::map<std::string, std::string_view, std::less<>> files(owned.begin(), owned.end());
  auto fromFiles = eemc::loadModelBundle(kManifest);
  auto fromMemory = eemc::loadModelBundleFromMemory(files);
  INFO((fromMemory.ok() ? std::string() : fromMemory.error().message));
  REQUIRE(fromFiles.ok());
  REQUIRE(fromMemory.ok());
  LmaFeatureVector raw;
  for (std::size_t i = 0; i < kLmaFeatureCount; ++i) raw[i] = 0.1f * static_cast<float>(i);
  const Pad a = fromFiles->classify(raw), b = fromMemory->classify(raw);
  CHECK(a.p == b.p);
  CHECK(a.a == b.a);
  CHECK(a.d == b.d);
  auto wsA = fromFiles->makeGeneratorWorkspace(), wsB = fromMemory->makeGeneratorWorkspace();
  LmaFeatureVector ga, gb;
  REQUIRE(fromFiles->generate(Pad{-0.6f, -0.4f, -0.3f}, ga, wsA).ok());
  REQUIRE(fromMemory->generate(Pad{-0.6f, -0.4f, -0.3f}, gb, wsB).ok());
  CHECK(ga == gb);

  // A file the manifest names but the caller did not pass: the error names the field and the file.
  files.erase("generator/decoder.json");
  auto missing = eemc::loadModelBundleFromMemory(files);
  REQUIRE_FALSE(missing.ok());
  CHECK_THAT(missing.error().message, Catch::Contains("generator.decoder: generator/decoder.json: not among the bundle's in-memory files"));

  // An engine's reader sees every file once, the manifest first.
  std::vector<std::string> asked;
  ModelBundleLoadOptions options;
  options.reader = [&](const fs::path& path) -> Result<std::string> {
    asked.push_back(path.filename().string());
    return eemc_test::readFile(path.string());
  };
  REQUIRE(eemc::loadModelBundle(kManifest, options).ok());
  REQUIRE_FALSE(asked.empty());
  CHECK(asked.front() == "eemc-models.json");
  CHECK(asked.size() == owned.size());  // every .json beside the manifest is a file it names
}

TEST_CASE("bundle: files outside the bundle's directory need the caller's consent", "[bundle][bad-input]") {
  const std::string absolute = writeManifest(absoluteManifest(), "bundle_absolute.json");
  auto refused = eemc::loadModelBundle(absolute);
  REQUIRE_FALSE(refused.ok());
  CHECK_THAT(refused.error().message, Catch::Contains("classifier.pleasure"));
  CHECK_THAT(refused.error().message, Catch::Contains("lies outside the bundle's directory"));
  CHECK(loadAbsolute(absolute).ok());

  // A relative path that climbs out with ".." is refused the same way.
  const std::filesystem::path dir = std::filesystem::path(EEMC_TEST_TMP_DIR) / "bundle_climb" / "inner";
  std::filesystem::create_directories(dir);
  Json m = Json::parse(eemc_test::readFile(kManifest));
  m["generator"]["decoder"] = "../../../" + m["generator"]["decoder"].get<std::string>();
  std::ofstream(dir / "eemc-models.json") << m.dump(1);
  auto climb = eemc::loadModelBundle(dir / "eemc-models.json");
  REQUIRE_FALSE(climb.ok());
  CHECK_THAT(climb.error().message, Catch::Contains("generator.decoder"));
  CHECK_THAT(climb.error().message, Catch::Contains("lies outside the bundle's directory"));
}

TEST_CASE("bundle: a bundle without a generator classifies but refuses to generate", "[bundle]") {
  Json m = absoluteManifest();
  m.erase("generator");
  auto b = loadAbsolute(writeManifest(m, "bundle_nogen.json"));
  REQUIRE(b.ok());
  CHECK_FALSE(b->hasGenerator());
  LmaFeatureVector out{};
  auto ws = b->makeGeneratorWorkspace();
  auto s = b->generate(Pad{0, 0, 0}, out, ws);
  REQUIRE_FALSE(s.ok());
  CHECK(s.error().code == ErrorCode::kUnsupported);
  CHECK(b->generateDirect(Pad{0, 0, 0}, out).error().code == ErrorCode::kUnsupported);
}

TEST_CASE("feature standardiser: guard, round trip, errors", "[bundle]") {
  auto s = FeatureStandardiser::create({1.0, 1000.0, 5.0, -2.0}, {2.0, 1e-7, 0.0, 0.5});
  REQUIRE(s.ok());
  CHECK(s->degenerateFeatures() == std::vector<std::size_t>{1, 2});  // noise-level and zero std
  const std::vector<float> raw = {3.0f, 1000.5f, 5.0f, -1.0f};
  std::vector<float> z(4);
  s->standardise(raw, z);
  CHECK(z == std::vector<float>{1.0f, 0.5f, 0.0f, 2.0f});
  std::vector<double> zd(z.begin(), z.end()), back(4);
  s->destandardise(zd, back);
  for (int i = 0; i < 4; ++i) CHECK(back[i] == Approx(raw[i]));
  CHECK_FALSE(FeatureStandardiser::create({1.0}, {-1.0}).ok());
  CHECK_FALSE(FeatureStandardiser::create({1.0, 2.0}, {1.0}).ok());
  CHECK_THAT(FeatureStandardiser::create({std::nan("")}, {1.0}).error().message, Catch::Contains("mean[0] is not finite"));
}

namespace {
namespace fs = std::filesystem;
// A writable copy of the fixture bundle under the test directory.
fs::path fixtureCopy(const std::string& name) {
  const fs::path dir = fs::path(EEMC_TEST_TMP_DIR) / name;
  fs::remove_all(dir);
  fs::copy(fs::path(kManifest).parent_path(), dir, fs::copy_options::recursive);
  return dir;
}
Json readJson(const fs::path& p) { return Json::parse(eemc_test::readFile(p.string())); }
void writeJson(const fs::path& p, const Json& j) { std::ofstream(p) << j.dump(); }
}  // namespace

TEST_CASE("bundle: a symbolic link that leads out of the bundle is refused, one that stays inside is followed", "[bundle][bad-input][security]") {
  const fs::path dir = fixtureCopy("bundle_links");
  // Outside the bundle: a copy of a valid decoder, so that reading it would succeed.
  const fs::path outside = fs::path(EEMC_TEST_TMP_DIR) / "bundle_links_outside";
  fs::remove_all(outside);
  fs::create_directories(outside);
  fs::copy_file(dir / "generator/decoder.json", outside / "decoder.json");
  const Json manifest = readJson(dir / "eemc-models.json");
  REQUIRE(eemc::loadModelBundle(dir / "eemc-models.json").ok());  // control
  SECTION("a link to the root, and a manifest path through it") {
    fs::create_directory_symlink("/", dir / "root");
    Json m = manifest;
    m["generator"]["decoder"] = "root" + (outside / "decoder.json").string();
    writeJson(dir / "eemc-models.json", m);
    auto r = eemc::loadModelBundle(dir / "eemc-models.json");
    REQUIRE_FALSE(r.ok());
    CHECK_THAT(r.error().message,
               Catch::Contains("generator.decoder: 'root/") && Catch::Contains("leads outside the bundle's directory through a symbolic link"));
    ModelBundleLoadOptions consent;
    consent.allowPathsOutsideBundle = true;
    CHECK(eemc::loadModelBundle(dir / "eemc-models.json", consent).ok());
  }
  SECTION("a model file that is a link to a file outside") {
    fs::remove(dir / "generator/decoder.json");
    fs::create_symlink(outside / "decoder.json", dir / "generator/decoder.json");
    auto r = eemc::loadModelBundle(dir / "eemc-models.json");
    REQUIRE_FALSE(r.ok());
    CHECK_THAT(r.error().message, Catch::Contains("generator.decoder: 'generator/decoder.json' leads outside the bundle's directory"));
  }
  SECTION("a link to /etc/passwd is refused before it is read: nothing of it is quoted") {
    fs::remove(dir / "generator/latent_0.json");
    fs::create_symlink("/etc/passwd", dir / "generator/latent_0.json");
    auto r = eemc::loadModelBundle(dir / "eemc-models.json");
    REQUIRE_FALSE(r.ok());
    CHECK_THAT(r.error().message, Catch::Contains("generator.latent_forests[0]: 'generator/latent_0.json' leads outside"));
    CHECK_THAT(r.error().message, !Catch::Contains("last read"));
  }
  SECTION("links that stay inside the bundle are followed") {
    fs::rename(dir / "generator/decoder.json", dir / "decoder-v2.json");
    fs::create_symlink("../decoder-v2.json", dir / "generator/decoder.json");
    fs::create_directory_symlink("generator", dir / "gen");
    Json m = manifest;
    m["generator"]["latent_forests"][0] = "gen/latent_0.json";
    writeJson(dir / "eemc-models.json", m);
    auto r = eemc::loadModelBundle(dir / "eemc-models.json");
    INFO((r.ok() ? std::string() : r.error().message));
    CHECK(r.ok());
  }
}

TEST_CASE("bundle: a file that does not parse is quoted in a short, escaped excerpt only", "[bundle][bad-input][security]") {
  const fs::path dir = fixtureCopy("bundle_excerpt");
  const std::string secret(3000, 'S');
  for (const std::string& text : {"root:x:0:0:root:/root:/bin/bash\n" + secret, "\"" + secret + "\x1b[31m" + secret, "{\"a\": " + secret}) {
    std::ofstream(dir / "generator/decoder.json", std::ios::binary | std::ios::trunc) << text;
    auto r = eemc::loadModelBundle(dir / "eemc-models.json");
    REQUIRE_FALSE(r.ok());
    const std::string& msg = r.error().message;
    INFO(msg);
    CHECK_THAT(msg, Catch::Contains("generator.decoder"));
    CHECK(msg.find(std::string(13, 'S')) == std::string::npos);
    CHECK(msg.find("root:x:0:0") == std::string::npos);
    CHECK(msg.find('\x1b') == std::string::npos);
    CHECK(msg.size() < 600);
  }
}

TEST_CASE("bundle: a model file over the size limit is refused from its size, before it is read", "[bundle][bad-input]") {
  const fs::path dir = fixtureCopy("bundle_huge");
  { std::ofstream(dir / "generator/decoder.json", std::ios::trunc) << "{"; }
  fs::resize_file(dir / "generator/decoder.json", std::uintmax_t{1} << 30);  // 1 GiB, sparse
  auto r = eemc::loadModelBundle(dir / "eemc-models.json");
  fs::remove(dir / "generator/decoder.json");
  REQUIRE_FALSE(r.ok());
  CHECK_THAT(r.error().message, Catch::Contains("generator.decoder: ") && Catch::Contains("1073741824 bytes, more than the limit of 64 MiB"));
  // The limit is the caller's to set; the manifest is a file like the others.
  ModelBundleLoadOptions tight;
  tight.maxFileBytes = 100;
  auto m = eemc::loadModelBundle(dir / "eemc-models.json", tight);
  REQUIRE_FALSE(m.ok());
  CHECK_THAT(m.error().message, Catch::Contains("eemc-models.json: ") && Catch::Contains("more than the limit of 100 bytes"));
  // Not a regular file: refused, never read (a FIFO would block, /dev/zero would never end).
  Json manifest = readJson(dir / "eemc-models.json");
  manifest["generator"]["decoder"] = "/dev/zero";
  writeJson(dir / "eemc-models.json", manifest);
  ModelBundleLoadOptions consent;
  consent.allowPathsOutsideBundle = true;
  auto z = eemc::loadModelBundle(dir / "eemc-models.json", consent);
  REQUIRE_FALSE(z.ok());
  CHECK_THAT(z.error().message, Catch::Contains("/dev/zero: not a regular file"));
}

TEST_CASE("bundle: each forest records the part it plays, and a manifest that swaps or reuses them is refused", "[bundle][bad-input]") {
  Json m = absoluteManifest();
  REQUIRE(loadAbsolute(writeManifest(m, "bundle_roles_ok.json")).ok());
  SECTION("swapped classifier axes") {
    std::swap(m["classifier"]["pleasure"], m["classifier"]["arousal"]);
    auto r = loadAbsolute(writeManifest(m, "bundle_roles_swapped.json"));
    REQUIRE_FALSE(r.ok());
    CHECK_THAT(r.error().message,
               Catch::Contains("classifier.pleasure: ") && Catch::Contains("made for classifier.arousal, not classifier.pleasure"));
    CHECK_THAT(r.error().message, Catch::Contains("made for classifier.pleasure, not classifier.arousal"));
  }
  SECTION("one forest for all 25 generator outputs") {
    for (auto& f : m["generator"]["direct_forests"]) f = m["generator"]["direct_forests"][0];
    auto r = loadAbsolute(writeManifest(m, "bundle_roles_reused.json"));
    REQUIRE_FALSE(r.ok());
    CHECK_THAT(r.error().message, Catch::Contains("24 problems") && Catch::Contains("generator.direct_forests[24]: ") &&
                                      Catch::Contains("made for generator.direct_forests[0], not generator.direct_forests[24]"));
  }
  SECTION("a forest file without a role") {
    const fs::path dir = fixtureCopy("bundle_no_role");
    Json forest = readJson(dir / "generator/latent_2.json");
    forest["learner"]["attributes"].erase("eemc_role");
    writeJson(dir / "generator/latent_2.json", forest);
    auto r = eemc::loadModelBundle(dir / "eemc-models.json");
    REQUIRE_FALSE(r.ok());
    CHECK_THAT(r.error().message, Catch::Contains("generator.latent_forests[2]: ") && Catch::Contains("records no role") &&
                                      Catch::Contains("must be \"generator.latent_forests[2]\""));
  }
}

TEST_CASE("bundle: model values are bounded at load, so no reading can overflow", "[bundle][bad-input]") {
  const fs::path dir = fixtureCopy("bundle_values");
  const Json original = readJson(dir / "classifier/pleasure.json");
  auto withForest = [&](const std::function<void(Json&)>& change) {
    Json forest = original;
    change(forest);
    writeJson(dir / "classifier/pleasure.json", forest);
    return eemc::loadModelBundle(dir / "eemc-models.json");
  };
  auto leaves = [](Json& forest, double value) {
    for (auto& tree : forest["learner"]["gradient_booster"]["model"]["trees"])
      for (std::size_t i = 0; i < tree["left_children"].size(); ++i)
        if (tree["left_children"][i] == -1) tree["split_conditions"][i] = value;
  };
  REQUIRE(withForest([](Json&) {}).ok());
  // Leaves of 3e36 each: their sum overflows float.
  auto huge = withForest([&](Json& f) { leaves(f, 3e36); });
  REQUIRE_FALSE(huge.ok());
  CHECK_THAT(huge.error().message, Catch::Contains("classifier.pleasure: ") && Catch::Contains("a prediction could overflow"));
  // A base score of 3e38: finite, and nothing a PAD axis can be.
  auto base = withForest([](Json& f) { f["learner"]["learner_model_param"]["base_score"] = "3E38"; });
  REQUIRE_FALSE(base.ok());
  CHECK_THAT(base.error().message, Catch::Contains("a prediction could overflow"));
  // Finite and far from overflow, yet far beyond what any output of a bundle means.
  auto wide = withForest([&](Json& f) { leaves(f, 500.0); });
  REQUIRE_FALSE(wide.ok());
  CHECK_THAT(wide.error().message, Catch::Contains("classifier.pleasure: ") && Catch::Contains("beyond the 1000"));
  writeJson(dir / "classifier/pleasure.json", original);
  // The standardiser's statistics are bounded too: a huge scale would send generated features to inf.
  Json manifest = readJson(dir / "eemc-models.json");
  manifest["standardiser"]["std"][3] = 1e300;
  writeJson(dir / "eemc-models.json", manifest);
  auto sd = eemc::loadModelBundle(dir / "eemc-models.json");
  REQUIRE_FALSE(sd.ok());
  CHECK_THAT(sd.error().message, Catch::Contains("std[3] must lie within 1e6"));
}

TEST_CASE("bundle: an empty manifest, or a truncated pack, says what it is", "[bundle][bad-input]") {
  const fs::path dir = fs::path(EEMC_TEST_TMP_DIR) / "bundle_short";
  fs::remove_all(dir);
  fs::create_directories(dir);
  std::ofstream(dir / "eemc-models.json").close();
  auto empty = eemc::loadModelBundle(dir / "eemc-models.json");
  REQUIRE_FALSE(empty.ok());
  CHECK_THAT(empty.error().message, Catch::EndsWith("eemc-models.json: the file is empty (neither a manifest nor a model pack)"));
  std::ofstream(dir / "empty.pack").close();
  auto emptyPack = eemc::loadModelBundle(dir / "empty.pack");
  REQUIRE_FALSE(emptyPack.ok());
  CHECK_THAT(emptyPack.error().message, Catch::EndsWith("empty.pack: too short for a model pack (0 bytes, empty)"));
  std::ofstream(dir / "models.bin") << "EEMCPAC";
  auto seven = eemc::loadModelBundle(dir / "models.bin");
  REQUIRE_FALSE(seven.ok());
  CHECK(seven.error().code == ErrorCode::kParseError);
  CHECK_THAT(seven.error().message, Catch::EndsWith("models.bin: too short for a model pack (7 bytes, the start of one)"));
}

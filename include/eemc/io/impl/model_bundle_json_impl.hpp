#pragma once
// Bodies of the JSON bundle reader (included by io/model_bundle_json.hpp).
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <optional>
#include <string>
#include <vector>

#include <eemc/io/expression_layer_json.hpp>
#include <eemc/io/gradient_boosted_forest_json.hpp>
#include <eemc/io/impl/json_reader.hpp>
#include <eemc/io/impl/model_pack_codec.hpp>
#include <eemc/io/mlp_json.hpp>
#include <eemc/io/model_pack.hpp>
#include <eemc/models/model_bundle.hpp>

namespace eemc {

struct BundleLoader {
  using Json = detail::Json;

  // The bundle's directory, whether its files may live outside it, and how they are read.
  struct BundleDir {
    std::filesystem::path dir;
    bool allowOutside = false;
    const ModelFileReader* reader = nullptr;
    std::uintmax_t maxFileBytes = kMaxModelFileBytes;
    std::filesystem::path realDir;  // the directory with every link resolved (file system only)

    bool ownReader() const { return reader && *reader; }
    Result<std::string> read(const std::filesystem::path& path) const {
      return ownReader() ? (*reader)(path) : detail::readTextFile(path, maxFileBytes);
    }
  };

  // Whether `path` (links resolved) lies strictly inside `dir` (links resolved).
  static bool isInside(const std::filesystem::path& path, const std::filesystem::path& dir) {
    const auto [d, p] = std::mismatch(dir.begin(), dir.end(), path.begin(), path.end());
    return d == dir.end() && p != path.end();
  }

  // A file named by the manifest. Unless the caller opted in, it must lie inside the bundle's directory:
  // relative with no ".." step, and, on the file system, still inside once every symbolic link on the
  // way is resolved (mod archives carry links). A manifest from elsewhere cannot make the loader read
  // any file it likes.
  static std::optional<std::filesystem::path> resolve(const BundleDir& base, const std::string& rel, const std::string& path,
                                                      detail::LoadIssues& issues) {
    const std::filesystem::path p(rel);
    const auto outside = [&](const std::string& why) {
      issues.add(path, "'" + detail::excerpt(rel, 80) + "' " + why + " (ModelBundleLoadOptions::allowPathsOutsideBundle)",
                 ErrorCode::kValidationError);
      return std::nullopt;
    };
    if (!base.allowOutside) {
      bool climbs = p.is_absolute() || p.has_root_name() || p.has_root_directory();
      for (const auto& part : p) climbs = climbs || part == "..";
      if (climbs) return outside("lies outside the bundle's directory");
    }
    const std::filesystem::path full = p.is_absolute() ? p : base.dir / p;
    if (base.allowOutside || base.ownReader()) return full;
    std::error_code ec;
    const std::filesystem::path real = std::filesystem::canonical(full, ec);
    if (ec) return full;  // missing or unreadable: reading it says so
    if (!isInside(real, base.realDir)) return outside("leads outside the bundle's directory through a symbolic link");
    return real;  // the checked path is the one read
  }

  // A model file the manifest names at `field`: resolved, read and parsed, or nullopt with the reason
  // reported under the field.
  template <class Model>
  static std::optional<Model> loadNamed(const BundleDir& base, const std::string& rel, const std::string& field, detail::LoadIssues& issues,
                                        Result<Model> (*parse)(std::string_view, std::string_view)) {
    const auto file = resolve(base, rel, field, issues);
    if (!file) return std::nullopt;
    auto text = base.read(*file);
    auto model = text ? parse(*text, file->string()) : Result<Model>(text.error());
    if (!model) {
      issues.add(field, model.error().message, model.error().code);
      return std::nullopt;
    }
    return std::move(model).value();
  }

  // Loads a forest named by a string field; checks its input width (and names, when it has any).
  static bool forest(const Json& parent, const std::string& path, const std::string& key, const BundleDir& base, std::size_t inputs, bool lmaNames,
                     GradientBoostedForest& out, detail::LoadIssues& issues) {
    const Json* v = detail::member(parent, path, key, issues);
    return v && forestAt(*v, detail::joinPath(path, key), base, inputs, lmaNames, out, issues);
  }

  static bool forestAt(const Json& v, const std::string& path, const BundleDir& base, std::size_t inputs, bool lmaNames, GradientBoostedForest& out,
                       detail::LoadIssues& issues) {
    std::string rel;
    if (!detail::asString(v, path, rel, issues)) return false;
    auto f = loadNamed<GradientBoostedForest>(base, rel, path, issues, parseGradientBoostedForest);
    if (!f) return false;
    bool ok = true;
    if (f->featureCount() != inputs) {
      issues.add(path, rel + " has " + std::to_string(f->featureCount()) + " input features, expected " + std::to_string(inputs));
      ok = false;
    }
    if (const std::string problem = ModelBundle::forestProblem(*f, path); !problem.empty()) {
      issues.add(path, detail::excerpt(rel, 80) + ": " + problem);
      ok = false;
    }
    if (lmaNames && !f->featureNames().empty()) {
      // Inputs past the 25 features are their context means ("context_mean_" + name).
      for (std::size_t i = 0; i < f->featureNames().size() && i < inputs; ++i) {
        const std::string expected =
            (i < kLmaFeatureCount ? std::string() : std::string(kContextFeaturePrefix)) + std::string(kLmaFeatureNames[i % kLmaFeatureCount]);
        if (f->featureNames()[i] != expected) {
          issues.add(path, rel + ": feature " + std::to_string(i) + " is named '" + detail::excerpt(f->featureNames()[i]) + "', " +
                               std::string(kLmaFeatureSetVersion) + " calls it '" + expected + "'");
          ok = false;
          break;
        }
      }
    }
    if (ok) out = std::move(*f);
    return ok;
  }

  static void featureSet(const Json& root, detail::LoadIssues& issues) {
    const Json* fs = detail::member(root, "", "feature_set", issues);
    if (!fs) return;
    std::string version;
    if (const Json* v = detail::member(*fs, "feature_set", "version", issues);
        v && detail::asString(*v, "feature_set.version", version, issues) && version != kLmaFeatureSetVersion) {
      issues.add("feature_set.version", "models were trained on feature set '" + detail::excerpt(version) + "', this library computes '" +
                                            std::string(kLmaFeatureSetVersion) + "'");
    }
    const Json* names = detail::member(*fs, "feature_set", "names", issues);
    if (!names || !detail::asArray(*names, "feature_set.names", issues)) return;
    if (names->size() != kLmaFeatureCount) {
      issues.add("feature_set.names", std::to_string(names->size()) + " names, expected " + std::to_string(kLmaFeatureCount));
      return;
    }
    for (std::size_t i = 0; i < kLmaFeatureCount; ++i) {
      std::string name;
      const std::string p = detail::indexPath("feature_set.names", i);
      if (detail::asString((*names)[i], p, name, issues) && name != kLmaFeatureNames[i]) {
        issues.add(p, "'" + detail::excerpt(name) + "', expected '" + std::string(kLmaFeatureNames[i]) + "'");
      }
    }
  }

  static void labels(const Json& root, detail::LoadIssues& issues) {
    const Json* labels = detail::member(root, "", "labels", issues);
    if (!labels || !detail::asArray(*labels, "labels", issues)) return;
    if (labels->size() != kEmotionLabels.size()) {
      issues.add("labels", std::to_string(labels->size()) + " labels, this library has " + std::to_string(kEmotionLabels.size()));
      return;
    }
    for (std::size_t i = 0; i < kEmotionLabels.size(); ++i) {
      const std::string p = detail::indexPath("labels", i);
      const EmotionLabel& want = kEmotionLabels[i];
      const Json& l = (*labels)[i];
      std::string key, display;
      const Json* k = detail::member(l, p, "key", issues);
      const Json* d = detail::member(l, p, "display", issues);
      const Json* pad = detail::member(l, p, "pad", issues);
      if (k && detail::asString(*k, p + ".key", key, issues) && key != want.key) {
        issues.add(p + ".key", "'" + detail::excerpt(key) + "', expected '" + std::string(want.key) + "'");
      }
      if (d && detail::asString(*d, p + ".display", display, issues) && display != want.display) {
        issues.add(p + ".display", "'" + detail::excerpt(display) + "', expected '" + std::string(want.display) + "'");
      }
      std::vector<double> v;
      if (pad && detail::asDoubleArray(*pad, p + ".pad", v, issues)) {
        if (v.size() != 3) {
          issues.add(p + ".pad", "needs 3 values (P, A, D), got " + std::to_string(v.size()));
        } else {
          for (std::size_t a = 0; a < 3; ++a) {
            if (std::fabs(v[a] - double(want.pad[a])) > 1e-6) {
              issues.add(p + ".pad", std::string(kPadAxisNames[a]) + " " + detail::formatNumber(v[a]) + " differs from " + std::string(want.key) +
                                         "'s " + detail::formatNumber(want.pad[a], 6));
            }
          }
        }
      }
    }
  }

  static void flattenMetrics(const Json& j, const std::string& path, const std::string& name, BundleProvenance& out, detail::LoadIssues& issues,
                             int depth = 0) {
    if (j.is_object() && depth < 8) {
      for (auto it = j.begin(); it != j.end(); ++it) {
        flattenMetrics(it.value(), detail::joinPath(path, it.key()), name.empty() ? it.key() : name + "." + it.key(), out, issues, depth + 1);
      }
    } else if (j.is_number()) {
      out.metrics.emplace_back(name, j.get<double>());
    } else {
      issues.add(path, std::string("metrics are numbers (or objects of them), got ") + detail::jsonTypeName(j));
    }
  }

  static void provenance(const Json& root, BundleProvenance& out, detail::LoadIssues& issues) {
    const Json* p = detail::member(root, "", "provenance", issues);
    if (!p) return;
    if (const Json* d = detail::member(*p, "provenance", "data", issues)) detail::asString(*d, "provenance.data", out.data, issues);
    if (const Json* c = detail::member(*p, "provenance", "created", issues)) {
      detail::asString(*c, "provenance.created", out.created, issues);
    }
    if (const Json* n = detail::member(*p, "provenance", "notes", issues, false)) {
      detail::asString(*n, "provenance.notes", out.notes, issues);
    }
    if (const Json* m = detail::member(*p, "provenance", "metrics", issues, false)) {
      if (!m->is_object()) {
        issues.add("provenance.metrics", std::string("expected an object, got ") + detail::jsonTypeName(*m));
      } else {
        flattenMetrics(*m, "provenance.metrics", "", out, issues);
      }
    }
  }

  // The manifest's text, read and parsed; on the file system also the bundle's real directory, which
  // resolve() compares every file with.
  static Result<Json> openManifest(const std::filesystem::path& manifestPath, BundleDir& base) {
    auto text = base.read(manifestPath);
    if (!text) return text.error();
    if (text->empty()) return makeError(ErrorCode::kParseError, manifestPath.string() + ": the file is empty (neither a manifest nor a model pack)");
    if (!base.ownReader() && !base.allowOutside) {
      std::error_code ec;
      base.realDir = std::filesystem::canonical(base.dir.empty() ? std::filesystem::path(".") : base.dir, ec);
      if (ec) return makeError(ErrorCode::kIoError, manifestPath.string() + ": cannot resolve the bundle's directory: " + ec.message());
    }
    return detail::parseJson(*text, manifestPath.string(), detail::JsonNumbers::kFloat64);
  }

  // "format" and "format_version". False when the file is no manifest at all (or says nothing of its
  // format): listing more would be noise.
  static bool formatHeader(const Json& root, detail::LoadIssues& issues) {
    std::string format;
    if (const Json* f = detail::member(root, "", "format", issues); f && detail::asString(*f, "format", format, issues) && format != "eemc-models") {
      issues.add("format", "expected \"eemc-models\", got \"" + detail::excerpt(format) + "\"", ErrorCode::kUnsupported);
      return false;
    }
    if (!issues.ok()) return false;
    std::int64_t version = 0;
    if (const Json* v = detail::member(root, "", "format_version", issues);
        v && detail::asInt(*v, "format_version", version, issues) && version != ModelBundle::kFormatVersion) {
      issues.add("format_version", "unsupported version " + std::to_string(version) + " (this library reads 1)", ErrorCode::kUnsupported);
    }
    return true;
  }

  static void standardiser(const Json& root, ModelBundle& b, detail::LoadIssues& issues) {
    const Json* s = detail::member(root, "", "standardiser", issues);
    if (!s) return;
    std::vector<double> mean, sd;
    const Json* m = detail::member(*s, "standardiser", "mean", issues);
    const Json* d = detail::member(*s, "standardiser", "std", issues);
    bool ok = m && d && detail::asDoubleArray(*m, "standardiser.mean", mean, issues) && detail::asDoubleArray(*d, "standardiser.std", sd, issues);
    if (ok && (mean.size() != kLmaFeatureCount || sd.size() != kLmaFeatureCount)) {
      issues.add("standardiser", "mean has " + std::to_string(mean.size()) + " and std " + std::to_string(sd.size()) + " entries, expected " +
                                     std::to_string(kLmaFeatureCount));
      ok = false;
    }
    if (!ok) return;
    auto st = FeatureStandardiser::create(std::move(mean), std::move(sd));
    if (st)
      b.standardiser_ = std::move(st).value();
    else
      issues.add("standardiser", st.error().message);
  }

  // The three axis forests, and (optional) the classifier's context: the mean features of the last
  // `windows` keyframes, which the forests then also see.
  static void classifier(const Json& root, const BundleDir& base, ModelBundle& b, detail::LoadIssues& issues) {
    if (const Json* cc = detail::member(root, "", "classifier_context", issues, false)) {
      std::int64_t windows = 0;
      if (const Json* w = detail::member(*cc, "classifier_context", "windows", issues);
          w && detail::asInt(*w, "classifier_context.windows", windows, issues)) {
        if (windows < 1 || windows > 600)
          issues.add("classifier_context.windows", "must be in [1, 600], got " + std::to_string(windows));
        else
          b.contextWindows_ = static_cast<int>(windows);
      }
    }
    if (const Json* c = detail::member(root, "", "classifier", issues)) {
      const char* axes[3] = {"pleasure", "arousal", "dominance"};
      const std::size_t inputs = b.contextWindows_ > 0 ? 2 * kLmaFeatureCount : kLmaFeatureCount;
      for (std::size_t a = 0; a < 3; ++a) forest(*c, "classifier", axes[a], base, inputs, true, b.classifier_[a], issues);
    }
  }

  // A list of forests from PAD (the generator's), `count` of them or an issue saying how many there are.
  static void padForests(const Json& list, const std::string& path, std::size_t count, const std::string& countIssue, const BundleDir& base,
                         std::vector<GradientBoostedForest>& out, detail::LoadIssues& issues) {
    if (list.size() != count) {
      issues.add(path, countIssue);
      return;
    }
    out.resize(count);
    for (std::size_t k = 0; k < count; ++k) forestAt(list[k], detail::indexPath(path, k), base, kPadAxes, false, out[k], issues);
  }

  // The decoder from the latent code to the standardised features.
  static void decoder(const Json& g, std::int64_t latentSize, const BundleDir& base, ModelBundle& b, detail::LoadIssues& issues) {
    std::string rel;
    const Json* d = detail::member(g, "generator", "decoder", issues);
    if (!d || !detail::asString(*d, "generator.decoder", rel, issues)) return;
    auto mlp = loadNamed<Mlp>(base, rel, "generator.decoder", issues, parseMlp);
    if (!mlp) return;  // loadNamed said why
    if (latentSize > 0 && (mlp->inputSize() != static_cast<std::size_t>(latentSize) || mlp->outputSize() != kLmaFeatureCount)) {
      issues.add("generator.decoder", rel + " maps " + std::to_string(mlp->inputSize()) + " -> " + std::to_string(mlp->outputSize()) + ", expected " +
                                          std::to_string(latentSize) + " -> " + std::to_string(kLmaFeatureCount));
      return;
    }
    b.decoder_ = std::move(*mlp);
  }

  // Optional: PAD -> latent forests and their decoder, and the direct PAD -> feature forests.
  static void generator(const Json& root, const BundleDir& base, ModelBundle& b, detail::LoadIssues& issues) {
    const Json* g = detail::member(root, "", "generator", issues, false);
    if (!g) return;
    std::int64_t latentSize = 0;
    const Json* ls = detail::member(*g, "generator", "latent_size", issues);
    if (ls && detail::asInt(*ls, "generator.latent_size", latentSize, issues) && (latentSize < 1 || latentSize > 1024)) {
      issues.add("generator.latent_size", "must be in [1, 1024], got " + std::to_string(latentSize));
      latentSize = 0;
    }
    const Json* lf = detail::member(*g, "generator", "latent_forests", issues);
    if (lf && detail::asArray(*lf, "generator.latent_forests", issues) && latentSize > 0) {
      padForests(*lf, "generator.latent_forests", static_cast<std::size_t>(latentSize),
                 std::to_string(lf->size()) + " forests for latent_size " + std::to_string(latentSize), base, b.latent_, issues);
    }
    decoder(*g, latentSize, base, b, issues);
    if (const Json* df = detail::member(*g, "generator", "direct_forests", issues, false);
        df && detail::asArray(*df, "generator.direct_forests", issues)) {
      padForests(*df, "generator.direct_forests", kLmaFeatureCount,
                 std::to_string(df->size()) + " forests, expected one per feature (" + std::to_string(kLmaFeatureCount) + ")", base, b.direct_,
                 issues);
    }
  }

  static void expression(const Json& root, const BundleDir& base, ModelBundle& b, detail::LoadIssues& issues) {
    std::string rel;
    if (const Json* e = detail::member(root, "", "expression", issues, false); e && detail::asString(*e, "expression", rel, issues)) {
      if (auto layer = loadNamed<ExpressionLayer>(base, rel, "expression", issues, parseExpressionLayer)) b.expression_ = std::move(*layer);
    }
  }

  static Result<ModelBundle> load(const std::filesystem::path& manifestPath, const ModelBundleLoadOptions& options) {
    BundleDir base{manifestPath.parent_path(), options.allowPathsOutsideBundle, &options.reader, options.maxFileBytes, {}};
    auto rootR = openManifest(manifestPath, base);
    if (!rootR) return rootR.error();
    const Json& root = *rootR;
    detail::LoadIssues issues(manifestPath.string());
    ModelBundle b;
    b.source_ = manifestPath.string();
    if (!formatHeader(root, issues)) return issues.toError();
    featureSet(root, issues);
    standardiser(root, b, issues);
    labels(root, issues);
    classifier(root, base, b, issues);
    generator(root, base, b, issues);
    expression(root, base, b, issues);
    provenance(root, b.provenance_, issues);
    if (!issues.ok()) return issues.toError();
    return b;
  }
};

namespace detail {
// What loadModelBundle reads as a pack: a file with the magic, one named *.pack, or one too short for
// the magic that starts like it, so that a truncated pack is reported as one.
inline bool looksLikeModelPack(const std::filesystem::path& path) {
  if (path.extension() == ".pack" || startsWithPackMagic(path)) return true;
  std::ifstream in(path, std::ios::binary);
  char head[8] = {};
  in.read(head, sizeof head);
  const auto n = static_cast<std::size_t>(in.gcount());
  return n > 0 && n < sizeof head && kModelPackMagic.substr(0, n) == std::string_view(head, n);
}
}  // namespace detail

inline Result<ModelBundle> loadModelBundle(const std::filesystem::path& path, const ModelBundleLoadOptions& options) {
  // The pack's own inline reader, not loadModelPack: this needs no file compiling the pack functions.
  if (!options.reader && detail::looksLikeModelPack(path)) return detail::loadModelPackFile(path, options.maxFileBytes, path.string());
  return BundleLoader::load(path, options);
}

inline Result<ModelBundle> loadModelBundleFromMemory(const std::map<std::string, std::string_view, std::less<>>& files,
                                                     std::string_view manifestName) {
  ModelBundleLoadOptions options;
  options.reader = [&files](const std::filesystem::path& path) -> Result<std::string> {
    const auto it = files.find(path.generic_string());
    if (it == files.end()) return makeError(ErrorCode::kNotFound, path.generic_string() + ": not among the bundle's in-memory files");
    return std::string(it->second);
  };
  return BundleLoader::load(std::filesystem::path(std::string(manifestName)), options);
}

}  // namespace eemc

#pragma once
// Bodies of the XGBoost JSON reader (included by io/gradient_boosted_forest_json.hpp).
#include <algorithm>
#include <array>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <limits>
#include <string>
#include <system_error>
#include <vector>

#include <eemc/io/impl/json_reader.hpp>
#include <eemc/models/gradient_boosted_forest.hpp>

namespace eemc {

namespace detail {

// base_score: "5E-1" (XGBoost 1.x), "[5E-1]" (2.x writes a vector, one entry per target), or a number.
inline bool parseBaseScore(const Json& j, std::string_view path, float& out, LoadIssues& issues) {
  if (j.is_number()) {
    out = static_cast<float>(j.get<double>());
  } else if (j.is_string()) {
    std::string_view text = j.get_ref<const std::string&>();
    auto trim = [](std::string_view s) {
      while (!s.empty() && (s.front() == ' ' || s.front() == '\t')) s.remove_prefix(1);
      while (!s.empty() && (s.back() == ' ' || s.back() == '\t')) s.remove_suffix(1);
      return s;
    };
    text = trim(text);
    if (!text.empty() && text.front() == '[') {
      if (text.back() != ']') {
        issues.add(path, "unterminated vector \"" + std::string(text.substr(0, 40)) + "\"", ErrorCode::kParseError);
        return false;
      }
      text = trim(text.substr(1, text.size() - 2));
      if (text.find(',') != std::string_view::npos) {
        issues.add(path, "one base score per target (\"" + std::string(text.substr(0, 40)) + "\"): multi-target models are not supported",
                   ErrorCode::kUnsupported);
        return false;
      }
    }
    if (!text.empty() && text.front() == '+') text.remove_prefix(1);  // parseWholeNumber takes no '+'
    if (!parseWholeNumber(text, out)) {
      issues.add(path, "expected a number, got \"" + std::string(text.substr(0, 40)) + "\"", ErrorCode::kParseError);
      return false;
    }
  } else {
    issues.add(path, std::string("expected a number or a numeric string, got ") + jsonTypeName(j));
    return false;
  }
  if (!std::isfinite(out)) {
    issues.add(path, "not a finite float32");
    return false;
  }
  return true;
}

// Optional integer parameter (XGBoost writes them as strings) with a default.
inline bool optionalInt(const Json& obj, std::string_view path, std::string_view key, std::int64_t fallback, std::int64_t& out, LoadIssues& issues) {
  out = fallback;
  const Json* v = member(obj, path, key, issues, false);
  if (!v) return issues.ok();
  return asInt(*v, joinPath(path, key), out, issues);
}

}  // namespace detail

struct ForestBuilder {
  using Json = detail::Json;
  using Node = GradientBoostedForest::Node;

  // The per-node array `key` of a tree, checked to hold exactly n entries; sets `path` for messages.
  static const Json* nodeArray(const Json& tree, const std::string& treePath, const char* key, std::size_t n, std::string& path,
                               detail::LoadIssues& issues) {
    const Json* a = detail::member(tree, treePath, key, issues);
    if (!a) return nullptr;
    path = detail::joinPath(treePath, key);
    if (!detail::asArray(*a, path, issues)) return nullptr;
    if (a->size() != n) {
      issues.add(path, "has " + std::to_string(a->size()) + " entries, tree_param.num_nodes says " + std::to_string(n));
      return nullptr;
    }
    return a;
  }

  // Reads one integer array element by element; the path string is only built on error.
  static bool intArray(const Json& tree, const std::string& treePath, const char* key, std::size_t n, std::vector<std::int64_t>& out,
                       detail::LoadIssues& issues) {
    std::string path;
    const Json* a = nodeArray(tree, treePath, key, n, path, issues);
    if (!a) return false;
    out.resize(n);
    for (std::size_t i = 0; i < n; ++i) {
      const Json& e = (*a)[i];
      if (e.is_number_integer() && !(e.is_number_unsigned() && e.get<std::uint64_t>() > (std::uint64_t{1} << 62))) {
        out[i] = e.get<std::int64_t>();
      } else if (e.is_boolean()) {  // default_left may be written as true/false
        out[i] = e.get<bool>() ? 1 : 0;
      } else {
        issues.add(detail::indexPath(path, i), std::string("expected an integer, got ") + detail::jsonTypeName(e));
        return false;
      }
    }
    return true;
  }

  static bool floatArray(const Json& tree, const std::string& treePath, const char* key, std::size_t n, std::vector<float>& out,
                         detail::LoadIssues& issues) {
    std::string path;
    const Json* a = nodeArray(tree, treePath, key, n, path, issues);
    if (!a) return false;
    out.resize(n);
    for (std::size_t i = 0; i < n; ++i) {
      const Json& e = (*a)[i];
      if (!e.is_number()) {
        issues.add(detail::indexPath(path, i), std::string("expected a number, got ") + detail::jsonTypeName(e));
        return false;
      }
      double d = e.get<double>();
      if (std::isfinite(d) && std::fabs(d) > static_cast<double>(std::numeric_limits<float>::max())) {
        issues.add(detail::indexPath(path, i), "value " + detail::formatNumber(d) + " does not fit a float32");
        return false;
      }
      out[i] = static_cast<float>(d);
    }
    return true;
  }

  // A tree's node arrays, as XGBoost writes them (original node order).
  struct TreeArrays {
    std::vector<std::int64_t> left, right, feature, defaultLeft;
    std::vector<float> cond;
  };

  // The breadth-first walk that renumbers a tree: order[k] is the original index of new node k.
  struct BreadthFirst {
    std::vector<std::uint32_t> order, depth;
    std::vector<std::uint8_t> seen;
    std::size_t head = 0, tail = 1;
    explicit BreadthFirst(std::size_t n) : order(n), depth(n, 0), seen(n, 0) {
      order[0] = 0;
      seen[0] = 1;
    }
  };

  // tree_param: the node count (in [1, 2^19]) and the deleted nodes' count; vector leaves are refused.
  static bool readTreeParam(const Json& tree, const std::string& path, std::int64_t& numNodes, std::int64_t& numDeleted, detail::LoadIssues& issues) {
    if (!tree.is_object()) {
      issues.add(path, std::string("expected an object, got ") + detail::jsonTypeName(tree));
      return false;
    }
    const Json* param = detail::member(tree, path, "tree_param", issues);
    if (!param) return false;
    std::string paramPath = detail::joinPath(path, "tree_param");
    std::int64_t leafVector = 0;
    const Json* nn = detail::member(*param, paramPath, "num_nodes", issues);
    if (!nn || !detail::asInt(*nn, detail::joinPath(paramPath, "num_nodes"), numNodes, issues)) return false;
    if (numNodes < 1 || numNodes > static_cast<std::int64_t>(GradientBoostedForest::kMaxTreeNodes)) {
      issues.add(detail::joinPath(paramPath, "num_nodes"), "must be in [1, 2^19], got " + std::to_string(numNodes));
      return false;
    }
    if (!detail::optionalInt(*param, paramPath, "num_deleted", 0, numDeleted, issues)) return false;
    if (!detail::optionalInt(*param, paramPath, "size_leaf_vector", 0, leafVector, issues)) return false;
    if (leafVector > 1) {
      issues.add(detail::joinPath(paramPath, "size_leaf_vector"),
                 "vector leaves (" + std::to_string(leafVector) + "): multi-target trees are not supported", ErrorCode::kUnsupported);
      return false;
    }
    return true;
  }

  // Categorical splits need category bitsets this evaluator does not implement: refuse them.
  static bool refuseCategoricalSplits(const Json& tree, const std::string& path, detail::LoadIssues& issues) {
    if (const Json* st = detail::member(tree, path, "split_type", issues, false)) {
      std::string stPath = detail::joinPath(path, "split_type");
      if (!detail::asArray(*st, stPath, issues)) return false;
      for (std::size_t i = 0; i < st->size(); ++i) {
        const Json& e = (*st)[i];
        if (!e.is_number_integer() || e.get<std::int64_t>() != 0) {
          issues.add(detail::indexPath(stPath, i), "categorical split (split_type " + e.dump() + "): categorical features are not supported",
                     ErrorCode::kUnsupported);
          return false;
        }
      }
    }
    for (const char* key : {"categories_nodes", "categories"}) {
      if (const Json* c = detail::member(tree, path, key, issues, false)) {
        if (!c->is_array() || !c->empty()) {
          issues.add(detail::joinPath(path, key), "categorical splits are not supported", ErrorCode::kUnsupported);
          return false;
        }
      }
    }
    return true;
  }

  static bool readTreeArrays(const Json& tree, const std::string& path, std::size_t n, TreeArrays& a, detail::LoadIssues& issues) {
    return intArray(tree, path, "left_children", n, a.left, issues) && intArray(tree, path, "right_children", n, a.right, issues) &&
           intArray(tree, path, "split_indices", n, a.feature, issues) && intArray(tree, path, "default_left", n, a.defaultLeft, issues) &&
           floatArray(tree, path, "split_conditions", n, a.cond, issues);
  }

  // Original node i, a leaf (left child -1): its value, finite.
  static bool addLeaf(const TreeArrays& a, std::uint32_t i, const std::string& path, Node& out, float& leafValue, detail::LoadIssues& issues) {
    if (a.right[i] != -1) {
      issues.add(detail::indexPath(path + ".right_children", i), "node is a leaf (left child -1) but has right child " + std::to_string(a.right[i]));
      return false;
    }
    if (!std::isfinite(a.cond[i])) {
      issues.add(detail::indexPath(path + ".split_conditions", i), "leaf value is not finite");
      return false;
    }
    out = Node{std::numeric_limits<float>::infinity(), GradientBoostedForest::kDefaultLeft};
    leafValue = a.cond[i];
    return true;
  }

  // Original node i's children, each in range and reached once, queued at the walk's tail.
  static bool queueChildren(const TreeArrays& a, std::uint32_t i, const std::string& path, std::size_t n, BreadthFirst& walk,
                            detail::LoadIssues& issues) {
    for (int side = 0; side < 2; ++side) {
      const std::int64_t c = side == 0 ? a.left[i] : a.right[i];
      const char* key = side == 0 ? ".left_children" : ".right_children";
      if (c < 0 || c >= static_cast<std::int64_t>(n)) {
        issues.add(detail::indexPath(path + key, i), "child index " + std::to_string(c) + " out of range (tree has " + std::to_string(n) + " nodes)");
        return false;
      }
      if (walk.seen[static_cast<std::size_t>(c)]) {
        issues.add(detail::indexPath(path + key, i), "node " + std::to_string(c) + " is reached a second time (cycle or shared subtree)");
        return false;
      }
      walk.seen[static_cast<std::size_t>(c)] = 1;
      walk.depth[static_cast<std::size_t>(c)] = walk.depth[i] + 1;
      walk.order[walk.tail++] = static_cast<std::uint32_t>(c);
    }
    return true;
  }

  // Original node i, a split whose children sit `offset` places after it in the new numbering.
  static bool addSplit(const TreeArrays& a, std::uint32_t i, const std::string& path, std::size_t featureCount, std::uint32_t offset, Node& out,
                       detail::LoadIssues& issues) {
    if (a.feature[i] < 0 || static_cast<std::size_t>(a.feature[i]) >= featureCount) {
      issues.add(detail::indexPath(path + ".split_indices", i),
                 "feature index " + std::to_string(a.feature[i]) + " out of range (model has " + std::to_string(featureCount) + " features)");
      return false;
    }
    if (std::isnan(a.cond[i])) {
      issues.add(detail::indexPath(path + ".split_conditions", i), "split threshold is NaN");
      return false;
    }
    if (a.defaultLeft[i] != 0 && a.defaultLeft[i] != 1) {
      issues.add(detail::indexPath(path + ".default_left", i), "expected 0 or 1, got " + std::to_string(a.defaultLeft[i]));
      return false;
    }
    out = Node{a.cond[i], static_cast<std::uint32_t>(a.feature[i]) | (a.defaultLeft[i] ? GradientBoostedForest::kDefaultLeft : 0u) |
                              (offset << GradientBoostedForest::kOffsetShift)};
    return true;
  }

  // Nodes the walk did not reach are allowed only as XGBoost's deleted ones.
  static bool checkUnreachable(const BreadthFirst& walk, std::size_t n, std::int64_t numDeleted, const std::string& path,
                               detail::LoadIssues& issues) {
    const std::size_t reachable = walk.tail;
    if (reachable >= n) return true;
    const auto unreachable = static_cast<std::int64_t>(n - reachable);
    if (unreachable <= numDeleted) return true;
    std::size_t first = 0;
    while (first < n && walk.seen[first]) ++first;
    issues.add(path, "node " + std::to_string(first) + " is not reachable from the root (" + std::to_string(unreachable) +
                         " unreachable nodes, tree_param.num_deleted is " + std::to_string(numDeleted) + ")");
    return false;
  }

  // Appends one tree to f.nodes_, renumbered breadth-first so that siblings are adjacent.
  static bool addTree(const Json& tree, const std::string& path, std::size_t featureCount, GradientBoostedForest& f, detail::LoadIssues& issues) {
    std::int64_t numNodes = 0, numDeleted = 0;
    if (!readTreeParam(tree, path, numNodes, numDeleted, issues) || !refuseCategoricalSplits(tree, path, issues)) return false;
    const auto n = static_cast<std::size_t>(numNodes);
    TreeArrays a;
    if (!readTreeArrays(tree, path, n, a, issues)) return false;

    const std::size_t base = f.nodes_.size();
    if (base + n > (std::size_t{1} << 31)) {
      issues.add(path, "forest exceeds 2^31 nodes");
      return false;
    }
    f.nodes_.resize(base + n);
    f.leafValues_.resize(base + n, 0.0f);
    BreadthFirst walk(n);
    std::uint32_t treeDepth = 0;
    while (walk.head < walk.tail) {
      const std::size_t newIdx = walk.head;
      const std::uint32_t i = walk.order[walk.head++];
      Node& out = f.nodes_[base + newIdx];
      if (a.left[i] == -1) {
        if (!addLeaf(a, i, path, out, f.leafValues_[base + newIdx], issues)) return false;
        treeDepth = std::max(treeDepth, walk.depth[i]);
        continue;
      }
      if (!queueChildren(a, i, path, n, walk, issues)) return false;
      // Children were queued at positions tail-2 and tail-1, which become their new indices.
      if (!addSplit(a, i, path, featureCount, static_cast<std::uint32_t>(walk.tail - 2 - newIdx), out, issues)) return false;
    }
    if (!checkUnreachable(walk, n, numDeleted, path, issues)) return false;
    f.nodes_.resize(base + walk.tail);
    f.leafValues_.resize(base + walk.tail);
    f.trees_.push_back({static_cast<std::uint32_t>(base), treeDepth});
    f.maxDepth_ = std::max<std::size_t>(f.maxDepth_, treeDepth);
    return true;
  }

  // The "version" array, if any (what wrote the file; not checked).
  static bool readVersion(const Json& root, GradientBoostedForest& f, detail::LoadIssues& issues) {
    if (const Json* ver = detail::member(root, "", "version", issues, false)) {
      if (ver->is_array() && ver->size() >= 1) {
        f.version_.clear();
        for (const auto& v : *ver) f.version_.push_back(v.is_number_integer() ? v.get<int>() : 0);
      }
    }
    return issues.ok();
  }

  static bool readObjective(const Json& learner, const std::string& lp, GradientBoostedForest& f, detail::LoadIssues& issues) {
    const Json* objective = detail::member(learner, lp, "objective", issues);
    if (!objective) return false;
    const Json* objName = detail::member(*objective, lp + ".objective", "name", issues);
    if (!objName || !detail::asString(*objName, lp + ".objective.name", f.objective_, issues)) return false;
    if (!detail::isIdentityLinkObjective(f.objective_)) {
      issues.add(lp + ".objective.name",
                 "unsupported objective '" + f.objective_ + "' (supported: reg:squarederror, reg:absoluteerror, reg:pseudohubererror)",
                 ErrorCode::kUnsupported);
      return false;
    }
    return true;
  }

  // learner_model_param: the feature count, one class and one target, the base score.
  static bool readModelParam(const Json& learner, const std::string& lp, GradientBoostedForest& f, detail::LoadIssues& issues) {
    using namespace detail;
    const std::string mpPath = lp + ".learner_model_param";
    const Json* mp = member(learner, lp, "learner_model_param", issues);
    if (!mp) return false;
    std::int64_t numFeature = 0, numClass = 0, numTarget = 1;
    const Json* nf = member(*mp, mpPath, "num_feature", issues);
    if (!nf || !asInt(*nf, mpPath + ".num_feature", numFeature, issues)) return false;
    if (numFeature < 1) {
      issues.add(mpPath + ".num_feature", "must be positive, got " + std::to_string(numFeature));
      return false;
    }
    if (numFeature > static_cast<std::int64_t>(GradientBoostedForest::kMaxFeatures)) {
      issues.add(mpPath + ".num_feature",
                 "at most " + std::to_string(GradientBoostedForest::kMaxFeatures) + " features are supported, got " + std::to_string(numFeature),
                 ErrorCode::kUnsupported);
      return false;
    }
    if (!optionalInt(*mp, mpPath, "num_class", 0, numClass, issues)) return false;
    if (numClass > 1) {
      issues.add(mpPath + ".num_class", std::to_string(numClass) + " classes: multi-class models are not supported", ErrorCode::kUnsupported);
      return false;
    }
    if (!optionalInt(*mp, mpPath, "num_target", 1, numTarget, issues)) return false;
    if (numTarget != 1) {
      issues.add(mpPath + ".num_target", std::to_string(numTarget) + " targets: multi-target models are not supported", ErrorCode::kUnsupported);
      return false;
    }
    const Json* bs = member(*mp, mpPath, "base_score", issues);
    if (!bs || !parseBaseScore(*bs, mpPath + ".base_score", f.baseScore_, issues)) return false;
    f.featureCount_ = static_cast<std::size_t>(numFeature);
    return true;
  }

  static bool readFeatureNames(const Json& learner, const std::string& lp, GradientBoostedForest& f, detail::LoadIssues& issues) {
    const Json* names = detail::member(learner, lp, "feature_names", issues, false);
    if (!names) return true;
    if (!detail::asArray(*names, lp + ".feature_names", issues)) return false;
    if (!names->empty() && names->size() != f.featureCount_) {
      issues.add(lp + ".feature_names", std::to_string(names->size()) + " names for " + std::to_string(f.featureCount_) + " features");
      return false;
    }
    for (std::size_t i = 0; i < names->size(); ++i) {
      std::string s;
      if (!detail::asString((*names)[i], detail::indexPath(lp + ".feature_names", i), s, issues)) return false;
      f.featureNames_.push_back(std::move(s));
    }
    return true;
  }

  // learner.gradient_booster, a gbtree: its "model" object (null on error).
  static const Json* gbtreeModel(const Json& learner, const std::string& lp, detail::LoadIssues& issues) {
    const std::string gbPath = lp + ".gradient_booster";
    const Json* gb = detail::member(learner, lp, "gradient_booster", issues);
    if (!gb) return nullptr;
    const Json* gbName = detail::member(*gb, gbPath, "name", issues);
    std::string booster;
    if (!gbName || !detail::asString(*gbName, gbPath + ".name", booster, issues)) return nullptr;
    if (booster != "gbtree") {
      issues.add(gbPath + ".name", "unsupported booster '" + booster + "' (only gbtree; dart weights and gblinear are not implemented)",
                 ErrorCode::kUnsupported);
      return nullptr;
    }
    return detail::member(*gb, gbPath, "model", issues);
  }

  // The model's own counts agree with its trees: gbtree_model_param and tree_info (one output group).
  static bool checkTreeCounts(const Json& model, const std::string& mPath, const Json& trees, detail::LoadIssues& issues) {
    using namespace detail;
    if (const Json* gp = member(model, mPath, "gbtree_model_param", issues, false)) {
      std::int64_t numTrees = 0, parallel = 1;
      if (!optionalInt(*gp, mPath + ".gbtree_model_param", "num_trees", static_cast<std::int64_t>(trees.size()), numTrees, issues) ||
          !optionalInt(*gp, mPath + ".gbtree_model_param", "num_parallel_tree", 1, parallel, issues)) {
        return false;
      }
      if (numTrees != static_cast<std::int64_t>(trees.size())) {
        issues.add(mPath + ".gbtree_model_param.num_trees",
                   "says " + std::to_string(numTrees) + " trees, the model has " + std::to_string(trees.size()));
        return false;
      }
      if (parallel < 1) {
        issues.add(mPath + ".gbtree_model_param.num_parallel_tree", "must be at least 1");
        return false;
      }
    }
    if (const Json* info = member(model, mPath, "tree_info", issues, false)) {
      const std::string ip = mPath + ".tree_info";
      if (!asArray(*info, ip, issues)) return false;
      if (info->size() != trees.size()) {
        issues.add(ip, "has " + std::to_string(info->size()) + " entries for " + std::to_string(trees.size()) + " trees");
        return false;
      }
      for (std::size_t i = 0; i < info->size(); ++i) {
        const Json& e = (*info)[i];
        if (!e.is_number_integer() || e.get<std::int64_t>() != 0) {
          issues.add(indexPath(ip, i), "tree belongs to output group " + e.dump() + ": multi-output models are not supported",
                     ErrorCode::kUnsupported);
          return false;
        }
      }
    }
    return true;
  }

  // Every tree, then the bound on what they can add up to.
  static bool addTrees(const Json& trees, const std::string& mPath, GradientBoostedForest& f, detail::LoadIssues& issues) {
    f.trees_.reserve(trees.size());
    for (std::size_t t = 0; t < trees.size(); ++t) {
      if (!addTree(trees[t], detail::indexPath(mPath + ".trees", t), f.featureCount_, f, issues)) return false;
    }
    if (const double bound = f.outputBound(); !(bound <= GradientBoostedForest::kMaxOutputBound)) {
      issues.add(mPath + ".trees", "the base score and the largest leaves add up to " + detail::formatNumber(bound, 3) +
                                       ": a prediction could overflow (at most 1e30)");
      return false;
    }
    return true;
  }

  // The trainer's record of the forest's part in a bundle (Booster.set_attr(eemc_role=...)).
  static bool readRole(const Json& learner, const std::string& lp, GradientBoostedForest& f, detail::LoadIssues& issues) {
    const Json* attributes = detail::member(learner, lp, "attributes", issues, false);
    if (!attributes) return true;
    const Json* role = detail::member(*attributes, lp + ".attributes", "eemc_role", issues, false);
    if (!role) return true;
    if (!detail::asString(*role, lp + ".attributes.eemc_role", f.role_, issues)) return false;
    if (f.role_.size() > 64) {
      issues.add(lp + ".attributes.eemc_role", "longer than 64 characters: '" + detail::excerpt(f.role_) + "'");
      return false;
    }
    return true;
  }

  static Result<GradientBoostedForest> build(const Json& root, detail::LoadIssues& issues) {
    GradientBoostedForest f;
    auto failed = [&]() -> Result<GradientBoostedForest> { return issues.toError(); };
    if (!readVersion(root, f, issues)) return failed();
    const Json* learner = detail::member(root, "", "learner", issues);
    if (!learner) return failed();
    const std::string lp = "learner";
    if (!readObjective(*learner, lp, f, issues) || !readModelParam(*learner, lp, f, issues) || !readFeatureNames(*learner, lp, f, issues))
      return failed();
    const Json* model = gbtreeModel(*learner, lp, issues);
    if (!model) return failed();
    const std::string mPath = lp + ".gradient_booster.model";
    const Json* trees = detail::member(*model, mPath, "trees", issues);
    if (!trees || !detail::asArray(*trees, mPath + ".trees", issues)) return failed();
    if (!checkTreeCounts(*model, mPath, *trees, issues) || !addTrees(*trees, mPath, f, issues) || !readRole(*learner, lp, f, issues)) return failed();
    f.nodes_.shrink_to_fit();
    f.leafValues_.shrink_to_fit();
    return f;
  }
};

inline Result<GradientBoostedForest> parseGradientBoostedForest(std::string_view jsonText, std::string_view sourceName) {
  auto root = detail::parseJson(jsonText, sourceName, detail::JsonNumbers::kFloat32);
  if (!root) return root.error();
  detail::LoadIssues issues{std::string(sourceName)};
  return ForestBuilder::build(*root, issues);
}

inline Result<GradientBoostedForest> loadGradientBoostedForest(const std::filesystem::path& path) {
  auto text = detail::readTextFile(path);
  if (!text) return text.error();
  return parseGradientBoostedForest(*text, path.string());
}

}  // namespace eemc

#pragma once
// The model-runtime benchmark model, synthesised deterministically at bench time (a 300-tree model is
// 6.5 MB of JSON, too big to check in): 300 complete trees of depth 8 over 25 features, written in
// XGBoost 1.7's JSON layout so that eemc and XGBoost's C API load the very same file.
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <random>
#include <string>
#include <vector>

namespace eemc_bench {

inline constexpr int kTrees = 300;
inline constexpr int kDepth = 8;
inline constexpr int kFeatures = 25;
inline constexpr int kBatchRows = 1000;

inline std::string synthModelJson() {
  std::mt19937 rng(12345);
  std::uniform_real_distribution<float> unit(0.0f, 1.0f);
  std::normal_distribution<float> leafDist(0.0f, 0.02f);
  std::uniform_int_distribution<int> feat(0, kFeatures - 1);
  const int nodes = (1 << (kDepth + 1)) - 1, firstLeaf = (1 << kDepth) - 1;
  auto num = [](float v) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.9g", v);
    std::string out(buf);
    if (out.find_first_of(".eE") == std::string::npos) out += ".0";  // XGBoost wants a JSON float here
    return out;
  };
  std::string s =
      R"({"learner":{"attributes":{},"feature_names":[],"feature_types":[],"gradient_booster":{"model":{"gbtree_model_param":{"num_parallel_tree":"1","num_trees":")" +
      std::to_string(kTrees) + R"(","size_leaf_vector":"0"},"tree_info":[)";
  for (int t = 0; t < kTrees; ++t) s += t ? ",0" : "0";
  s += R"(],"trees":[)";
  for (int t = 0; t < kTrees; ++t) {
    std::string left, right, parents, idx, cond, dl, zeros, zerosInt, hess;
    // Appends with += only: GCC 12's -Wrestrict misfires on chains of std::string operator+.
    auto add = [](std::string& dst, int n, const std::string& v) {
      if (n) dst += ',';
      dst += v;
    };
    for (int n = 0; n < nodes; ++n) {
      const bool leaf = n >= firstLeaf;
      add(left, n, std::to_string(leaf ? -1 : 2 * n + 1));
      add(right, n, std::to_string(leaf ? -1 : 2 * n + 2));
      add(parents, n, std::to_string(n == 0 ? 2147483647 : (n - 1) / 2));
      add(idx, n, std::to_string(leaf ? 0 : feat(rng)));
      add(cond, n, num(leaf ? leafDist(rng) : unit(rng)));
      add(dl, n, std::to_string(leaf ? 0 : (unit(rng) < 0.5f ? 1 : 0)));
      add(zeros, n, "0.0");
      add(zerosInt, n, "0");
      add(hess, n, "1.0");
    }
    if (t) s += ",";
    s += R"({"base_weights":[)" + zeros +
         R"(],"categories":[],"categories_nodes":[],"categories_segments":[],"categories_sizes":[],"default_left":[)" + dl + R"(],"id":)" +
         std::to_string(t) + R"(,"left_children":[)" + left + R"(],"loss_changes":[)" + zeros + R"(],"parents":[)" + parents +
         R"(],"right_children":[)" + right + R"(],"split_conditions":[)" + cond + R"(],"split_indices":[)" + idx + R"(],"split_type":[)" + zerosInt +
         R"(],"sum_hessian":[)" + hess + R"(],"tree_param":{"num_deleted":"0","num_feature":")" + std::to_string(kFeatures) + R"(","num_nodes":")" +
         std::to_string(nodes) + R"(","size_leaf_vector":"0"}})";
  }
  s += R"(]},"name":"gbtree"},"learner_model_param":{"base_score":"5E-1","boost_from_average":"1","num_class":"0","num_feature":")" +
       std::to_string(kFeatures) +
       R"(","num_target":"1"},"objective":{"name":"reg:squarederror","reg_loss_param":{"scale_pos_weight":"1"}}},"version":[1,7,4]})";
  return s;
}

// Written once per process into the temp directory; both benches load this path.
inline const std::string& synthModelPath() {
  static const std::string path = [] {
    auto p = std::filesystem::temp_directory_path() / ("eemc-bench-gbt-" + std::to_string(kTrees) + "x" + std::to_string(kDepth) + ".json");
    std::ofstream(p, std::ios::binary) << synthModelJson();
    return p.string();
  }();
  return path;
}

// Rows uniform in [0, 1), like the thresholds, so every path through the trees is taken.
inline std::vector<float> benchRows(int rows) {
  std::mt19937 rng(777);
  std::uniform_real_distribution<float> unit(0.0f, 1.0f);
  std::vector<float> out(static_cast<std::size_t>(rows) * kFeatures);
  for (auto& v : out) v = unit(rng);
  return out;
}

}  // namespace eemc_bench

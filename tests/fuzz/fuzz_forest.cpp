// libFuzzer target: GradientBoostedForest::parse on arbitrary bytes; whatever loads is evaluated, and the
// row and batch paths must agree. Built and run by scripts/fuzz.sh.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <string_view>
#include <vector>

#include <eemc/io/gradient_boosted_forest_json.hpp>
#include <eemc/models/gradient_boosted_forest.hpp>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  auto forest = eemc::parseGradientBoostedForest(text, "fuzz.json");
  if (!forest.ok()) {
    if (forest.error().message.empty()) __builtin_trap();  // every failure must say why
    return 0;
  }
  const std::size_t f = forest->featureCount();
  if (f > (1u << 16)) return 0;  // a legal but huge declared width: not worth the row allocation
  std::vector<float> rows(3 * f);
  for (std::size_t i = 0; i < f; ++i) {
    rows[i] = 0.0f;
    rows[f + i] = std::numeric_limits<float>::quiet_NaN();
    rows[2 * f + i] = static_cast<float>(i % 7) - 3.0f;
  }
  float batch[3];
  if (!forest->predictBatch(rows, batch).ok()) __builtin_trap();
  for (std::size_t r = 0; r < 3; ++r) {
    const float one = forest->predict({rows.data() + r * f, f});
    if (!(one == batch[r] || (std::isnan(one) && std::isnan(batch[r])))) __builtin_trap();
  }
  return 0;
}

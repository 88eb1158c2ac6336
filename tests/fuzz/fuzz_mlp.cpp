// libFuzzer target: Mlp::parse on arbitrary bytes; whatever loads is evaluated once. Built and run by
// scripts/fuzz.sh.
#include <cstddef>
#include <cstdint>
#include <string_view>
#include <vector>

#include <eemc/io/mlp_json.hpp>
#include <eemc/models/mlp.hpp>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  auto mlp = eemc::parseMlp(text, "fuzz.json");
  if (!mlp.ok()) {
    if (mlp.error().message.empty()) __builtin_trap();
    return 0;
  }
  std::vector<double> in(mlp->inputSize(), 0.5), out(mlp->outputSize());
  auto ws = mlp->makeWorkspace();
  if (!mlp->predict(in, out, ws).ok()) __builtin_trap();
  std::vector<double> wrong(mlp->inputSize() + 1);
  if (mlp->predict(wrong, out, ws).ok()) __builtin_trap();  // size checks must hold
  return 0;
}

// libFuzzer target: readModelPack on a pack whose payload is the fuzzer's bytes, sealed with a valid
// header (size and checksum), so the fuzzer reaches the section readers and validators instead of
// stopping at the checksum. Whatever loads is evaluated once. Built and run by scripts/fuzz.sh.
#define EEMC_MODEL_PACK_IMPLEMENTATION
#include <cstddef>
#include <cstdint>
#include <string>

#include <eemc/io/model_pack.hpp>
#include <eemc/models/emotion_labels.hpp>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  // The corpus holds whole packs (seeds from `eemc pack`): reseal what follows their header.
  const std::size_t skip = size >= 32 ? 32 : 0;
  const std::span<const std::byte> payload(reinterpret_cast<const std::byte*>(data) + skip, size - skip);
  std::string pack(eemc::kModelPackMagic);
  auto put = [&](std::uint64_t v, int bytes) {
    for (int i = 0; i < bytes; ++i) pack.push_back(static_cast<char>((v >> (8 * i)) & 0xff));
  };
  put(static_cast<std::uint64_t>(eemc::kModelPackVersion), 4);
  put(0, 4);
  put(payload.size(), 8);
  put(eemc::detail::packChecksum(payload), 8);
  pack.append(reinterpret_cast<const char*>(payload.data()), payload.size());
  auto bundle = eemc::readModelPack(std::as_bytes(std::span<const char>(pack)), "fuzz.pack");
  if (!bundle.ok()) {
    if (bundle.error().message.empty()) __builtin_trap();
    return 0;
  }
  eemc::LmaFeatureVector features{};
  if (bundle->hasDirectForests() && !bundle->generateDirect(eemc::kEmotionLabels[0].pad, features).ok()) __builtin_trap();
  (void)bundle->classify(features);
  if (bundle->hasGenerator()) {
    auto ws = bundle->makeGeneratorWorkspace();
    (void)bundle->generate(eemc::kEmotionLabels[1].pad, features, ws);
  }
  return 0;
}

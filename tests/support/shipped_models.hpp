#pragma once
// The model bundle shipped in models/, loaded once per test binary and shared (it is immutable).
// Defined in test_shipped_models.cpp: the JSON loader it calls is the heaviest code a test file can
// instantiate (about a third of a controller test file's compile time), so one file compiles it.
#include <memory>

#include <eemc/models/model_bundle.hpp>

namespace eemc::test {

std::shared_ptr<const ModelBundle> shippedModels();

}  // namespace eemc::test

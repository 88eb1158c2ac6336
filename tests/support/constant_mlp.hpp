#pragma once
// A policy file for tests whose output is known: an eemc-mlp with every weight zero.
#include <cstddef>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace eemc::test {

// An eemc-mlp JSON with all weights zero: the output is the last layer's bias whatever the input.
inline std::string constantMlp(std::size_t in, std::size_t out, const std::vector<double>& bias) {
  nlohmann::json j;
  j["format"] = "eemc-mlp";
  j["format_version"] = 1;
  j["input_size"] = in;
  nlohmann::json w0 = nlohmann::json::array();
  for (int r = 0; r < 4; ++r) w0.push_back(std::vector<double>(in, 0.0));
  nlohmann::json w1 = nlohmann::json::array();
  for (std::size_t r = 0; r < out; ++r) w1.push_back(std::vector<double>(4, 0.0));
  j["layers"] = {{{"weights", w0}, {"bias", std::vector<double>(4, 0.0)}, {"activation", "relu"}},
                 {{"weights", w1}, {"bias", bias}, {"activation", "linear"}}};
  return j.dump();
}

}  // namespace eemc::test

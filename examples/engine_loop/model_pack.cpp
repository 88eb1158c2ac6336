// The one file that compiles the model pack reader; every other file includes the light
// <eemc/io/model_pack.hpp>, which only declares it.
#define EEMC_MODEL_PACK_IMPLEMENTATION
#include <eemc/io/model_pack.hpp>

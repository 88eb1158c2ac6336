// The game's one file that compiles the pack reader.
#define EEMC_MODEL_PACK_IMPLEMENTATION
#include <eemc/io/model_pack.hpp>

// The one file that compiles EmotionController<game::Rig>; every other file sees the extern template
// in game_rig.hpp and only calls it.
#include "game_rig.hpp"

template class eemc::EmotionController<game::Rig>;

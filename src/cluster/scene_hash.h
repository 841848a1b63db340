// A fingerprint of a loaded scene, compared across ranks and stored in the journal.
#pragma once

#include <cstdint>
#include <string_view>

#include "scene/scene.h"

namespace rowtrace {

// FNV-1a over every field that can change a pixel, in a fixed order.
uint64_t HashScene(const Scene& scene);

// The scene in `bytes` (EncodeScene's message from rank 0), and its hash; throws
// RuntimeFailure when they are malformed or the scene they hold is not the one whose hash
// they carry.
Scene DecodeCheckedScene(std::string_view bytes, uint64_t* hash);

}  // namespace rowtrace

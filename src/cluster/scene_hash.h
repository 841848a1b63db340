// A fingerprint of a loaded scene, compared across ranks and stored in the journal.
#pragma once

#include <cstdint>

#include "scene/scene.h"

namespace rowtrace {

// FNV-1a over every field that can change a pixel, in a fixed order.
uint64_t HashScene(const Scene& scene);

}  // namespace rowtrace

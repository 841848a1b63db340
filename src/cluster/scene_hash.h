// A fingerprint of a loaded scene, compared across ranks and stored in the journal.
#pragma once

#include <cstdint>
#include <string_view>
#include <vector>

#include "core/transform.h"
#include "scene/scene.h"

namespace rowtrace {

// FNV-1a over every field that can change a pixel, in a fixed order.
uint64_t HashScene(const Scene& scene);

// A frame of an animation, whose scene is a pure function of the base scene, the animation
// and the frame number: `sequence` (a hash of the first two), the number, and what the
// animation sets at that frame, the camera, the lights and `object_transforms`. Hashing the
// frame's whole scene would read every vertex of a moving mesh again each frame; this still
// tells apart ranks whose maths placed a frame's camera or objects differently.
uint64_t HashFrame(uint64_t sequence, int frame, const Scene& frame_scene,
                   const std::vector<Transform>& object_transforms);

// The scene in `bytes` (EncodeScene's message from rank 0), and its hash; throws
// RuntimeFailure when they are malformed or the scene they hold is not the one whose hash
// they carry.
Scene DecodeCheckedScene(std::string_view bytes, uint64_t* hash);

}  // namespace rowtrace

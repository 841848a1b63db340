// A loaded scene as compact bytes: what rank 0 sends the other ranks instead of the
// scene's files, so that only rank 0 parses them. Arrays travel as they lie in memory
// (the host's byte order: every rank of a job runs the same binary on the same kind of
// machine).
#pragma once

#include <cstdint>
#include <string>
#include <string_view>

#include "scene/scene.h"

namespace rowtrace {

// Every field of `scene`, and `hash` (the sender's fingerprint of it) in the header.
std::string EncodeScene(const Scene& scene, uint64_t hash);

// The scene EncodeScene wrote, and the hash it was given; throws RuntimeFailure when the
// bytes are not such a message (wrong magic, truncated, trailing bytes, absurd counts, a
// bool neither 0 nor 1).
Scene DecodeScene(std::string_view bytes, uint64_t* hash);

}  // namespace rowtrace

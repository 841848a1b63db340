// Image textures: decoded once by the loader (rank 0), carried in the scene's bytes to the
// other ranks, sampled by shading (colour) and by the intersectors (cut-outs).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "core/color.h"

namespace rowtrace {

struct Texture {
  std::string name;  // the file it was read from, for messages
  int32_t width = 0, height = 0;
  int32_t depth = 1;  // slices of a volume (Tachyon's IMAGEDEF), each a width x height image
  // 8-bit sRGB colour and linear alpha per texel, rows from the top of the image. An image
  // without alpha has 255 there, and `grey_alpha` says that cut-outs read its red channel.
  std::vector<uint8_t> rgba;
  bool grey_alpha = false;

  // Bilinear in linear light, the image repeating in both directions; (0, 0) is the image's
  // lower left corner, (1, 1) its upper right.
  RGB ColorAt(float u, float v) const;
  // Opacity in [0, 1] at (u, v), bilinear as ColorAt: alpha, or red with grey_alpha.
  float AlphaAt(float u, float v) const;
};

// What an OBJ `map_d` cut-out keeps: the surface is there where its opacity is at least
// this; elsewhere closest-hit and shadow rays pass through.
constexpr float kCutOutOpacity = 0.5f;

// Texels a texture may have, 8192 x 8192 (256 MiB), and all of a scene's textures together
// (1 GiB). A larger image is refused before it is decoded, so that no file can make the
// loader, the broadcast or any rank exhaust memory.
constexpr int64_t kMaxTextureTexels = int64_t{8192} * 8192;
constexpr int64_t kMaxSceneTextureTexels = 4 * kMaxTextureTexels;

// Decodes a PNG, JPEG, binary PGM or PPM, TGA (or another format stb_image reads) from
// `bytes`. Throws InputError starting with `where` when it cannot, or when the image has
// more than `max_texels` texels (at most kMaxTextureTexels).
Texture DecodeTexture(const std::string& bytes, const std::string& name, const std::string& where,
                      int64_t max_texels = kMaxTextureTexels);

}  // namespace rowtrace

// Image files: PNG (8-bit sRGB), PPM (8-bit sRGB), PFM and EXR (linear float). The format
// follows the file's extension. Writes are atomic: a temporary file renamed into place.
#pragma once

#include <string>

#include "core/image.h"

namespace rowtrace {

enum class ImageFormat { kPng, kPpm, kPfm, kExr };

// Throws UsageError for an extension that names no format we write.
ImageFormat FormatFromPath(const std::string& path);

// Throws UsageError when the folder does not exist, RuntimeFailure when writing fails; never
// leaves a partial file at `path`.
void WriteImage(const std::string& path, const Image& image);

// Reads any format above (8-bit files are decoded to linear radiance). Throws InputError.
Image ReadImage(const std::string& path);

// Checks that a file could be created at `path` (extension known, folder exists and is
// writable) before any work is done. Throws UsageError otherwise.
void CheckOutputPath(const std::string& path);

// Writes `contents` to `path` atomically (temporary file in the same folder, then rename).
void WriteFileAtomically(const std::string& path, const std::string& contents);

}  // namespace rowtrace

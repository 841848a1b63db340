// Image files: PNG (8-bit sRGB), PPM (8-bit sRGB), PFM and EXR (linear float). The format
// follows the file's extension. Writes are atomic: a temporary file renamed into place.
#pragma once

#include <string>

#include "core/frame_pixels.h"
#include "core/image.h"

namespace rowtrace {

enum class ImageFormat { kPng, kPpm, kPfm, kExr };

// Throws UsageError for an extension that names no format we write.
ImageFormat FormatFromPath(const std::string& path);

// Throws UsageError when the folder does not exist, RuntimeFailure when writing fails; never
// leaves a partial file at `path`.
void WriteImage(const std::string& path, const Image& image);
// The same for a gathered frame: each band is taken in the form it holds (a PNG file from
// its segments, a PPM from its 8-bit rows) and converted only where it lacks the form the
// file needs. PFM and EXR need every band linear. Unless `durable`, the file may reach the
// disk after its rename (a crash can leave it empty) until SyncFolder; EXR is durable always.
void WriteImage(const std::string& path, const FramePixels& frame, bool durable = true);
// Makes every file written on the file system that holds `path`'s folder durable (syncfs).
// Throws RuntimeFailure when it cannot.
void SyncFolder(const std::string& path);
// Which BandForm a file of `format` is made from without conversion.
BandForm NativeForm(ImageFormat format);

// Reads any format above (8-bit files are decoded to linear radiance). Throws InputError.
Image ReadImage(const std::string& path);

// Checks that a file could be created at `path` (extension known, folder exists and is
// writable) before any work is done. Throws UsageError otherwise.
void CheckOutputPath(const std::string& path);

// Whether `a` and `b` name one plain file: the same one if both are there (through links
// or other spellings), or the same path if neither is. Devices such as /dev/null are
// never the same file as anything.
bool SameFile(const std::string& a, const std::string& b);

// The temporary file a write to `path` goes to before it is renamed over `path`.
std::string TempPathFor(const std::string& path);

// Writes `contents` to `path` atomically (temporary file in the same folder, then rename).
void WriteFileAtomically(const std::string& path, const std::string& contents);

// libpng's version, for `rowtrace info`.
std::string PngLibraryVersion();

}  // namespace rowtrace

#include "image/image_io.h"

#include <OpenEXR/ImfArray.h>
#include <OpenEXR/ImfChannelList.h>
#include <OpenEXR/ImfFrameBuffer.h>
#include <OpenEXR/ImfHeader.h>
#include <OpenEXR/ImfInputFile.h>
#include <OpenEXR/ImfOutputFile.h>
#include <png.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <memory>
#include <sstream>
#include <vector>

#include "core/error.h"

namespace rowtrace {

namespace fs = std::filesystem;

namespace {

std::string Lower(std::string s) {
  std::transform(s.begin(), s.end(), s.begin(), [](unsigned char c) { return std::tolower(c); });
  return s;
}

std::string TempPathFor(const std::string& path) {
  return path + ".tmp." + std::to_string(::getpid());
}

// Runs `write(temp_path)`, then renames the result over `path`; removes the temporary file
// if anything fails.
template <typename WriteFn>
void Atomically(const std::string& path, WriteFn write) {
  const std::string tmp = TempPathFor(path);
  try {
    write(tmp);
  } catch (...) {
    std::error_code ec;
    fs::remove(tmp, ec);
    throw;
  }
  std::error_code ec;
  fs::rename(tmp, path, ec);
  if (ec) {
    fs::remove(tmp, ec);
    throw RuntimeFailure(path + ": cannot write: " + ec.message());
  }
}

std::vector<uint8_t> ToBytes(const Image& image) {
  std::vector<uint8_t> bytes(static_cast<size_t>(image.width()) * image.height() * 3);
  size_t i = 0;
  for (const RGB& c : image.pixels()) {
    const Display8 d = ToDisplay8(c);
    bytes[i++] = d.r;
    bytes[i++] = d.g;
    bytes[i++] = d.b;
  }
  return bytes;
}

struct FileCloser {
  void operator()(FILE* f) const { if (f) std::fclose(f); }
};
using FilePtr = std::unique_ptr<FILE, FileCloser>;

FilePtr OpenForWrite(const std::string& tmp, const std::string& path) {
  FilePtr f(std::fopen(tmp.c_str(), "wb"));
  if (!f) throw RuntimeFailure(path + ": cannot write: " + std::strerror(errno));
  return f;
}

void CloseChecked(FilePtr f, const std::string& path) {
  if (std::fflush(f.get()) != 0 || std::ferror(f.get()) || std::fclose(f.release()) != 0)
    throw RuntimeFailure(path + ": cannot write: " + std::strerror(errno));
}

void WritePng(const std::string& tmp, const std::string& path, const Image& image) {
  FilePtr f = OpenForWrite(tmp, path);
  png_structp png = png_create_write_struct(PNG_LIBPNG_VER_STRING, nullptr, nullptr, nullptr);
  png_infop info = png ? png_create_info_struct(png) : nullptr;
  if (!png || !info) {
    png_destroy_write_struct(&png, &info);
    throw RuntimeFailure(path + ": cannot start the PNG encoder");
  }
  const std::vector<uint8_t> bytes = ToBytes(image);
  if (setjmp(png_jmpbuf(png))) {
    png_destroy_write_struct(&png, &info);
    throw RuntimeFailure(path + ": PNG encoding failed");
  }
  png_init_io(png, f.get());
  png_set_IHDR(png, info, image.width(), image.height(), 8, PNG_COLOR_TYPE_RGB, PNG_INTERLACE_NONE,
               PNG_COMPRESSION_TYPE_DEFAULT, PNG_FILTER_TYPE_DEFAULT);
  png_set_sRGB_gAMA_and_cHRM(png, info, PNG_sRGB_INTENT_PERCEPTUAL);
  png_set_compression_level(png, 6);
  png_write_info(png, info);
  for (int y = 0; y < image.height(); ++y)
    png_write_row(png, bytes.data() + static_cast<size_t>(y) * image.width() * 3);
  png_write_end(png, info);
  png_destroy_write_struct(&png, &info);
  CloseChecked(std::move(f), path);
}

void WritePpm(const std::string& tmp, const std::string& path, const Image& image) {
  FilePtr f = OpenForWrite(tmp, path);
  std::fprintf(f.get(), "P6\n%d %d\n255\n", image.width(), image.height());
  const std::vector<uint8_t> bytes = ToBytes(image);
  std::fwrite(bytes.data(), 1, bytes.size(), f.get());
  CloseChecked(std::move(f), path);
}

void WritePfm(const std::string& tmp, const std::string& path, const Image& image) {
  FilePtr f = OpenForWrite(tmp, path);
  // Negative scale: little-endian floats. PFM stores the bottom row first.
  std::fprintf(f.get(), "PF\n%d %d\n-1.0\n", image.width(), image.height());
  for (int y = image.height() - 1; y >= 0; --y)
    std::fwrite(image.row(y), sizeof(RGB), static_cast<size_t>(image.width()), f.get());
  CloseChecked(std::move(f), path);
}

void WriteExr(const std::string& tmp, const std::string& path, const Image& image) {
  try {
    Imf::Header header(image.width(), image.height());
    header.channels().insert("R", Imf::Channel(Imf::FLOAT));
    header.channels().insert("G", Imf::Channel(Imf::FLOAT));
    header.channels().insert("B", Imf::Channel(Imf::FLOAT));
    header.compression() = Imf::ZIP_COMPRESSION;
    Imf::OutputFile file(tmp.c_str(), header);
    Imf::FrameBuffer fb;
    char* base = reinterpret_cast<char*>(const_cast<RGB*>(image.pixels().data()));
    const size_t xs = sizeof(RGB), ys = sizeof(RGB) * image.width();
    fb.insert("R", Imf::Slice(Imf::FLOAT, base + offsetof(RGB, r), xs, ys));
    fb.insert("G", Imf::Slice(Imf::FLOAT, base + offsetof(RGB, g), xs, ys));
    fb.insert("B", Imf::Slice(Imf::FLOAT, base + offsetof(RGB, b), xs, ys));
    file.setFrameBuffer(fb);
    file.writePixels(image.height());
  } catch (const std::exception& e) {
    throw RuntimeFailure(path + ": cannot write EXR: " + e.what());
  }
}

// ---- readers ----

std::string ReadAll(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path + ": cannot open: " + std::strerror(errno));
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

constexpr long kMaxPixels = 32768L * 32768L;

Image ReadPng(const std::string& path) {
  FILE* raw = std::fopen(path.c_str(), "rb");
  if (!raw) throw InputError(path + ": cannot open: " + std::strerror(errno));
  FilePtr f(raw);
  png_structp png = png_create_read_struct(PNG_LIBPNG_VER_STRING, nullptr, nullptr, nullptr);
  png_infop info = png ? png_create_info_struct(png) : nullptr;
  if (!png || !info) {
    png_destroy_read_struct(&png, &info, nullptr);
    throw InputError(path + ": cannot start the PNG decoder");
  }
  Image image;
  std::vector<uint8_t> row;
  if (setjmp(png_jmpbuf(png))) {
    png_destroy_read_struct(&png, &info, nullptr);
    throw InputError(path + ": not a valid PNG file");
  }
  png_init_io(png, f.get());
  png_read_info(png, info);
  png_set_strip_16(png);
  png_set_palette_to_rgb(png);
  png_set_expand_gray_1_2_4_to_8(png);
  png_set_gray_to_rgb(png);
  png_set_strip_alpha(png);
  png_read_update_info(png, info);
  const int w = static_cast<int>(png_get_image_width(png, info));
  const int h = static_cast<int>(png_get_image_height(png, info));
  if (w <= 0 || h <= 0 || static_cast<long>(w) * h > kMaxPixels ||
      png_get_rowbytes(png, info) != static_cast<size_t>(w) * 3) {
    png_destroy_read_struct(&png, &info, nullptr);
    throw InputError(path + ": unsupported PNG layout");
  }
  image = Image(w, h);
  row.resize(static_cast<size_t>(w) * 3);
  for (int y = 0; y < h; ++y) {
    png_read_row(png, row.data(), nullptr);
    for (int x = 0; x < w; ++x)
      image.at(x, y) = RGB(DecodeDisplay8(row[3 * x]), DecodeDisplay8(row[3 * x + 1]),
                           DecodeDisplay8(row[3 * x + 2]));
  }
  png_destroy_read_struct(&png, &info, nullptr);
  return image;
}

// Parses "P6"/"PF" style headers: magic, width, height, and a scale or maxval.
struct NetpbmHeader {
  std::string magic;
  long width = 0, height = 0;
  double scale = 0;
  size_t data_offset = 0;
};

NetpbmHeader ParseNetpbmHeader(const std::string& data, const std::string& path) {
  NetpbmHeader h;
  size_t pos = 0;
  auto token = [&]() {
    while (pos < data.size()) {
      if (data[pos] == '#') {
        while (pos < data.size() && data[pos] != '\n') ++pos;
      } else if (std::isspace(static_cast<unsigned char>(data[pos]))) {
        ++pos;
      } else {
        break;
      }
    }
    const size_t start = pos;
    while (pos < data.size() && !std::isspace(static_cast<unsigned char>(data[pos]))) ++pos;
    return data.substr(start, pos - start);
  };
  h.magic = token();
  try {
    h.width = std::stol(token());
    h.height = std::stol(token());
    h.scale = std::stod(token());
  } catch (const std::exception&) {
    throw InputError(path + ": malformed header");
  }
  if (h.width <= 0 || h.height <= 0 || h.width * h.height > kMaxPixels)
    throw InputError(path + ": impossible image size");
  h.data_offset = pos + 1;  // one whitespace byte ends the header
  return h;
}

Image ReadPpm(const std::string& path) {
  const std::string data = ReadAll(path);
  const NetpbmHeader h = ParseNetpbmHeader(data, path);
  if (h.magic != "P6" || h.scale != 255) throw InputError(path + ": only 8-bit binary PPM (P6) is read");
  const size_t need = static_cast<size_t>(h.width * h.height * 3);
  if (data.size() < h.data_offset + need) throw InputError(path + ": truncated file");
  Image image(static_cast<int>(h.width), static_cast<int>(h.height));
  const auto* p = reinterpret_cast<const uint8_t*>(data.data() + h.data_offset);
  for (long i = 0; i < h.width * h.height; ++i)
    image.at(static_cast<int>(i % h.width), static_cast<int>(i / h.width)) =
        RGB(DecodeDisplay8(p[3 * i]), DecodeDisplay8(p[3 * i + 1]), DecodeDisplay8(p[3 * i + 2]));
  return image;
}

Image ReadPfm(const std::string& path) {
  const std::string data = ReadAll(path);
  const NetpbmHeader h = ParseNetpbmHeader(data, path);
  if (h.magic != "PF") throw InputError(path + ": only colour PFM (PF) is read");
  if (h.scale >= 0) throw InputError(path + ": big-endian PFM is not supported");
  const size_t need = static_cast<size_t>(h.width * h.height) * sizeof(RGB);
  if (data.size() < h.data_offset + need) throw InputError(path + ": truncated file");
  Image image(static_cast<int>(h.width), static_cast<int>(h.height));
  for (int y = 0; y < image.height(); ++y)
    std::memcpy(image.row(image.height() - 1 - y),
                data.data() + h.data_offset + static_cast<size_t>(y) * h.width * sizeof(RGB),
                static_cast<size_t>(h.width) * sizeof(RGB));
  return image;
}

Image ReadExr(const std::string& path) {
  try {
    Imf::InputFile file(path.c_str());
    const Imath::Box2i dw = file.header().dataWindow();
    const long w = dw.max.x - dw.min.x + 1, h = dw.max.y - dw.min.y + 1;
    if (w <= 0 || h <= 0 || w * h > kMaxPixels) throw InputError(path + ": impossible image size");
    Image image(static_cast<int>(w), static_cast<int>(h));
    Imf::FrameBuffer fb;
    char* base = reinterpret_cast<char*>(image.row(0)) -
                 (static_cast<long>(dw.min.x) + static_cast<long>(dw.min.y) * w) * static_cast<long>(sizeof(RGB));
    const size_t xs = sizeof(RGB), ys = sizeof(RGB) * w;
    fb.insert("R", Imf::Slice(Imf::FLOAT, base + offsetof(RGB, r), xs, ys));
    fb.insert("G", Imf::Slice(Imf::FLOAT, base + offsetof(RGB, g), xs, ys));
    fb.insert("B", Imf::Slice(Imf::FLOAT, base + offsetof(RGB, b), xs, ys));
    file.setFrameBuffer(fb);
    file.readPixels(dw.min.y, dw.max.y);
    return image;
  } catch (const Error&) {
    throw;
  } catch (const std::exception& e) {
    throw InputError(path + ": cannot read EXR: " + e.what());
  }
}

}  // namespace

ImageFormat FormatFromPath(const std::string& path) {
  const std::string ext = Lower(fs::path(path).extension().string());
  if (ext == ".png") return ImageFormat::kPng;
  if (ext == ".ppm") return ImageFormat::kPpm;
  if (ext == ".pfm") return ImageFormat::kPfm;
  if (ext == ".exr") return ImageFormat::kExr;
  throw UsageError(path + ": unknown image extension '" + ext + "' (known: .png .ppm .pfm .exr)");
}

void CheckOutputPath(const std::string& path) {
  if (path.empty()) throw UsageError("output path is empty");
  fs::path p(path);
  const fs::path dir = p.has_parent_path() ? p.parent_path() : fs::path(".");
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) throw UsageError(path + ": folder '" + dir.string() + "' does not exist");
  if (::access(dir.c_str(), W_OK) != 0) throw UsageError(path + ": folder '" + dir.string() + "' is not writable");
  if (fs::is_directory(p, ec)) throw UsageError(path + ": is a folder");
}

void WriteImage(const std::string& path, const Image& image) {
  const ImageFormat format = FormatFromPath(path);
  CheckOutputPath(path);
  Atomically(path, [&](const std::string& tmp) {
    switch (format) {
      case ImageFormat::kPng: WritePng(tmp, path, image); break;
      case ImageFormat::kPpm: WritePpm(tmp, path, image); break;
      case ImageFormat::kPfm: WritePfm(tmp, path, image); break;
      case ImageFormat::kExr: WriteExr(tmp, path, image); break;
    }
  });
}

Image ReadImage(const std::string& path) {
  ImageFormat format;
  try {
    format = FormatFromPath(path);
  } catch (const UsageError& e) {
    throw InputError(e.what());
  }
  std::error_code ec;
  if (!fs::is_regular_file(path, ec)) throw InputError(path + ": no such file");
  switch (format) {
    case ImageFormat::kPng: return ReadPng(path);
    case ImageFormat::kPpm: return ReadPpm(path);
    case ImageFormat::kPfm: return ReadPfm(path);
    case ImageFormat::kExr: return ReadExr(path);
  }
  throw InputError(path + ": unreadable");
}

void WriteFileAtomically(const std::string& path, const std::string& contents) {
  CheckOutputPath(path);
  Atomically(path, [&](const std::string& tmp) {
    FilePtr f = OpenForWrite(tmp, path);
    std::fwrite(contents.data(), 1, contents.size(), f.get());
    CloseChecked(std::move(f), path);
  });
}

}  // namespace rowtrace

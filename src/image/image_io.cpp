#include "image/image_io.h"

#include <OpenEXR/ImfArray.h>
#include <OpenEXR/ImfChannelList.h>
#include <OpenEXR/ImfFrameBuffer.h>
#include <OpenEXR/ImfHeader.h>
#include <OpenEXR/ImfInputFile.h>
#include <OpenEXR/ImfOutputFile.h>
#include <OpenEXR/ImfThreading.h>
#include <fcntl.h>
#include <png.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <exception>
#include <filesystem>
#include <fstream>
#include <memory>
#include <mutex>
#include <sstream>
#include <thread>
#include <vector>

#include "core/error.h"
#include "core/interrupt_cleanup.h"

namespace rowtrace {

namespace fs = std::filesystem;

namespace {

std::string Lower(std::string s) {
  std::transform(s.begin(), s.end(), s.begin(), [](unsigned char c) { return std::tolower(c); });
  return s;
}

// Where a write to `path` goes: through a link to the file it names, so that the link
// stays a link.
std::string WriteTarget(const std::string& path) {
  std::error_code ec;
  if (!fs::is_symlink(path, ec)) return path;
  const fs::path target = fs::canonical(path, ec);
  if (!ec) return target.string();
  fs::path named = fs::read_symlink(path, ec);  // a link to a file not there yet
  if (ec) return path;
  if (named.is_relative()) named = fs::path(path).parent_path() / named;
  return named.string();
}

// Whether `path` is there and is not a plain file (a device such as /dev/null, a pipe):
// such a target is written in place, never replaced.
bool IsSpecialFile(const std::string& path) {
  std::error_code ec;
  const fs::file_status st = fs::status(path, ec);
  return !ec && fs::exists(st) && !fs::is_regular_file(st) && !fs::is_directory(st);
}

// Runs `write(temp_path)`, then renames the result over `path`; removes the temporary file
// if anything fails, or if a signal ends the run first. A special file is written in place.
template <typename WriteFn>
void Atomically(const std::string& path, WriteFn write) {
  const std::string target = WriteTarget(path);
  if (IsSpecialFile(target)) {
    write(target);
    return;
  }
  const std::string tmp = TempPathFor(target);
  RemovedIfInterrupted guard(tmp);
  try {
    write(tmp);
  } catch (...) {
    std::error_code ec;
    fs::remove(tmp, ec);
    throw;
  }
  std::error_code ec;
  fs::rename(tmp, target, ec);
  if (ec) {
    fs::remove(tmp, ec);
    throw RuntimeFailure(path + ": cannot write: " + ec.message());
  }
}

struct FileCloser {
  void operator()(FILE* f) const {
    if (f) std::fclose(f);
  }
};
using FilePtr = std::unique_ptr<FILE, FileCloser>;

FilePtr OpenForWrite(const std::string& tmp, const std::string& path) {
  FilePtr f(std::fopen(tmp.c_str(), "wb"));
  if (!f) throw RuntimeFailure(path + ": cannot write: " + std::strerror(errno));
  return f;
}

// When `durable`, the data reach the disk before the rename makes them the file: a crash
// leaves the old file or the new one, never an empty one.
// A special file that cannot sync (EINVAL: a pipe, /dev/null) has nothing to make durable.
void CloseChecked(FilePtr f, const std::string& path, bool durable = true) {
  if (std::fflush(f.get()) != 0 || std::ferror(f.get()) ||
      (durable && ::fsync(::fileno(f.get())) != 0 && errno != EINVAL) ||
      std::fclose(f.release()) != 0)
    throw RuntimeFailure(path + ": cannot write: " + std::strerror(errno));
}

void Put(FILE* f, const void* bytes, size_t size) { std::fwrite(bytes, 1, size, f); }

// A frame's pixels, whichever holds the linear rows: the frame itself, or an Image
// written on its own.
struct Pixels {
  const FramePixels& frame;
  const Image& linear;
  bool durable = true;  // see CloseChecked

  // Band `band` as 8-bit rows, from the form it has.
  const uint8_t* Display(int band, std::vector<uint8_t>* scratch) const {
    const int y0 = frame.FirstRow(band), rows = frame.RowsIn(band);
    if (frame.Has(band, kBandDisplay)) return frame.DisplayRow(y0);
    if (!frame.Has(band, kBandLinear))
      throw RuntimeFailure("band " + std::to_string(band) + " has no pixels");
    scratch->resize(static_cast<size_t>(rows) * frame.width * 3);
    EncodeDisplay8(linear.row(y0), static_cast<size_t>(rows) * frame.width, scratch->data());
    return scratch->data();
  }
};

// Segments the frame lacks, made on every core: each is a pure function of its rows, so
// the bytes do not depend on which thread makes them.
std::vector<PngSegment> MissingSegments(const Pixels& pixels) {
  const FramePixels& frame = pixels.frame;
  std::vector<PngSegment> made(static_cast<size_t>(frame.bands()));
  std::vector<int> missing;
  for (int b = 0; b < frame.bands(); ++b)
    if (!frame.Has(b, kBandPng)) missing.push_back(b);
  if (missing.empty()) return made;
  const int threads = static_cast<int>(
      std::min<size_t>(std::max(1u, std::thread::hardware_concurrency()), missing.size()));
  std::atomic<size_t> next{0};
  std::exception_ptr failure;
  std::mutex failure_mutex;
  auto work = [&] {
    std::vector<uint8_t> scratch;
    try {
      for (size_t i; (i = next++) < missing.size();) {
        const int b = missing[i];
        made[b] = EncodePngSegment(pixels.Display(b, &scratch), frame.width, frame.RowsIn(b));
      }
    } catch (...) {
      std::lock_guard<std::mutex> lock(failure_mutex);
      failure = std::current_exception();
    }
  };
  std::vector<std::thread> pool;
  for (int t = 1; t < threads; ++t) pool.emplace_back(work);
  work();
  for (std::thread& t : pool) t.join();
  if (failure) std::rethrow_exception(failure);
  return made;
}

void PutChunk(FILE* f, const char* type, const std::string& data) {
  uint8_t length[4];
  for (int i = 0; i < 4; ++i) length[i] = static_cast<uint8_t>(data.size() >> (24 - 8 * i));
  Put(f, length, 4);
  Put(f, type, 4);
  Put(f, data.data(), data.size());
  const uint32_t crc = Crc32(data.data(), data.size(), Crc32(type, 4));
  uint8_t crc_bytes[4];
  for (int i = 0; i < 4; ++i) crc_bytes[i] = static_cast<uint8_t>(crc >> (24 - 8 * i));
  Put(f, crc_bytes, 4);
}

std::string BigEndian32(uint32_t v) {
  std::string s(4, '\0');
  for (int i = 0; i < 4; ++i) s[i] = static_cast<char>(v >> (24 - 8 * i));
  return s;
}

// The file is written by hand around the segments: signature, IHDR, the sRGB chunk with
// its gAMA and cHRM fallbacks, IDAT chunks of whole segments, IEND.
void WritePng(const std::string& tmp, const std::string& path, const Pixels& pixels) {
  const FramePixels& frame = pixels.frame;
  const std::vector<PngSegment> made = MissingSegments(pixels);
  std::vector<const PngSegment*> segments;
  for (int b = 0; b < frame.bands(); ++b)
    segments.push_back(frame.Has(b, kBandPng) ? &frame.segments[b] : &made[b]);
  const PngStreamPieces ends = PngStreamEnds(segments);

  FilePtr f = OpenForWrite(tmp, path);
  if (frame.width < 1 || frame.height < 1)
    throw RuntimeFailure(path + ": PNG cannot hold an image of " + std::to_string(frame.width) +
                         "x" + std::to_string(frame.height) + " pixels");
  Put(f.get(), "\x89PNG\r\n\x1a\n", 8);
  PutChunk(f.get(), "IHDR",
           BigEndian32(frame.width) + BigEndian32(frame.height) +
               std::string("\x08\x02\x00\x00\x00", 5));
  PutChunk(f.get(), "sRGB", std::string(1, '\0'));  // perceptual intent
  PutChunk(f.get(), "gAMA", BigEndian32(45455));
  std::string chrm;
  for (uint32_t v : {31270u, 32900u, 64000u, 33000u, 30000u, 60000u, 15000u, 6000u})
    chrm += BigEndian32(v);
  PutChunk(f.get(), "cHRM", chrm);

  // IDAT chunks of about 1 MiB: the CRC of each is combined from its pieces' CRCs.
  constexpr size_t kChunkBytes = 1 << 20;
  size_t i = 0;
  bool head_done = false;
  while (i < segments.size() || !head_done) {
    std::vector<const std::string*> parts;
    uint32_t crc = Crc32("IDAT", 4);
    uint64_t length = 0;
    if (!head_done) {
      parts.push_back(&ends.head);
      crc = Crc32Combine(crc, ends.head_crc, ends.head.size());
      length += ends.head.size();
      head_done = true;
    }
    while (i < segments.size() &&
           (length == 0 || length + segments[i]->deflated.size() <= kChunkBytes)) {
      parts.push_back(&segments[i]->deflated);
      crc = Crc32Combine(crc, segments[i]->crc, segments[i]->deflated.size());
      length += segments[i]->deflated.size();
      ++i;
    }
    if (i == segments.size()) {
      parts.push_back(&ends.tail);
      crc = Crc32Combine(crc, ends.tail_crc, ends.tail.size());
      length += ends.tail.size();
    }
    const std::string length_bytes = BigEndian32(static_cast<uint32_t>(length));
    Put(f.get(), length_bytes.data(), 4);
    Put(f.get(), "IDAT", 4);
    for (const std::string* part : parts) Put(f.get(), part->data(), part->size());
    const std::string crc_bytes = BigEndian32(crc);
    Put(f.get(), crc_bytes.data(), 4);
  }
  PutChunk(f.get(), "IEND", std::string());
  CloseChecked(std::move(f), path, pixels.durable);
}

void WritePpm(const std::string& tmp, const std::string& path, const Pixels& pixels) {
  const FramePixels& frame = pixels.frame;
  FilePtr f = OpenForWrite(tmp, path);
  std::fprintf(f.get(), "P6\n%d %d\n255\n", frame.width, frame.height);
  std::vector<uint8_t> scratch;
  for (int b = 0; b < frame.bands(); ++b)
    Put(f.get(), pixels.Display(b, &scratch),
        static_cast<size_t>(frame.RowsIn(b)) * frame.width * 3);
  CloseChecked(std::move(f), path, pixels.durable);
}

void WritePfm(const std::string& tmp, const std::string& path, const Image& image, bool durable) {
  FilePtr f = OpenForWrite(tmp, path);
  // Negative scale: little-endian floats. PFM stores the bottom row first.
  std::fprintf(f.get(), "PF\n%d %d\n-1.0\n", image.width(), image.height());
  for (int y = image.height() - 1; y >= 0; --y)
    std::fwrite(image.row(y), sizeof(RGB), static_cast<size_t>(image.width()), f.get());
  CloseChecked(std::move(f), path, durable);
}

void WriteExr(const std::string& tmp, const std::string& path, const Image& image) {
  try {
    Imf::Header header(image.width(), image.height());
    header.channels().insert("R", Imf::Channel(Imf::FLOAT));
    header.channels().insert("G", Imf::Channel(Imf::FLOAT));
    header.channels().insert("B", Imf::Channel(Imf::FLOAT));
    header.compression() = Imf::ZIP_COMPRESSION;
    // OpenEXR compresses its line blocks on this many threads.
    static const bool threads_set = [] {
      Imf::setGlobalThreadCount(
          static_cast<int>(std::max(1u, std::thread::hardware_concurrency())));
      return true;
    }();
    (void)threads_set;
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

[[noreturn]] void PngFailed(png_structp png, png_const_charp message) {
  char* said = static_cast<char*>(png_get_error_ptr(png));
  std::snprintf(said, 200, "%s", message);
  png_longjmp(png, 1);
}

void PngWarned(png_structp, png_const_charp) {}

Image ReadPng(const std::string& path) {
  FILE* raw = std::fopen(path.c_str(), "rb");
  if (!raw) throw InputError(path + ": cannot open: " + std::strerror(errno));
  FilePtr f(raw);
  // libpng's words go into the one error line, not to stderr on their own.
  char said[200] = "";
  png_structp png = png_create_read_struct(PNG_LIBPNG_VER_STRING, said, PngFailed, PngWarned);
  png_infop info = png ? png_create_info_struct(png) : nullptr;
  if (!png || !info) {
    png_destroy_read_struct(&png, &info, nullptr);
    throw InputError(path + ": cannot start the PNG decoder");
  }
  Image image;
  std::vector<uint8_t> row;
  if (setjmp(png_jmpbuf(png))) {
    png_destroy_read_struct(&png, &info, nullptr);
    throw InputError(path + ": not a valid PNG file" +
                     (said[0] ? std::string(" (libpng: ") + said + ")" : std::string()));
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
  if (h.magic != "P6" || h.scale != 255)
    throw InputError(path + ": only 8-bit binary PPM (P6) is read");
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
  if (!std::isfinite(h.scale) || h.scale == 0)
    throw InputError(path + ": PFM scale must be a non-zero number (negative: little-endian)");
  if (h.scale > 0) throw InputError(path + ": big-endian PFM is not supported");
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
                 (static_cast<long>(dw.min.x) + static_cast<long>(dw.min.y) * w) *
                     static_cast<long>(sizeof(RGB));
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

std::string TempPathFor(const std::string& path) {
  return path + ".tmp." + std::to_string(::getpid());
}

void CheckOutputPath(const std::string& path) {
  if (path.empty()) throw UsageError("output path is empty");
  fs::path p(path);
  const fs::path dir = p.has_parent_path() ? p.parent_path() : fs::path(".");
  std::error_code ec;
  if (!fs::is_directory(dir, ec))
    throw UsageError(path + ": folder '" + dir.string() + "' does not exist");
  if (fs::is_directory(p, ec)) throw UsageError(path + ": is a folder");
  const std::string target = WriteTarget(path);
  if (IsSpecialFile(target)) {  // written in place: the file itself must take writes
    if (::access(target.c_str(), W_OK) != 0)
      throw UsageError(path + ": not writable: " + std::strerror(errno));
    return;
  }
  const fs::path target_dir =
      fs::path(target).has_parent_path() ? fs::path(target).parent_path() : fs::path(".");
  if (!fs::is_directory(target_dir, ec))
    throw UsageError(path + ": folder '" + target_dir.string() + "' does not exist");
  if (::access(target_dir.c_str(), W_OK) != 0)
    throw UsageError(path + ": folder '" + target_dir.string() + "' is not writable");
}

namespace {

// Rows of a plain image go into PNG segments of this many rows.
constexpr int kPlainImageSegmentRows = 8;

void WritePixels(const std::string& path, const Pixels& pixels) {
  const ImageFormat format = FormatFromPath(path);
  CheckOutputPath(path);
  if ((format == ImageFormat::kPfm || format == ImageFormat::kExr) &&
      !pixels.frame.AllHave(kBandLinear))
    throw RuntimeFailure(path +
                         ": a float image needs linear rows, and this frame was gathered as 8-bit");
  Atomically(path, [&](const std::string& tmp) {
    switch (format) {
      case ImageFormat::kPng:
        WritePng(tmp, path, pixels);
        break;
      case ImageFormat::kPpm:
        WritePpm(tmp, path, pixels);
        break;
      case ImageFormat::kPfm:
        WritePfm(tmp, path, pixels.linear, pixels.durable);
        break;
      case ImageFormat::kExr:
        WriteExr(tmp, path, pixels.linear);
        break;
    }
  });
}

}  // namespace

void WriteImage(const std::string& path, const Image& image) {
  FramePixels frame(image.width(), image.height(), kPlainImageSegmentRows);
  for (uint8_t& form : frame.forms) form = kBandLinear;
  WritePixels(path, Pixels{frame, image});
}

void WriteImage(const std::string& path, const FramePixels& frame, bool durable) {
  WritePixels(path, Pixels{frame, frame.linear, durable});
}

void SyncFolder(const std::string& path) {
  const fs::path p(path);
  const std::string dir = p.has_parent_path() ? p.parent_path().string() : ".";
  const int fd = ::open(dir.c_str(), O_RDONLY | O_DIRECTORY);
  const bool ok = fd >= 0 && ::syncfs(fd) == 0;
  const int error = errno;
  if (fd >= 0) ::close(fd);
  if (!ok) throw RuntimeFailure(path + ": cannot write: " + std::strerror(error));
}

BandForm NativeForm(ImageFormat format) {
  switch (format) {
    case ImageFormat::kPng:
      return kBandPng;
    case ImageFormat::kPpm:
      return kBandDisplay;
    case ImageFormat::kPfm:
    case ImageFormat::kExr:
      return kBandLinear;
  }
  return kBandLinear;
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
    case ImageFormat::kPng:
      return ReadPng(path);
    case ImageFormat::kPpm:
      return ReadPpm(path);
    case ImageFormat::kPfm:
      return ReadPfm(path);
    case ImageFormat::kExr:
      return ReadExr(path);
  }
  throw InputError(path + ": unreadable");
}

bool SameFile(const std::string& a, const std::string& b) {
  std::error_code ec;
  const std::string ta = WriteTarget(a), tb = WriteTarget(b);
  const bool there_a = fs::exists(ta, ec), there_b = fs::exists(tb, ec);
  if (there_a != there_b) return false;
  if (there_a) {
    if (IsSpecialFile(ta) || IsSpecialFile(tb)) return false;
    return fs::equivalent(ta, tb, ec) && !ec;
  }
  const fs::path ca = fs::weakly_canonical(fs::absolute(ta), ec);
  const fs::path cb = fs::weakly_canonical(fs::absolute(tb), ec);
  return !ec && ca == cb;
}

void WriteFileAtomically(const std::string& path, const std::string& contents) {
  CheckOutputPath(path);
  Atomically(path, [&](const std::string& tmp) {
    FilePtr f = OpenForWrite(tmp, path);
    std::fwrite(contents.data(), 1, contents.size(), f.get());
    CloseChecked(std::move(f), path);
  });
}

std::string PngLibraryVersion() { return PNG_LIBPNG_VER_STRING; }

}  // namespace rowtrace

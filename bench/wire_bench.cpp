// What a band costs to send, per wire: encoding time per row and bytes per pixel, on
// real frames; the PNG segment at zlib levels 1 and 6; and what rank 0 does at the end,
// joining segments into the file, against encoding the whole image with libpng alone (the
// writer rank 0 used before). One frame is rendered first (--aa 4), then only encoded.
//   build/wire_bench [--scene whitted] [--size 1800x1200]
#include <benchmark/benchmark.h>
#include <png.h>
#include <unistd.h>

#include <cstdio>
#include <cstring>
#include <string>

#include "accel/accel.h"
#include "accel/parallel.h"
#include "cli/render_command.h"
#include "cluster/band_wire.h"
#include "cluster/frame.h"
#include "core/png_segment.h"
#include "image/image_io.h"
#include "interp/interpolator.h"
#include "render/renderer.h"
#include "scene/load_scene.h"

namespace {

using namespace rowtrace;

Image& TheImage() {
  static Image image;
  return image;
}

void EncodeBands(benchmark::State& state, Wire wire) {
  const Image& img = TheImage();
  std::string message;
  uint64_t bytes = 0, rows = 0;
  for (auto _ : state) {
    for (int y = 0; y < img.height(); ++y) {
      message.clear();
      bytes +=
          AppendBand(&message, wire, BandFacts{y, 0, 0, 0}, img.row(y), nullptr, img.width(), 1);
      ++rows;
    }
    benchmark::DoNotOptimize(message.data());
  }
  state.counters["bytes_per_pixel"] =
      static_cast<double>(bytes) / (static_cast<double>(rows) * img.width());
  // Seconds per row, from the rows encoded per second of the benchmark's time.
  state.counters["seconds_per_row"] = benchmark::Counter(
      static_cast<double>(rows), benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
}

void SegmentLevel(benchmark::State& state) {
  const Image& img = TheImage();
  std::vector<uint8_t> display(static_cast<size_t>(img.width()) * 3);
  uint64_t bytes = 0, rows = 0;
  for (auto _ : state) {
    for (int y = 0; y < img.height(); ++y) {
      EncodeDisplay8(img.row(y), img.width(), display.data());
      bytes += EncodePngSegment(display.data(), img.width(), 1, static_cast<int>(state.range(0)))
                   .deflated.size();
      ++rows;
    }
  }
  state.counters["bytes_per_pixel"] =
      static_cast<double>(bytes) / (static_cast<double>(rows) * img.width());
}

std::string TempPng() { return "/tmp/rowtrace-wire-bench-" + std::to_string(::getpid()) + ".png"; }

// Rank 0's end of a frame gathered as PNG segments: join them, write, fsync, rename.
void JoinSegments(benchmark::State& state) {
  const Image& img = TheImage();
  FramePixels frame(img.width(), img.height(), 1);
  frame.Allocate(kBandPng);
  std::vector<uint8_t> scratch;
  for (int b = 0; b < frame.bands(); ++b) StoreBand(b, kBandPng, img.row(b), &frame, &scratch);
  const std::string path = TempPng();
  for (auto _ : state) WriteImage(path, frame);
  std::remove(path.c_str());
}

// The same file from linear rows, every segment made at the end on every core.
void EncodeAtTheEnd(benchmark::State& state) {
  const std::string path = TempPng();
  for (auto _ : state) WriteImage(path, TheImage());
  std::remove(path.c_str());
}

// libpng alone, one thread, zlib level 6, as rank 0 wrote before (no fsync).
void LibpngAlone(benchmark::State& state) {
  const Image& img = TheImage();
  const std::string path = TempPng();
  std::vector<uint8_t> rgb(static_cast<size_t>(img.width()) * img.height() * 3);
  for (auto _ : state) {
    EncodeDisplay8(img.row(0), img.pixels().size(), rgb.data());
    FILE* f = std::fopen(path.c_str(), "wb");
    png_structp png = png_create_write_struct(PNG_LIBPNG_VER_STRING, nullptr, nullptr, nullptr);
    png_infop info = png_create_info_struct(png);
    if (setjmp(png_jmpbuf(png))) {
      state.SkipWithError("libpng failed");
      break;
    }
    png_init_io(png, f);
    png_set_IHDR(png, info, img.width(), img.height(), 8, PNG_COLOR_TYPE_RGB, PNG_INTERLACE_NONE,
                 PNG_COMPRESSION_TYPE_DEFAULT, PNG_FILTER_TYPE_DEFAULT);
    png_set_compression_level(png, 6);
    png_write_info(png, info);
    for (int y = 0; y < img.height(); ++y)
      png_write_row(png, rgb.data() + static_cast<size_t>(y) * img.width() * 3);
    png_write_end(png, info);
    png_destroy_write_struct(&png, &info);
    std::fclose(f);
  }
  std::remove(path.c_str());
}

}  // namespace

int main(int argc, char** argv) {
  std::string scene = "whitted", size = "1800x1200";
  int kept = 1;
  for (int i = 1; i < argc; ++i) {
    if (!std::strcmp(argv[i], "--scene") && i + 1 < argc)
      scene = argv[++i];
    else if (!std::strcmp(argv[i], "--size") && i + 1 < argc)
      size = argv[++i];
    else
      argv[kept++] = argv[i];
  }
  argc = kept;
  {
    SceneFiles files;
    const Scene s = LoadScene(scene, files);
    RenderSettings settings;
    ParseSize(size, &settings.width, &settings.height);
    settings.samples_per_pixel = 4;
    settings.max_depth = s.max_depth;
    const Accel accel(s, Intersector::kAuto);
    FloatModeGuard float_mode;
    const Renderer renderer(s, accel, settings);
    const Interpolator bands(renderer, InterpSettings{});
    RunOptions run;
    run.progress = false;
    TheImage() = RenderFrameLocal(bands, run, 0).pixels.linear;
  }
  for (Wire wire : {Wire::kPng, Wire::kRgb8, Wire::kFloat, Wire::kRaw})
    benchmark::RegisterBenchmark(("encode_" + ToString(wire)).c_str(), [wire](benchmark::State& s) {
      EncodeBands(s, wire);
    })->Unit(benchmark::kMillisecond);
  benchmark::RegisterBenchmark("png_segment_level", SegmentLevel)
      ->Arg(1)
      ->Arg(6)
      ->Unit(benchmark::kMillisecond);
  benchmark::RegisterBenchmark("root_join_segments", JoinSegments)->Unit(benchmark::kMillisecond);
  benchmark::RegisterBenchmark("root_encode_all_cores", EncodeAtTheEnd)
      ->Unit(benchmark::kMillisecond);
  benchmark::RegisterBenchmark("root_libpng_alone", LibpngAlone)->Unit(benchmark::kMillisecond);
  benchmark::Initialize(&argc, argv);
  benchmark::RunSpecifiedBenchmarks();
  return 0;
}

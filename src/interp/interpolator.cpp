#include "interp/interpolator.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <vector>

#include "core/error.h"
#include "core/hash_rng.h"
#include "core/instance_id.h"
#include "interp/similarity.h"

namespace rowtrace {

std::string ToString(InterpMode mode) {
  switch (mode) {
    case InterpMode::kRow:
      return "row";
    case InterpMode::kBisect:
      return "bisect";
    case InterpMode::kBlock:
      return "block";
  }
  return "row";
}
std::string ToString(Similarity s) {
  return s == Similarity::kColor ? "color" : s == Similarity::kObject ? "object" : "surface";
}

// ---- the renderer as a pixel source ----

RendererSource::RendererSource(const Renderer& renderer) : renderer_(renderer) {}

void RendererSource::Trace(int y, const int* xs, int count, PixelResult* out,
                           RayStats* stats) const {
  renderer_.TracePixels(y, xs, count, out, stats);
}

ProbeHit MissedProbe() {
  ProbeHit p;
  p.object = kNoObject;
  p.surface = static_cast<uint32_t>(Mix64(kNoObject));
  return p;
}

namespace {
// What a probe reports for a ray and its first hit. Out of line, so that a probe ray and a
// traced pixel's own first sample give bit-identical answers.
[[gnu::noinline]] ProbeHit ProbeOf(const Scene& scene, const Ray& ray, const Hit& hit) {
  if (!hit.valid()) return MissedProbe();
  ProbeHit p;
  p.object = hit.object;
  const Vec3f pos = ray.org + ray.dir * hit.t;
  const auto parity = static_cast<uint32_t>(scene.materials[hit.material].pigment.CellAt(pos));
  p.surface = SurfaceKey(hit.object, hit.material, parity);
  return p;
}
}  // namespace

void RendererSource::Probe(int y, const int* xs, int count, ProbeHit* out) const {
  // The ray of sample 0, built exactly as Renderer::TracePixels builds it.
  Ray rays[kPacketSize];
  Hit hits[kPacketSize];
  for (int i0 = 0; i0 < count; i0 += kPacketSize) {
    const int n = std::min(kPacketSize, count - i0);
    for (int k = 0; k < n; ++k) rays[k] = renderer_.FirstSampleRay(xs[i0 + k], y);
    renderer_.accel().IntersectPacket(rays, n, hits);
    for (int k = 0; k < n; ++k) out[i0 + k] = ProbeOf(renderer_.scene(), rays[k], hits[k]);
  }
}

Footprint RendererSource::ProbeFootprint(int x0, int y0, int x1, int y1, uint32_t* keys,
                                         int* count) const {
  // The map works out what the film's cones from the eye can meet: of a camera whose rays
  // leave no one eye (orthographic, fisheye, a lens) it knows nothing, and probes are cast.
  if (!renderer_.camera().CentralProjection()) return Footprint::kUnknown;
  std::call_once(map_made_, [&] {
    map_ = std::make_unique<ProbeMap>(renderer_.scene(), renderer_.camera(),
                                      renderer_.settings().width, renderer_.settings().height);
  });
  return map_->Probes(x0, y0, x1, y1, keys, count);
}

void RendererSource::TraceAndProbe(int y, const int* xs, int count, PixelResult* out,
                                   ProbeHit* probes, RayStats* stats, uint64_t*) const {
  // The first sample is the probe's very ray: no probe ray is needed.
  constexpr int kChunk = 64;
  FirstSample first[kChunk];
  for (int i0 = 0; i0 < count; i0 += kChunk) {
    const int n = std::min(kChunk, count - i0);
    renderer_.TracePixels(y, xs + i0, n, out + i0, stats, first);
    for (int i = 0; i < n; ++i)
      probes[i0 + i] = ProbeOf(renderer_.scene(), first[i].ray, first[i].hit);
  }
}

// ---- key columns ----

int KeyCount(int width, int step) {
  return (width - 1) / step + 1 + ((width - 1) % step != 0 ? 1 : 0);
}

int KeyColumns(int width, int step, int* keys) {
  int n = 0;
  for (int x = 0; x < width; x += step) keys[n++] = x;
  if (keys[n - 1] != width - 1) keys[n++] = width - 1;
  return n;
}

// ---- the band ----

namespace {

enum CellState : uint8_t { kUnknown = 0, kKey = 1, kInterp = 2, kRetraced = 3 };

// A run of cells between two known ends: a + stride * i for i = 1..inner.
struct Segment {
  uint32_t a;
  int32_t stride;
  int32_t inner;
  uint32_t b() const { return a + static_cast<uint32_t>(stride * (inner + 1)); }
};

// A block [x0, x1] x [r0, r1] (rows relative to the band's first row) with known borders.
struct Rect {
  int x0, x1, r0, r1;
  bool HasInterior() const { return x1 - x0 > 1 && r1 - r0 > 1; }
};

constexpr int kBatch = 64;

}  // namespace

struct Interpolator::WorkingMemory {
  std::vector<PixelResult> cells;  // grid rows x width
  std::vector<uint8_t> state;
  std::vector<ProbeHit> probe;    // what each cell's probe ray saw
  std::vector<Display8> display;  // ToDisplay8 of each cell's colour, once worked out
  std::vector<uint8_t> display_known;
  std::vector<uint32_t> to_trace, to_probe;
  std::vector<uint32_t> sorted, row_starts;  // scratch of BandJob::SortCells
  std::vector<Segment> segments, seg_candidates, seg_next, seg_splits;
  std::vector<Rect> rects, next_rects, rect_candidates, splits;
  std::vector<int> keys;

  // The closing key row of the last block band this thread rendered, as that band left it:
  // the first row of the band below, which need not work it out again. Every cell of it is
  // a pure function of the row, so a kept row equals a recomputed one bit for bit.
  struct KeptRow {
    uint64_t owner = 0;  // Interpolator::id_; 0: none
    int y = -1;
    std::vector<PixelResult> cells;
    std::vector<uint8_t> state;
    std::vector<ProbeHit> probe;
  } kept;

  void Reset(size_t n) {
    if (cells.size() < n) {
      cells.resize(n);
      state.resize(n);
      probe.resize(n);
      display.resize(n);
      display_known.resize(n);
    }
    std::fill(state.begin(), state.begin() + static_cast<long>(n), kUnknown);
    std::fill(display_known.begin(), display_known.begin() + static_cast<long>(n), 0);
  }

  void KeepRow(uint64_t owner, int y, size_t first_cell, int width) {
    const auto from = static_cast<long>(first_cell), to = from + width;
    kept.owner = owner;
    kept.y = y;
    kept.cells.assign(cells.begin() + from, cells.begin() + to);
    kept.state.assign(state.begin() + from, state.begin() + to);
    kept.probe.assign(probe.begin() + from, probe.begin() + to);
  }

  // Copies the kept row into grid row 0; false when it is not row y of `owner`.
  bool TakeKeptRow(uint64_t owner, int y) {
    if (kept.owner != owner || kept.y != y) return false;
    std::copy(kept.cells.begin(), kept.cells.end(), cells.begin());
    std::copy(kept.state.begin(), kept.state.end(), state.begin());
    std::copy(kept.probe.begin(), kept.probe.end(), probe.begin());
    return true;
  }
};

namespace {

// One band's interpolation over the cells of a scratch grid. Decisions are taken in
// stages; each stage gathers the pixels it must trace or probe and sends them to the
// source row by row, so gaps go to the packet tracer together.
class BandJob {
 public:
  BandJob(const PixelSource& source, const InterpSettings& settings, bool guard, int width, int y0,
          Interpolator::WorkingMemory& s, BandStats* stats)
      : source_(source),
        settings_(settings),
        guard_(guard),
        w_(width),
        y0_(y0),
        s_(s),
        stats_(stats) {}

  uint32_t Cell(int x, int r) const { return static_cast<uint32_t>(r) * w_ + x; }

  void RequestTrace(uint32_t c, CellState why) {
    s_.state[c] = why;
    s_.display_known[c] = 0;
    s_.to_trace.push_back(c);
  }

  void FlushTraces() {
    // Traced cells are ends of later tests; the guard compares probes with theirs, which
    // the trace's own first samples give.
    Flush(s_.to_trace, [&](int y, const int* xs, int n, uint32_t first_cell_of_row) {
      PixelResult out[kBatch];
      if (guard_) {
        ProbeHit probes[kBatch];
        source_.TraceAndProbe(y, xs, n, out, probes, &stats_->rays, &stats_->probe_rays);
        for (int i = 0; i < n; ++i) s_.probe[first_cell_of_row + xs[i]] = probes[i];
      } else {
        source_.Trace(y, xs, n, out, &stats_->rays);
      }
      for (int i = 0; i < n; ++i) s_.cells[first_cell_of_row + xs[i]] = out[i];
    });
  }

  // EndsSimilar of the cells, each cell's display colour worked out once.
  bool Similar(const uint32_t* ends, int count) {
    Display8 d[4];
    for (int i = 0; i < count; ++i) {
      const uint32_t c = ends[i];
      if (!s_.display_known[c]) {
        s_.display[c] = ToDisplay8(s_.cells[c].color);
        s_.display_known[c] = 1;
      }
      d[i] = s_.display[c];
    }
    const PixelResult* e[4];
    for (int i = 0; i < count; ++i) e[i] = &s_.cells[ends[i]];
    return EndsSimilar(d, e, count, settings_);
  }

  void FlushProbes() {
    Flush(s_.to_probe, [&](int y, const int* xs, int n, uint32_t first_cell_of_row) {
      ProbeHit out[kBatch];
      source_.Probe(y, xs, n, out);
      stats_->probe_rays += static_cast<uint64_t>(n);
      for (int i = 0; i < n; ++i) s_.probe[first_cell_of_row + xs[i]] = out[i];
    });
  }

  // Probes of the cells a segment or block would fill, unless the source knows their answer:
  // all miss (the sky), or each hits a surface that one of the ends hits, or misses. Then the
  // cells take a miss, or the probe of their nearest end, and cost no ray.
  enum class Known { kNo, kMiss, kEnds };
  Known Foreknown(int x0, int r0, int x1, int r1, const uint32_t* ends, int n) const {
    uint32_t keys[ProbeMap::kMaxKeys];
    int count;
    switch (source_.ProbeFootprint(x0, y0_ + r0, x1, y0_ + r1, keys, &count)) {
      case Footprint::kAllMiss:
        return Known::kMiss;
      case Footprint::kSurfaces:
        for (int i = 0; i < count; ++i)
          if (std::none_of(ends, ends + n,
                           [&](uint32_t e) { return s_.probe[e].surface == keys[i]; }))
            return Known::kNo;
        return Known::kEnds;
      case Footprint::kUnknown:
        break;
    }
    return Known::kNo;
  }

  void RequestProbes(const Segment& g) {
    const uint32_t first = g.a + g.stride, last = g.a + g.stride * g.inner;
    const uint32_t ends[2] = {g.a, g.b()};
    const Known known =
        Foreknown(static_cast<int>(first % w_), static_cast<int>(first / w_),
                  static_cast<int>(last % w_), static_cast<int>(last / w_), ends, 2);
    for (int i = 1; i <= g.inner; ++i) {
      const uint32_t c = g.a + g.stride * i;
      if (known == Known::kNo)
        s_.to_probe.push_back(c);
      else
        s_.probe[c] =
            known == Known::kMiss ? MissedProbe() : s_.probe[2 * i <= g.inner + 1 ? g.a : g.b()];
    }
  }

  void RequestProbes(const Rect& q) {
    const uint32_t ends[4] = {Cell(q.x0, q.r0), Cell(q.x1, q.r0), Cell(q.x0, q.r1),
                              Cell(q.x1, q.r1)};
    const Known known = Foreknown(q.x0 + 1, q.r0 + 1, q.x1 - 1, q.r1 - 1, ends, 4);
    for (int r = q.r0 + 1; r < q.r1; ++r)
      for (int x = q.x0 + 1; x < q.x1; ++x) {
        const uint32_t c = Cell(x, r);
        if (known == Known::kNo) {
          s_.to_probe.push_back(c);
        } else if (known == Known::kMiss) {
          s_.probe[c] = MissedProbe();
        } else {
          const int nearest =
              (2 * (r - q.r0) > q.r1 - q.r0 ? 2 : 0) + (2 * (x - q.x0) > q.x1 - q.x0 ? 1 : 0);
          s_.probe[c] = s_.probe[ends[nearest]];
        }
      }
  }

  // Segments: interpolate those whose ends are similar (and pass the guard); fail the rest
  // (FailSegment). Under bisect a failed segment's halves are the next level's segments.
  void ProcessSegments(const std::vector<Segment>& segments) {
    const std::vector<Segment>* level = &segments;
    for (;;) {
      s_.seg_candidates.clear();
      s_.seg_splits.clear();
      for (const Segment& g : *level) {
        if (g.inner <= 0) continue;
        const uint32_t ends[2] = {g.a, g.b()};
        if (!Similar(ends, 2)) {
          FailSegment(g);
        } else if (guard_) {
          RequestProbes(g);
          s_.seg_candidates.push_back(g);
        } else {
          FillSegment(g);
        }
      }
      if (guard_) {
        FlushProbes();
        for (const Segment& g : s_.seg_candidates) {
          const uint32_t sa = s_.probe[g.a].surface, sb = s_.probe[g.b()].surface;
          bool ok = true;
          for (int i = 1; i <= g.inner && ok; ++i) {
            const uint32_t o = s_.probe[g.a + g.stride * i].surface;
            ok = o == sa || o == sb;
          }
          if (ok)
            FillSegment(g);
          else
            FailSegment(g);
        }
      }
      FlushTraces();  // whole failed segments, and the middles of split ones
      if (s_.seg_splits.empty()) return;
      s_.seg_next.clear();  // this level is decided: its list may be the next one's
      for (const Segment& g : s_.seg_splits) {
        const int mid = Middle(g);
        s_.seg_next.push_back({g.a, g.stride, mid - 1});
        s_.seg_next.push_back(
            {g.a + static_cast<uint32_t>(g.stride * mid), g.stride, g.inner - mid});
      }
      level = &s_.seg_next;
    }
  }

  // Blocks: bilinear where the corners are similar (and pass the guard); otherwise traced
  // when too small to split, or split in four around a traced centre, level by level.
  void ProcessRects() {
    while (!s_.rects.empty()) {
      s_.next_rects.clear();
      s_.rect_candidates.clear();
      s_.splits.clear();
      for (const Rect& q : s_.rects) {
        if (!q.HasInterior()) continue;
        const uint32_t corners[4] = {Cell(q.x0, q.r0), Cell(q.x1, q.r0), Cell(q.x0, q.r1),
                                     Cell(q.x1, q.r1)};
        if (!Similar(corners, 4)) {
          FailRect(q);
        } else if (guard_) {
          RequestProbes(q);
          s_.rect_candidates.push_back(q);
        } else {
          FillRect(q);
        }
      }
      if (guard_) {
        FlushProbes();
        for (const Rect& q : s_.rect_candidates) {
          const uint32_t c0 = s_.probe[Cell(q.x0, q.r0)].surface,
                         c1 = s_.probe[Cell(q.x1, q.r0)].surface;
          const uint32_t c2 = s_.probe[Cell(q.x0, q.r1)].surface,
                         c3 = s_.probe[Cell(q.x1, q.r1)].surface;
          bool ok = true;
          for (int r = q.r0 + 1; r < q.r1 && ok; ++r)
            for (int x = q.x0 + 1; x < q.x1 && ok; ++x) {
              const uint32_t o = s_.probe[Cell(x, r)].surface;
              ok = o == c0 || o == c1 || o == c2 || o == c3;
            }
          if (ok)
            FillRect(q);
          else
            FailRect(q);
        }
      }
      FlushTraces();  // centres of the split blocks and interiors of small ones
      s_.segments.clear();
      for (const Rect& q : s_.splits) {
        const int mx = (q.x0 + q.x1) / 2, mr = (q.r0 + q.r1) / 2;
        const int32_t w = w_;
        s_.segments.push_back({Cell(mx, q.r0), w, mr - q.r0 - 1});
        s_.segments.push_back({Cell(mx, mr), w, q.r1 - mr - 1});
        s_.segments.push_back({Cell(q.x0, mr), 1, mx - q.x0 - 1});
        s_.segments.push_back({Cell(mx, mr), 1, q.x1 - mx - 1});
        s_.next_rects.push_back({q.x0, mx, q.r0, mr});
        s_.next_rects.push_back({mx, q.x1, q.r0, mr});
        s_.next_rects.push_back({q.x0, mx, mr, q.r1});
        s_.next_rects.push_back({mx, q.x1, mr, q.r1});
      }
      ProcessSegments(s_.segments);
      std::swap(s_.rects, s_.next_rects);
    }
  }

 private:
  // Cells arrive row by row of many blocks, each row in a few ascending runs (those decided
  // at once, then those the probes sent back): a stable pass by row and a merge of each
  // row's runs sort them, where a comparison sort took a tenth of a guarded render.
  void SortCells(std::vector<uint32_t>& cells) {
    if (std::is_sorted(cells.begin(), cells.end())) return;
    const auto w = static_cast<uint32_t>(w_);
    const uint32_t rows = *std::max_element(cells.begin(), cells.end()) / w + 1;
    s_.row_starts.assign(rows + 1, 0);
    for (uint32_t c : cells) ++s_.row_starts[c / w + 1];
    for (uint32_t r = 0; r < rows; ++r) s_.row_starts[r + 1] += s_.row_starts[r];
    s_.sorted.resize(cells.size());
    for (uint32_t c : cells) s_.sorted[s_.row_starts[c / w]++] = c;
    std::swap(cells, s_.sorted);
    auto begin = cells.begin();
    for (uint32_t r = 0; r < rows; ++r) {
      const auto end = cells.begin() + s_.row_starts[r];  // now where row r ends
      for (auto run = std::is_sorted_until(begin, end); run != end;) {
        const auto next = std::is_sorted_until(run, end);
        std::inplace_merge(begin, run, next);
        run = next;
      }
      begin = end;
    }
  }

  template <typename Send>
  void Flush(std::vector<uint32_t>& cells, Send send) {
    SortCells(cells);
    int xs[kBatch];
    size_t i = 0;
    while (i < cells.size()) {
      const uint32_t r = cells[i] / static_cast<uint32_t>(w_);
      const uint32_t row_cell = r * static_cast<uint32_t>(w_);
      int n = 0;
      while (i < cells.size() && cells[i] / static_cast<uint32_t>(w_) == r && n < kBatch)
        xs[n++] = static_cast<int>(cells[i++] - row_cell);
      send(y0_ + static_cast<int>(r), xs, n, row_cell);
    }
    cells.clear();
  }

  // The index (1..inner) of a segment's middle cell.
  static int Middle(const Segment& g) { return (g.inner + 1) / 2; }

  // A failed segment is traced whole, or under bisect, where it has three inner cells or
  // more, at its middle cell, its halves to be tested at the next level.
  void FailSegment(const Segment& g) {
    if (settings_.mode != InterpMode::kBisect || g.inner < 3) {
      for (int i = 1; i <= g.inner; ++i) RequestTrace(g.a + g.stride * i, kRetraced);
      return;
    }
    RequestTrace(g.a + static_cast<uint32_t>(g.stride * Middle(g)), kRetraced);
    s_.seg_splits.push_back(g);
  }

  // What an interpolated cell stands for when it is itself an end of a later test.
  void Blend(PixelResult& out, uint32_t cell, RGB color, const PixelResult& near,
             const PixelResult* const* ends, int count) {
    out.color = color;
    out.object = guard_ ? s_.probe[cell].object : near.object;
    out.material = near.material;
    Vec3f n;
    uint64_t sig = ends[0]->signature;
    for (int i = 0; i < count; ++i) {
      n = n + ends[i]->normal;
      if (ends[i]->signature != sig) sig = kMixedSignature;
    }
    const float len = Length(n);
    out.normal = len > 0 ? n * (1.0f / len) : near.normal;
    out.signature = sig;
    s_.state[cell] = kInterp;
    s_.display_known[cell] = 0;
  }

  void FillSegment(const Segment& g) {
    const PixelResult& a = s_.cells[g.a];
    const PixelResult& b = s_.cells[g.b()];
    const PixelResult* ends[2] = {&a, &b};
    const float inv = 1.0f / static_cast<float>(g.inner + 1);
    for (int i = 1; i <= g.inner; ++i) {
      const uint32_t c = g.a + g.stride * i;
      const float t = static_cast<float>(i) * inv;
      Blend(s_.cells[c], c, Lerp(a.color, b.color, t), 2 * i <= g.inner + 1 ? a : b, ends, 2);
    }
  }

  void Corners(const Rect& q, const PixelResult** corners) const {
    corners[0] = &s_.cells[Cell(q.x0, q.r0)];
    corners[1] = &s_.cells[Cell(q.x1, q.r0)];
    corners[2] = &s_.cells[Cell(q.x0, q.r1)];
    corners[3] = &s_.cells[Cell(q.x1, q.r1)];
  }

  void FillRect(const Rect& q) {
    const PixelResult* c[4];
    Corners(q, c);
    const float iw = 1.0f / static_cast<float>(q.x1 - q.x0);
    const float ih = 1.0f / static_cast<float>(q.r1 - q.r0);
    for (int r = q.r0 + 1; r < q.r1; ++r) {
      const float ty = static_cast<float>(r - q.r0) * ih;
      for (int x = q.x0 + 1; x < q.x1; ++x) {
        const float tx = static_cast<float>(x - q.x0) * iw;
        const RGB top = Lerp(c[0]->color, c[1]->color, tx);
        const RGB bottom = Lerp(c[2]->color, c[3]->color, tx);
        const int nearest = (2 * ty > 1 ? 2 : 0) + (2 * tx > 1 ? 1 : 0);
        const uint32_t cell = Cell(x, r);
        Blend(s_.cells[cell], cell, Lerp(top, bottom, ty), *c[nearest], c, 4);
      }
    }
  }

  void FailRect(const Rect& q) {
    if (q.x1 - q.x0 <= 2 || q.r1 - q.r0 <= 2) {
      for (int r = q.r0 + 1; r < q.r1; ++r)
        for (int x = q.x0 + 1; x < q.x1; ++x) RequestTrace(Cell(x, r), kRetraced);
      return;
    }
    RequestTrace(Cell((q.x0 + q.x1) / 2, (q.r0 + q.r1) / 2), kRetraced);
    s_.splits.push_back(q);
  }

  const PixelSource& source_;
  const InterpSettings& settings_;
  bool guard_;
  int w_, y0_;
  Interpolator::WorkingMemory& s_;
  BandStats* stats_;
};

}  // namespace

Interpolator::Interpolator(const Renderer& renderer, const InterpSettings& settings)
    : Interpolator(std::make_shared<RendererSource>(renderer), renderer.settings().width,
                   renderer.settings().height, settings) {}

Interpolator::Interpolator(std::shared_ptr<const PixelSource> source, int width, int height,
                           const InterpSettings& settings)
    : source_(std::move(source)),
      settings_(settings),
      width_(width),
      height_(height),
      band_height_(settings.mode == InterpMode::kBlock ? settings.step : 1),
      id_(NextInstanceId()) {
  if (settings.step < 1) throw UsageError("the interpolation step must be at least 1");
}

int Interpolator::RowsIn(int band) const {
  return std::min(band_height_, height_ - FirstRow(band));
}

void Interpolator::RenderRowTraced(int y, RGB* pixels, PixelOrigin* origins,
                                   BandStats* stats) const {
  int xs[kBatch];
  PixelResult results[kBatch];
  for (int x0 = 0; x0 < width_; x0 += kBatch) {
    const int n = std::min(kBatch, width_ - x0);
    for (int i = 0; i < n; ++i) xs[i] = x0 + i;
    source_->Trace(y, xs, n, results, &stats->rays);
    for (int i = 0; i < n; ++i) {
      pixels[x0 + i] = results[i].color;
      ++stats->pixels_by_round[results[i].round];
      if (origins) origins[x0 + i] = WithRound(PixelOrigin::kTraced, results[i].round);
    }
  }
  stats->traced_pixels += static_cast<uint64_t>(width_);
}

void Interpolator::RenderBand(int band, RGB* pixels, PixelOrigin* origins, BandStats* stats) const {
  const int y0 = FirstRow(band);
  const int rows = RowsIn(band);
  if (settings_.step == 1) {
    for (int r = 0; r < rows; ++r)
      RenderRowTraced(y0 + r, pixels + static_cast<size_t>(r) * width_,
                      origins ? origins + static_cast<size_t>(r) * width_ : nullptr, stats);
    return;
  }
  Interpolate(band, pixels, origins, stats);
}

void Interpolator::Interpolate(int band, RGB* pixels, PixelOrigin* origins,
                               BandStats* stats) const {
  static thread_local WorkingMemory s;
  const int y0 = FirstRow(band);
  const int rows = RowsIn(band);
  const int k = settings_.step;
  // A block band also needs the key row that closes its blocks from below: the next
  // band's first row, or the image's last row. It works that row out for itself, unless
  // this thread has just rendered the band above and so still holds its own first row.
  const bool block = settings_.mode == InterpMode::kBlock;
  const int last = block ? std::min(y0 + k, height_ - 1) - y0 : 0;
  const int grid_rows = last + 1;
  s.Reset(static_cast<size_t>(grid_rows) * width_);
  s.keys.resize(static_cast<size_t>(KeyCount(width_, k)));
  const int nkeys = KeyColumns(width_, k, s.keys.data());

  BandJob job(*source_, settings_, GuardOn(), width_, y0, s, stats);
  int key_rows[2];
  int n_key_rows = 0;
  if (!(block && s.TakeKeptRow(id_, y0))) key_rows[n_key_rows++] = 0;
  if (last > 0) key_rows[n_key_rows++] = last;
  for (int i = 0; i < n_key_rows; ++i)
    for (int j = 0; j < nkeys; ++j) job.RequestTrace(job.Cell(s.keys[j], key_rows[i]), kKey);
  job.FlushTraces();

  s.segments.clear();
  for (int i = 0; i < n_key_rows; ++i)
    for (int j = 0; j + 1 < nkeys; ++j)
      s.segments.push_back({job.Cell(s.keys[j], key_rows[i]), 1, s.keys[j + 1] - s.keys[j] - 1});
  if (last > 0)
    for (int j = 0; j < nkeys; ++j)
      s.segments.push_back({job.Cell(s.keys[j], 0), static_cast<int32_t>(width_), last - 1});
  job.ProcessSegments(s.segments);

  s.rects.clear();
  if (last > 1)
    for (int j = 0; j + 1 < nkeys; ++j) s.rects.push_back({s.keys[j], s.keys[j + 1], 0, last});
  job.ProcessRects();
  if (block && last > 0) s.KeepRow(id_, y0 + last, static_cast<size_t>(last) * width_, width_);

  for (int r = 0; r < rows; ++r)
    for (int x = 0; x < width_; ++x) {
      const uint32_t c = job.Cell(x, r);
      pixels[static_cast<size_t>(r) * width_ + x] = s.cells[c].color;
      const uint8_t st = s.state[c];
      const int round = st == kInterp ? 0 : s.cells[c].round;
      if (st == kInterp)
        ++stats->interpolated_pixels;
      else
        ++stats->traced_pixels, ++stats->pixels_by_round[round];
      if (origins)
        origins[static_cast<size_t>(r) * width_ + x] = WithRound(
            st == kKey
                ? PixelOrigin::kTraced
                : (st == kInterp ? PixelOrigin::kInterpolated : PixelOrigin::kTracedAfterTest),
            round);
    }
}

}  // namespace rowtrace

// The fast OBJ reader for plain files (see obj_geometry.h). Built with -ffp-contract=off
// (CMakeLists.txt): its number conversion must round exactly as tinyobjloader's does.
#include <sched.h>

#include <atomic>
#include <cmath>
#include <cstring>
#include <thread>

#include "scene/obj_geometry.h"

namespace rowtrace {

namespace {

constexpr size_t kDefaultChunkBytes = size_t{4} << 20;
constexpr size_t kProgressBytes = size_t{1} << 20;
constexpr int kMaxIndexDigits = 9;  // so that every index fits an int
enum IndexKind { kVertex = 0, kNormal = 1, kTexcoord = 2 };

bool IsBlank(char c) { return c == ' ' || c == '\t'; }
bool IsDigit(char c) { return c >= '0' && c <= '9'; }
bool IsLineEnd(char c) { return c == '\n' || c == '\r'; }

// A negative index counts back from the statements before it: resolved once the chunks
// before this one are counted.
struct RelativeIndex {
  size_t corner;
  IndexKind kind;
  int64_t local;  // index from the chunk's first statement of its kind; may be negative
};

// An `o` or `g` statement: the faces after it form a shape of this name.
struct ShapeStart {
  size_t face, corner;
  std::string name;
};

struct Chunk {
  std::vector<float> vertices, normals;
  std::vector<float> colors;  // r g b of the `v x y z r g b` statements, in order
  size_t texcoords = 0;
  std::vector<int32_t> corner_vertex,
      corner_normal;  // corner_normal may stop short: -1 past its end
  std::vector<uint32_t> face_size;
  std::vector<RelativeIndex> relative;
  std::vector<ShapeStart> starts;
  int64_t max_index[3] = {-1, -1, -1};  // largest 0-based positive index, by kind
  bool plain = false;
};

// tinyobjloader's tryParseDouble, for the forms accepted here ([+-]digits[.digits] or
// [+-].digits, then [eE][+-]digits): the same operations in the same order.
bool ParseReal(const char*& p, const char* end, float* out) {
  static const double kPowLut[] = {1.0, 0.1, 0.01, 0.001, 0.0001, 0.00001, 0.000001, 0.0000001};
  const char* c = p;
  char sign = '+';
  if (c < end && (*c == '+' || *c == '-')) sign = *c++;
  double mantissa = 0.0;
  int exponent = 0;
  int digits = 0;
  for (; c < end && IsDigit(*c); ++c, ++digits) {
    mantissa *= 10;
    mantissa += static_cast<int>(*c - '0');
  }
  if (c < end && *c == '.') {
    ++c;
    for (int read = 1; c < end && IsDigit(*c); ++c, ++read, ++digits)
      mantissa += static_cast<int>(*c - '0') * (read < 8 ? kPowLut[read] : std::pow(10.0, -read));
  }
  if (digits == 0) return false;
  if (c < end && (*c == 'e' || *c == 'E')) {
    ++c;
    char exp_sign = '+';
    if (c < end && (*c == '+' || *c == '-')) exp_sign = *c++;
    int read = 0;
    for (; c < end && IsDigit(*c); ++c, ++read) {
      if (exponent > 2147483647 / 10) return false;
      exponent *= 10;
      exponent += static_cast<int>(*c - '0');
    }
    if (read == 0) return false;
    exponent *= (exp_sign == '+' ? 1 : -1);
  }
  if (c < end && !IsBlank(*c) && !IsLineEnd(*c)) return false;
  const double value =
      (sign == '+' ? 1 : -1) *
      (exponent ? std::ldexp(mantissa * std::pow(5.0, exponent), exponent) : mantissa);
  *out = static_cast<float>(value);
  p = c;
  return true;
}

class ChunkParser {
 public:
  ChunkParser(const char* begin, const char* end, Chunk& out,
              const std::function<void(size_t)>& parsed)
      : p_(begin), end_(end), out_(out), parsed_(parsed), reported_(begin) {}

  bool Run() {
    while (p_ < end_) {
      if (!Line()) return false;
      if (p_ < end_) {  // the line break: "\n", "\r\n" or a lone "\r"
        if (*p_ == '\r' && p_ + 1 < end_ && p_[1] == '\n') ++p_;
        ++p_;
      }
      if (static_cast<size_t>(p_ - reported_) >= kProgressBytes) {
        parsed_(static_cast<size_t>(p_ - reported_));
        reported_ = p_;
      }
    }
    parsed_(static_cast<size_t>(p_ - reported_));
    return true;
  }

 private:
  bool At(size_t k, char c) const { return static_cast<size_t>(end_ - p_) > k && p_[k] == c; }
  bool BlankAt(size_t k) const { return static_cast<size_t>(end_ - p_) > k && IsBlank(p_[k]); }
  bool AtLineEnd() const { return p_ == end_ || IsLineEnd(*p_); }
  void SkipBlanks() {
    while (p_ < end_ && IsBlank(*p_)) ++p_;
  }
  void SkipLine() {
    while (p_ < end_ && !IsLineEnd(*p_)) ++p_;
  }

  // One line, up to (not including) its line break. False: not a plain line.
  bool Line() {
    SkipBlanks();
    if (AtLineEnd()) return true;
    if (*p_ == '#') return SkipLine(), true;
    if (At(0, 'v') && BlankAt(1)) return p_ += 2, Vertex();
    if (At(0, 'v') && At(1, 'n') && BlankAt(2)) return p_ += 3, Triple(out_.normals);
    if (At(0, 'v') && At(1, 't') && BlankAt(2)) return ++out_.texcoords, SkipLine(), true;
    if (At(0, 'f') && BlankAt(1)) return p_ += 2, Face();
    if ((At(0, 'o') || At(0, 'g')) && BlankAt(1)) return ShapeName();
    if (At(0, 's') && BlankAt(1)) return SkipLine(), true;
    return false;
  }

  // `v x y z` or `v x y z r g b`.
  bool Vertex() {
    float xyz[3];
    for (float& c : xyz) {
      SkipBlanks();
      if (!ParseReal(p_, end_, &c)) return false;
    }
    SkipBlanks();
    if (!AtLineEnd() && !Triple(out_.colors)) return false;
    out_.vertices.insert(out_.vertices.end(), xyz, xyz + 3);
    return true;
  }

  bool Triple(std::vector<float>& into) {
    float xyz[3];
    for (float& c : xyz) {
      SkipBlanks();
      if (!ParseReal(p_, end_, &c)) return false;
    }
    SkipBlanks();
    if (!AtLineEnd()) return false;
    into.insert(into.end(), xyz, xyz + 3);
    return true;
  }

  // A face index; records it (kVertex, kNormal) or only checks it (kTexcoord).
  bool Index(IndexKind kind, size_t corner, int32_t* out) {
    const bool negative = p_ < end_ && *p_ == '-';
    if (negative) ++p_;
    int64_t value = 0;
    int digits = 0;
    for (; p_ < end_ && IsDigit(*p_); ++p_) {
      if (++digits > kMaxIndexDigits) return false;
      value = value * 10 + (*p_ - '0');
    }
    if (digits == 0 || value == 0) return false;
    if (!negative) {
      out_.max_index[kind] = std::max(out_.max_index[kind], value - 1);
      *out = static_cast<int32_t>(value - 1);
      return true;
    }
    const size_t defined = kind == kVertex   ? out_.vertices.size() / 3
                           : kind == kNormal ? out_.normals.size() / 3
                                             : out_.texcoords;
    out_.relative.push_back({corner, kind, static_cast<int64_t>(defined) - value});
    *out = -1;
    return true;
  }

  // v, v/vt, v//vn or v/vt/vn
  bool Corner() {
    const size_t corner = out_.corner_vertex.size();
    int32_t v = 0, vn = -1, vt = 0;
    bool has_normal = false;
    if (!Index(kVertex, corner, &v)) return false;
    if (At(0, '/')) {
      ++p_;
      if (!At(0, '/') && !Index(kTexcoord, corner, &vt)) return false;
      if (At(0, '/')) {
        ++p_;
        if (!Index(kNormal, corner, &vn)) return false;
        has_normal = true;
      }
    }
    if (!AtLineEnd() && !IsBlank(*p_)) return false;
    out_.corner_vertex.push_back(v);
    if (has_normal) {
      out_.corner_normal.resize(corner, -1);
      out_.corner_normal.push_back(vn);
    }
    return true;
  }

  bool Face() {
    size_t corners = 0;
    while (true) {
      SkipBlanks();
      if (AtLineEnd()) break;
      if (!Corner()) return false;
      ++corners;
    }
    if (corners < 3 || corners > UINT32_MAX) return false;
    out_.face_size.push_back(static_cast<uint32_t>(corners));
    return true;
  }

  // `o NAME` names the shape with the rest of the line as it is; `g A B` with its words
  // joined by single spaces (as tinyobjloader does).
  bool ShapeName() {
    const bool object = *p_ == 'o';
    p_ += 2;
    const char* start = p_;
    SkipLine();
    std::string name;
    if (object) {
      name.assign(start, p_);
    } else {
      for (const char* c = start; c < p_;) {
        while (c < p_ && IsBlank(*c)) ++c;
        const char* word = c;
        while (c < p_ && !IsBlank(*c)) ++c;
        if (c == word) break;
        if (!name.empty()) name += ' ';
        name.append(word, c);
      }
    }
    out_.starts.push_back({out_.face_size.size(), out_.corner_vertex.size(), std::move(name)});
    return true;
  }

  const char* p_;
  const char* end_;
  Chunk& out_;
  const std::function<void(size_t)>& parsed_;
  const char* reported_;
};

// Calls work(i) for every i < count, on as many threads as this process may run on CPUs.
template <typename F>
void ForEachChunk(size_t count, F&& work) {
  cpu_set_t set;
  CPU_ZERO(&set);
  const int cpus = sched_getaffinity(0, sizeof set, &set) == 0 ? CPU_COUNT(&set) : 1;
  const size_t threads = std::min(count, static_cast<size_t>(std::max(1, cpus)));
  std::atomic<size_t> next{0};
  auto run = [&] {
    for (size_t i = next++; i < count; i = next++) work(i);
  };
  std::vector<std::thread> helpers;
  for (size_t t = 1; t < threads; ++t) helpers.emplace_back(run);
  run();
  for (std::thread& h : helpers) h.join();
}

// Chunk boundaries just after a "\n", so that every chunk starts a line.
std::vector<std::string_view> SplitAtLines(std::string_view text, size_t chunk_bytes) {
  std::vector<std::string_view> chunks;
  size_t at = 0;
  while (at < text.size()) {
    size_t end = std::min(text.size(), at + chunk_bytes);
    if (end < text.size()) {
      const size_t nl = text.find('\n', end - 1);
      end = nl == std::string_view::npos ? text.size() : nl + 1;
    }
    chunks.push_back(text.substr(at, end - at));
    at = end;
  }
  return chunks;
}

template <typename T>
void CopyAt(std::vector<T>& into, size_t at, const std::vector<T>& from) {
  std::copy(from.begin(), from.end(), into.begin() + static_cast<std::ptrdiff_t>(at));
}

// Where each chunk's statements start in the whole file.
struct ChunkOffsets {
  size_t vertices = 0, normals = 0, texcoords = 0, corners = 0, faces = 0;
};

std::vector<ChunkOffsets> PrefixCounts(const std::vector<Chunk>& chunks, ChunkOffsets* total) {
  std::vector<ChunkOffsets> at(chunks.size());
  ChunkOffsets sum;
  for (size_t i = 0; i < chunks.size(); ++i) {
    at[i] = sum;
    sum.vertices += chunks[i].vertices.size() / 3;
    sum.normals += chunks[i].normals.size() / 3;
    sum.texcoords += chunks[i].texcoords;
    sum.corners += chunks[i].corner_vertex.size();
    sum.faces += chunks[i].face_size.size();
  }
  *total = sum;
  return at;
}

// Resolves relative indices and checks every index against the file's counts, as the
// checks of the tinyobjloader path would; false where they would object.
bool ResolveIndices(std::vector<Chunk>& chunks, const std::vector<ChunkOffsets>& at,
                    const ChunkOffsets& total) {
  const int64_t counts[3] = {static_cast<int64_t>(total.vertices),
                             static_cast<int64_t>(total.normals),
                             static_cast<int64_t>(total.texcoords)};
  for (size_t i = 0; i < chunks.size(); ++i) {
    Chunk& c = chunks[i];
    for (int kind = 0; kind < 3; ++kind)
      if (c.max_index[kind] >= counts[kind]) return false;
    const int64_t before[3] = {static_cast<int64_t>(at[i].vertices),
                               static_cast<int64_t>(at[i].normals),
                               static_cast<int64_t>(at[i].texcoords)};
    for (const RelativeIndex& r : c.relative) {
      const int64_t index = before[r.kind] + r.local;
      if (index < 0) return false;
      if (r.kind == kVertex) c.corner_vertex[r.corner] = static_cast<int32_t>(index);
      if (r.kind == kNormal) c.corner_normal[r.corner] = static_cast<int32_t>(index);
    }
  }
  return true;
}

std::vector<ObjShape> CollectShapes(const std::vector<Chunk>& chunks,
                                    const std::vector<ChunkOffsets>& at,
                                    const ChunkOffsets& total) {
  std::vector<ObjShape> shapes;
  ObjShape current;
  auto close = [&](size_t face, size_t corner) {
    current.face_count = face - current.first_face;
    current.corner_count = corner - current.first_corner;
    if (current.face_count > 0) shapes.push_back(current);
  };
  for (size_t i = 0; i < chunks.size(); ++i)
    for (const ShapeStart& s : chunks[i].starts) {
      close(at[i].faces + s.face, at[i].corners + s.corner);
      current = ObjShape{s.name, at[i].faces + s.face, 0, at[i].corners + s.corner, 0};
    }
  close(total.faces, total.corners);
  return shapes;
}

ObjGeometry Merge(std::vector<Chunk>& chunks, const std::vector<ChunkOffsets>& at,
                  const ChunkOffsets& total) {
  ObjGeometry g;
  g.vertices.resize(3 * total.vertices);
  g.normals.resize(3 * total.normals);
  g.corner_vertex.resize(total.corners);
  g.face_size.resize(total.faces);
  bool any_normal = false;
  for (const Chunk& c : chunks) any_normal |= !c.corner_normal.empty();
  if (any_normal) g.corner_normal.assign(total.corners, -1);
  g.shapes = CollectShapes(chunks, at, total);
  ForEachChunk(chunks.size(), [&](size_t i) {
    Chunk& c = chunks[i];
    CopyAt(g.vertices, 3 * at[i].vertices, c.vertices);
    CopyAt(g.normals, 3 * at[i].normals, c.normals);
    CopyAt(g.corner_vertex, at[i].corners, c.corner_vertex);
    if (any_normal) CopyAt(g.corner_normal, at[i].corners, c.corner_normal);
    CopyAt(g.face_size, at[i].faces, c.face_size);
    c = Chunk();
  });
  return g;
}

}  // namespace

std::optional<ObjGeometry> ParsePlainObj(std::string_view text, const ParseProgress& progress,
                                         size_t chunk_bytes) {
  if (std::memchr(text.data(), '\0', text.size())) return std::nullopt;
  const std::vector<std::string_view> pieces =
      SplitAtLines(text, chunk_bytes ? chunk_bytes : kDefaultChunkBytes);
  std::vector<Chunk> chunks(pieces.size());
  std::atomic<size_t> parsed{0};
  const std::function<void(size_t)> add = [&](size_t bytes) {
    const size_t now = parsed.fetch_add(bytes, std::memory_order_relaxed) + bytes;
    if (progress) progress(now);
  };
  ForEachChunk(pieces.size(), [&](size_t i) {
    chunks[i].plain =
        ChunkParser(pieces[i].data(), pieces[i].data() + pieces[i].size(), chunks[i], add).Run();
  });
  for (const Chunk& c : chunks)
    if (!c.plain) return std::nullopt;
  ChunkOffsets total;
  const std::vector<ChunkOffsets> at = PrefixCounts(chunks, &total);
  if (total.vertices > INT32_MAX || total.normals > INT32_MAX || total.texcoords > INT32_MAX)
    return std::nullopt;
  if (!ResolveIndices(chunks, at, total)) return std::nullopt;
  // Colours of some vertices only: tinyobjloader drops them, and reads the file.
  size_t colored = 0;
  for (const Chunk& c : chunks) colored += c.colors.size() / 3;
  if (colored != 0 && colored != total.vertices) return std::nullopt;
  std::vector<float> colors;
  if (colored) {
    colors.reserve(3 * colored);
    for (const Chunk& c : chunks) colors.insert(colors.end(), c.colors.begin(), c.colors.end());
  }
  ObjGeometry g = Merge(chunks, at, total);
  g.colors = std::move(colors);
  return g;
}

}  // namespace rowtrace

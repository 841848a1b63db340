#include "scene/scene_wire.h"

#include <cstring>
#include <type_traits>

#include "core/error.h"
#include "core/wire_bytes.h"
#include "scene/scene_fields.h"

namespace rowtrace {

namespace {

constexpr char kMagic[8] = {'R', 'T', 'S', 'C', 'E', 'N', 'E', '2'};

// Writes the fields Fields lists, one by one, but arrays of plain values and structs
// (spheres, vertices) whole, as they lie in memory: a scene of millions of spheres travels
// at the speed of a copy.
struct SceneWriter {
  WireWriter& w;

  template <typename T>
  void Field(const char*, const T& x) {
    if constexpr (std::is_same_v<T, std::string>) {
      w.PutString(x);
    } else if constexpr (IsOptional<T>::value) {
      w.Put(static_cast<uint8_t>(x.has_value()));
      w.Put(x.value_or(typename T::value_type{}));
    } else if constexpr (IsVector<T>::value) {
      using E = typename T::value_type;
      if constexpr (std::is_trivially_copyable_v<E>) {
        w.PutArray(x);
      } else {
        w.Put(static_cast<uint64_t>(x.size()));
        for (const E& e : x) Field("", e);
      }
    } else if constexpr (HasFields<T>) {
      Fields(*this, x);
    } else if constexpr (std::is_same_v<T, bool>) {
      w.Put(static_cast<uint8_t>(x));
    } else {
      w.Put(x);
    }
  }
};

// What a plain struct read whole from an array may not hold: a bool's byte other than 0 or 1
// (what code makes of such a bool, the hash check first, is undefined).
struct BytesChecker {
  const WireReader& r;

  template <typename T>
  void Field(const char*, T& x) {
    if constexpr (std::is_same_v<T, bool>) {
      uint8_t byte;
      std::memcpy(&byte, &x, 1);
      r.Check(byte <= 1);
    } else if constexpr (std::is_enum_v<T>) {
      r.Check(IsNamed(x));
    } else if constexpr (HasFields<T>) {
      Fields(*this, x);
    }
  }
};

struct SceneReader {
  WireReader& r;

  template <typename T>
  void Field(const char*, T& x) {
    if constexpr (std::is_same_v<T, std::string>) {
      x = r.GetString();
    } else if constexpr (IsOptional<T>::value) {
      const uint8_t has = r.Get<uint8_t>();
      r.Check(has <= 1);
      const auto value = r.Get<typename T::value_type>();
      x = has ? std::optional(value) : std::nullopt;
    } else if constexpr (IsVector<T>::value) {
      using E = typename T::value_type;
      if constexpr (std::is_trivially_copyable_v<E>) {
        x = r.GetArray<E>();
        if constexpr (HasFields<E>) {
          BytesChecker check{r};
          for (E& e : x) Fields(check, e);
        }
      } else {
        const uint64_t n = r.Get<uint64_t>();
        r.Check(n <= r.Left());  // every element takes a byte at least
        x.resize(n);
        for (E& e : x) Field("", e);
      }
    } else if constexpr (HasFields<T>) {
      Fields(*this, x);
    } else if constexpr (std::is_same_v<T, bool>) {
      const uint8_t b = r.Get<uint8_t>();
      r.Check(b <= 1);
      x = b != 0;
    } else {
      x = r.Get<T>();
      if constexpr (std::is_enum_v<T>) r.Check(IsNamed(x));
    }
  }
};

}  // namespace

std::string EncodeScene(const Scene& s, uint64_t hash) {
  std::string out(kMagic, sizeof kMagic);
  WireWriter w(&out);
  w.Put(hash);
  SceneWriter writer{w};
  Fields(writer, s);
  return out;
}

Scene DecodeScene(std::string_view bytes, uint64_t* hash) {
  if (bytes.size() < sizeof kMagic || std::memcmp(bytes.data(), kMagic, sizeof kMagic) != 0)
    throw RuntimeFailure("malformed scene message (" + std::to_string(bytes.size()) +
                         " bytes): not a scene");
  WireReader r(bytes.substr(sizeof kMagic), "scene");
  Scene s;
  *hash = r.Get<uint64_t>();
  SceneReader reader{r};
  Fields(reader, s);
  r.End();
  return s;
}

}  // namespace rowtrace

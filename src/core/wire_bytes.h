// Fields in and out of a message, in the host's byte order: the MPI wire (cluster/wire.h)
// and the loaded scene that rank 0 sends (scene/scene_wire.h).
#pragma once

#include <cstdint>
#include <cstring>
#include <string>
#include <string_view>
#include <type_traits>
#include <vector>

#include "core/error.h"

namespace rowtrace {

class WireWriter {
 public:
  WireWriter() : out_(&own_) {}
  // Appends to `out` instead of a string of its own.
  explicit WireWriter(std::string* out) : out_(out) {}
  template <typename T>
  void Put(const T& v) {
    static_assert(std::is_trivially_copyable_v<T>);
    out_->append(reinterpret_cast<const char*>(&v), sizeof v);
  }
  void PutString(const std::string& s) {
    Put(static_cast<uint32_t>(s.size()));
    *out_ += s;
  }
  // An array of plain values: its count, then its bytes.
  template <typename T>
  void PutArray(const std::vector<T>& v) {
    static_assert(std::is_trivially_copyable_v<T>);
    Put(static_cast<uint64_t>(v.size()));
    out_->append(reinterpret_cast<const char*>(v.data()), v.size() * sizeof(T));
  }
  std::string Take() { return std::move(own_); }

 private:
  std::string own_;
  std::string* out_;
};

class WireReader {
 public:
  WireReader(std::string_view bytes, const char* what) : bytes_(bytes), what_(what) {}
  template <typename T>
  T Get() {
    static_assert(std::is_trivially_copyable_v<T>);
    T v;
    Need(sizeof v);
    std::memcpy(&v, bytes_.data() + at_, sizeof v);
    at_ += sizeof v;
    return v;
  }
  // The next `n` bytes, in place.
  const char* GetBytes(size_t n) {
    Need(n);
    const char* p = bytes_.data() + at_;
    at_ += n;
    return p;
  }
  std::string GetString() {
    const uint32_t n = Get<uint32_t>();
    Need(n);
    std::string s(bytes_.substr(at_, n));
    at_ += n;
    return s;
  }
  // What PutArray wrote; a count the rest of the message cannot hold is malformed.
  template <typename T>
  std::vector<T> GetArray() {
    const uint64_t n = Get<uint64_t>();
    if (n > (bytes_.size() - at_) / sizeof(T)) Fail();
    std::vector<T> v(n);
    if (n > 0) std::memcpy(v.data(), GetBytes(n * sizeof(T)), n * sizeof(T));
    return v;
  }
  // Malformed unless `ok`: for what the caller checks in what it got.
  void Check(bool ok) const {
    if (!ok) Fail();
  }
  size_t Left() const { return bytes_.size() - at_; }
  bool AtEnd() const { return at_ == bytes_.size(); }
  size_t Offset() const { return at_; }
  void End() const {
    if (at_ != bytes_.size()) Fail();
  }

 private:
  void Need(size_t n) const {
    if (bytes_.size() - at_ < n) Fail();
  }
  [[noreturn]] void Fail() const {
    throw RuntimeFailure(std::string("malformed ") + what_ + " message (" +
                         std::to_string(bytes_.size()) + " bytes)");
  }
  std::string_view bytes_;
  const char* what_;
  size_t at_ = 0;
};

}  // namespace rowtrace

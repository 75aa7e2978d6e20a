// Fixed-layout bytes for prepared objects that outlive a process (the
// server's disk and Redis tiers): values as this machine lays them out
// (the tiers are one architecture's, and every entry's key and checksum are
// checked before its bytes are read), read back with every size checked.
#pragma once

#include <cmath>
#include <cstdint>
#include <cstring>
#include <optional>
#include <string>
#include <string_view>

#include "fringe/base/grid.h"
#include "fringe/wave/field.h"

namespace fringe {

class ByteWriter {
 public:
  explicit ByteWriter(std::string_view magic) : out_(magic) {}
  template <typename T>
  void Put(const T& v) {
    out_.append(reinterpret_cast<const char*>(&v), sizeof(T));
  }
  void PutGrid(const Grid1D& g) {
    Put(static_cast<std::int32_t>(g.n));
    Put(g.pitch);
    Put(g.origin);
  }
  void PutGrid(const Grid2D& g) {
    PutGrid(g.x);
    PutGrid(g.y);
  }
  // A count, then the values.
  template <typename T>
  void PutArray(const T* v, std::size_t count) {
    Put(static_cast<std::uint64_t>(count));
    out_.append(reinterpret_cast<const char*>(v), count * sizeof(T));
  }
  template <typename Vector>
  void PutVector(const Vector& v) {
    PutArray(v.data(), v.size());
  }
  void PutField(const Field1D& f) {
    PutGrid(f.grid);
    PutVector(f.values);
  }
  void Reserve(std::size_t bytes) { out_.reserve(out_.size() + bytes); }
  std::string Take() { return std::move(out_); }

 private:
  std::string out_;
};

// Reads what a ByteWriter wrote; each Get fails (false) once past the end
// or on a size that disagrees with what follows.
class ByteReader {
 public:
  ByteReader(std::string_view bytes, std::string_view magic)
      : b_(bytes), ok_(bytes.substr(0, magic.size()) == magic), pos_(magic.size()) {}
  bool magic_ok() const { return ok_; }
  template <typename T>
  bool Get(T* v) {
    if (!ok_ || pos_ > b_.size() || b_.size() - pos_ < sizeof(T)) return false;
    std::memcpy(v, b_.data() + pos_, sizeof(T));
    pos_ += sizeof(T);
    return true;
  }
  // A grid of 0..kMaxGridSamples samples with a finite pitch and origin.
  static constexpr std::int32_t kMaxGridSamples = 1 << 26;
  bool GetGrid(Grid1D* g) {
    std::int32_t n = 0;
    return Get(&n) && Get(&g->pitch) && Get(&g->origin) && n >= 0 && n <= kMaxGridSamples &&
           std::isfinite(g->pitch) && std::isfinite(g->origin) && ((g->n = n), true);
  }
  bool GetGrid(Grid2D* g) { return GetGrid(&g->x) && GetGrid(&g->y); }
  // `count` values into `out` (no count before them).
  template <typename T>
  bool GetArray(std::size_t count, T* out) {
    if (!ok_ || (b_.size() - pos_) / sizeof(T) < count) return false;
    std::memcpy(out, b_.data() + pos_, count * sizeof(T));
    pos_ += count * sizeof(T);
    return true;
  }
  // A PutVector's count and values; `expected`, the count it must have.
  template <typename Vector>
  bool GetVector(Vector* v, std::optional<std::uint64_t> expected = std::nullopt) {
    std::uint64_t n = 0;
    if (!Get(&n) || (expected && n != *expected) ||
        (b_.size() - pos_) / sizeof(typename Vector::value_type) < n) {
      return false;
    }
    v->resize(n);
    return GetArray(n, v->data());
  }
  bool GetField(Field1D* f) {
    return GetGrid(&f->grid) && GetVector(&f->values, static_cast<std::uint64_t>(f->grid.n));
  }
  bool AtEnd() const { return ok_ && pos_ == b_.size(); }

 private:
  std::string_view b_;
  bool ok_ = false;
  std::size_t pos_ = 0;
};

}  // namespace fringe

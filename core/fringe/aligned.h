// 64-byte aligned storage for sample arrays, so that every array handed to an
// FFT has the alignment its cached plan was made for (SIMD-safe for AVX-512).
#pragma once

#include <complex>
#include <cstddef>
#include <cstdlib>
#include <new>
#include <vector>

namespace fringe {

using Complex = std::complex<double>;

inline constexpr std::size_t kSampleAlignment = 64;

template <typename T>
struct AlignedAllocator {
  using value_type = T;
  AlignedAllocator() = default;
  template <typename U>
  AlignedAllocator(const AlignedAllocator<U>&) {}  // NOLINT: rebind

  T* allocate(std::size_t n) {
    std::size_t bytes =
        (n * sizeof(T) + kSampleAlignment - 1) / kSampleAlignment * kSampleAlignment;
    void* p = std::aligned_alloc(kSampleAlignment, bytes == 0 ? kSampleAlignment : bytes);
    if (p == nullptr) throw std::bad_alloc();
    return static_cast<T*>(p);
  }
  void deallocate(T* p, std::size_t) { std::free(p); }
  template <typename U>
  bool operator==(const AlignedAllocator<U>&) const {
    return true;
  }
};

template <typename T>
using AlignedVector = std::vector<T, AlignedAllocator<T>>;

}  // namespace fringe

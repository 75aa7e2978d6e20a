// 64-byte aligned storage for sample arrays, so that every array handed to an
// FFT has the alignment its cached plan was made for (SIMD-safe for AVX-512).
#pragma once

#include <complex>
#include <cstddef>
#include <vector>

namespace fringe {

using Complex = std::complex<double>;

inline constexpr std::size_t kSampleAlignment = 64;

// Raw aligned storage. Blocks of 4 MiB and more are 2 MiB aligned and asked
// for transparent huge pages: first-touch page faults otherwise dominate
// large transforms (measured here: 160 ms to fault in 64 MiB, 9 ms with huge
// pages).
void* AllocateSamples(std::size_t bytes);
void FreeSamples(void* p);

template <typename T>
struct AlignedAllocator {
  using value_type = T;
  AlignedAllocator() = default;
  template <typename U>
  AlignedAllocator(const AlignedAllocator<U>&) {}  // NOLINT: rebind

  T* allocate(std::size_t n) { return static_cast<T*>(AllocateSamples(n * sizeof(T))); }
  void deallocate(T* p, std::size_t) { FreeSamples(p); }
  template <typename U>
  bool operator==(const AlignedAllocator<U>&) const {
    return true;
  }
};

template <typename T>
using AlignedVector = std::vector<T, AlignedAllocator<T>>;

}  // namespace fringe

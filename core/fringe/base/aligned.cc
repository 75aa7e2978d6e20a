#include "fringe/base/aligned.h"

#include <cstdlib>
#include <new>

#if defined(__linux__)
#include <sys/mman.h>
#endif

namespace fringe {
namespace {

constexpr std::size_t kHugePage = std::size_t{2} << 20;
constexpr std::size_t kHugeFrom = std::size_t{4} << 20;

std::size_t RoundUp(std::size_t v, std::size_t to) { return (v + to - 1) / to * to; }

}  // namespace

void* AllocateSamples(std::size_t bytes) {
  const bool huge = bytes >= kHugeFrom;
  const std::size_t alignment = huge ? kHugePage : kSampleAlignment;
  const std::size_t size = RoundUp(bytes == 0 ? 1 : bytes, alignment);
  void* p = std::aligned_alloc(alignment, size);
  if (p == nullptr) throw std::bad_alloc();
#if defined(__linux__) && defined(MADV_HUGEPAGE)
  if (huge) madvise(p, size, MADV_HUGEPAGE);  // advisory: failure is harmless
#endif
  return p;
}

void FreeSamples(void* p) { std::free(p); }

}  // namespace fringe

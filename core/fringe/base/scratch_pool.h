// Large sample buffers kept between renders, bounded in bytes: a repeated
// render of one size reuses its pages (no first-touch page faults), and a
// server's memory stays within the bound however many threads render. It
// replaces per-thread scratch (thread_local), which had kept one window per
// gRPC thread for the process's life: a server reached 1.0-1.5 GB after a
// few rounds of the examples with its cache cleared.
//
// A ScratchBuffer is a lease: taken from the pool (the smallest idle buffer
// that holds the size and is at most twice it, else a new one) and given back when it goes out of
// scope; the pool keeps what it is given back while its idle buffers stay
// within the bound (SetScratchPoolBytes), dropping the least recently
// returned first. The contents of a taken buffer are unspecified.
#pragma once

#include <cstddef>
#include <vector>

#include "fringe/base/aligned.h"

namespace fringe {

class ScratchBuffer {
 public:
  explicit ScratchBuffer(std::size_t n);  // from the shared pool: n samples
  ~ScratchBuffer();
  ScratchBuffer(ScratchBuffer&&) noexcept = default;
  ScratchBuffer& operator=(ScratchBuffer&&) = delete;
  ScratchBuffer(const ScratchBuffer&) = delete;
  ScratchBuffer& operator=(const ScratchBuffer&) = delete;

  AlignedVector<Complex>& vector() { return samples_; }
  Complex* data() { return samples_.data(); }
  std::size_t size() const { return samples_.size(); }

 private:
  AlignedVector<Complex> samples_;
};

// An image's large buffers, reused across renders from the same pool and
// bound (buffers of 1 MiB and more; smaller ones are allocated and freed as
// usual): an n-element vector whose contents are unspecified, and its
// return once done with (a buffer not given back is simply freed). A
// repeated 2048 x 2048 render had spent half its time in memset and
// first-touch page faults of fresh planes and pixels.
std::vector<double> TakeDoubles(std::size_t n);
std::vector<float> TakeFloats(std::size_t n);
void GiveBack(std::vector<double>&& v);
void GiveBack(std::vector<float>&& v);

// The bound on idle bytes the pool keeps (default 256 MiB; 0: keep none).
void SetScratchPoolBytes(std::size_t bytes);

// A rendering process's memory (a server's, a bench's): blocks
// of 4 MiB and more are mapped and unmapped whole (glibc otherwise raises
// its mmap threshold after the first large free, and windows of tens of MB
// then fragment the heap for good: a server's RSS had grown 0.7 -> 1.0 GB
// over three rounds of the examples with its cache cleared), smaller ones
// come from the heap, which keeps up to 8 MiB of freed memory an arena; the
// scratch pool keeps `scratch_bytes`. Process-wide
// (glibc's mallopt): call it once, first thing in main. A repeated 1D
// render of a 25k-sample window took 8.5 ms under glibc's defaults, most
// of it faulting in fresh pages, and 2.1 ms under this.
void ConfigureRenderMemory(std::size_t scratch_bytes = std::size_t{256} << 20);
// Idle bytes held now (for tests and metrics).
std::size_t ScratchPoolIdleBytes();

}  // namespace fringe

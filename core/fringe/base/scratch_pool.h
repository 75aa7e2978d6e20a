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

// The bound on idle bytes the pool keeps (default 256 MiB; 0: keep none).
void SetScratchPoolBytes(std::size_t bytes);
// Idle bytes held now (for tests and metrics).
std::size_t ScratchPoolIdleBytes();

}  // namespace fringe

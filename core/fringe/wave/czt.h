// The chirp-z transform (Bluestein): a DFT evaluated on an arbitrary, evenly
// spaced set of frequencies, in O((n + m) log(n + m)). It is how the solvers
// put their output on the scene's sensor grid exactly (trigonometric, not
// nearest-neighbour, resampling) whatever its pitch and offset.
//
//   y_j = sum_{k=0}^{n-1} x_k exp(sign i 2 pi (alpha + beta j) k),  j = 0..m-1
//
// For samples at t_k = t0 + k dt and frequencies f_j = f0 + j df, pass
// alpha = f0 dt and beta = df dt, and multiply by exp(sign i 2 pi f_j t0).
#pragma once

#include "fringe/base/aligned.h"

namespace fringe {

class ChirpZ {
 public:
  // sign = -1 for a forward (exp(-i...)) transform, +1 for an inverse one.
  ChirpZ(int n, int m, double alpha, double beta, int sign);

  int input_size() const { return n_; }
  int output_size() const { return m_; }
  // out[0..m) from in[0..n). Thread-safe (scratch is per call).
  void Apply(const Complex* in, Complex* out) const;
  // Applies to `count` vectors: input k of vector c at in[c * in_dist + k *
  // in_stride], output j at out[c * out_dist + j * out_stride]. Runs on
  // `threads` threads (<= 0: all).
  void ApplyMany(const Complex* in, int in_stride, int in_dist, Complex* out, int out_stride,
                 int out_dist, int count, int threads) const;

 private:
  int n_, m_, size_;
  AlignedVector<Complex> pre_;     // n: exp(s i 2 pi (alpha k + beta k^2 / 2))
  AlignedVector<Complex> kernel_;  // FFT of exp(-s i pi beta l^2), l = -(n-1)..m-1
  AlignedVector<Complex> post_;    // m: exp(s i pi beta j^2) / size
};

}  // namespace fringe

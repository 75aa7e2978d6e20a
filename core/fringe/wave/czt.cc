#include "fringe/wave/czt.h"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "fringe/base/parallel.h"
#include "fringe/base/scratch_pool.h"
#include "fringe/planning/sampling.h"
#include "fringe/wave/fft.h"

namespace fringe {
namespace {

// exp(i 2 pi turns).
// `turns` is already reduced to a small magnitude by the caller.
Complex Turn(double turns) { return std::polar(1.0, 2 * std::numbers::pi * turns); }

double Reduced(double turns) { return turns - std::nearbyint(turns); }

// Phases are taken exactly (sincos of turns reduced by subtracting the
// nearest integer, exact for the double a product rounds to) every kReseed
// values and by recurrence between: a step's factor multiplies in, and for
// the chirp the factor itself steps. Within kReseed steps the products drift
// by at most about kReseed^2 / 2 machine epsilons (1e-13); sincos had been
// most of a small transform's setup (the bench's pi grating by the 1D
// angular spectrum: 0.30 -> 0.23 ms a render).
constexpr int kReseed = 32;

// out[k] = exp(i 2 pi s beta k^2 / 2), k < count.
void Chirp(double beta, double s, int count, Complex* out) {
  const Complex step2 = Turn(s * Reduced(beta));
  for (int k0 = 0; k0 < count; k0 += kReseed) {
    const double kk = k0;
    Complex v = Turn(s * Reduced(0.5 * beta * (kk * kk)));
    Complex step = Turn(s * Reduced(beta * (kk + 0.5)));  // v[k+1] / v[k]
    const int end = std::min(count, k0 + kReseed);
    for (int k = k0; k < end; ++k) {
      out[k] = v;
      v *= step;
      step *= step2;
    }
  }
}

// out[k] *= exp(i 2 pi s alpha k), k < count.
void MultiplyRamp(double alpha, double s, int count, Complex* out) {
  const Complex step = Turn(s * Reduced(alpha));
  for (int k0 = 0; k0 < count; k0 += kReseed) {
    Complex v = Turn(s * Reduced(alpha * k0));
    const int end = std::min(count, k0 + kReseed);
    for (int k = k0; k < end; ++k) {
      out[k] *= v;
      v *= step;
    }
  }
}

}  // namespace

ChirpZ::ChirpZ(int n, int m, double alpha, double beta, int sign)
    : n_(n), m_(m), size_(NextFftSize(n + m - 1)) {
  const double s = sign < 0 ? -1.0 : 1.0;
  // One chirp table serves all three factors: pre_ = chirp * exp(s i 2 pi
  // alpha k), post_ = chirp / size, kernel_ = conj(chirp) at |l|.
  const int reach = std::max(n, m);
  AlignedVector<Complex> chirp(static_cast<std::size_t>(reach));
  Chirp(beta, s, reach, chirp.data());
  pre_.assign(chirp.begin(), chirp.begin() + n);
  post_.resize(static_cast<std::size_t>(m));
  kernel_.assign(static_cast<std::size_t>(size_), Complex(0));
  MultiplyRamp(alpha, s, n, pre_.data());
  const double inv_size = 1.0 / size_;
  for (int j = 0; j < m; ++j)
    post_[static_cast<std::size_t>(j)] = chirp[static_cast<std::size_t>(j)] * inv_size;
  for (int l = -(n - 1); l <= m - 1; ++l) {
    kernel_[static_cast<std::size_t>((l + size_) % size_)] =
        std::conj(chirp[static_cast<std::size_t>(std::abs(l))]);
  }
  FftPlan::Get1D(size_, FftDirection::kForward).Execute(kernel_.data());
}

void ChirpZ::Apply(const Complex* in, Complex* out) const { ApplyMany(in, 1, 0, out, 1, 0, 1, 1); }

void ChirpZ::ApplyMany(const Complex* in, int in_stride, int in_dist, Complex* out, int out_stride,
                       int out_dist, int count, int threads) const {
  const FftPlan& fwd = FftPlan::Get1D(size_, FftDirection::kForward);
  const FftPlan& inv = FftPlan::Get1D(size_, FftDirection::kBackward);
  ParallelFor(count, threads, [&](int begin, int end) {
    ScratchBuffer scratch(static_cast<std::size_t>(size_));  // pooled: no fresh pages a call
    AlignedVector<Complex>& buf = scratch.vector();
    for (int c = begin; c < end; ++c) {
      const Complex* x = in + static_cast<std::ptrdiff_t>(c) * in_dist;
      for (int k = 0; k < n_; ++k) {
        buf[static_cast<std::size_t>(k)] =
            x[static_cast<std::ptrdiff_t>(k) * in_stride] * pre_[static_cast<std::size_t>(k)];
      }
      std::fill(buf.begin() + n_, buf.end(), Complex(0));
      fwd.Execute(buf.data());
      for (int i = 0; i < size_; ++i)
        buf[static_cast<std::size_t>(i)] *= kernel_[static_cast<std::size_t>(i)];
      inv.Execute(buf.data());
      Complex* y = out + static_cast<std::ptrdiff_t>(c) * out_dist;
      for (int j = 0; j < m_; ++j) {
        y[static_cast<std::ptrdiff_t>(j) * out_stride] =
            buf[static_cast<std::size_t>(j)] * post_[static_cast<std::size_t>(j)];
      }
    }
  });
}

}  // namespace fringe

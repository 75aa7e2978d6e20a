#include "fringe/scene/profile.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <numbers>

#include "fringe/scene/cell_average.h"

namespace fringe {
namespace {

constexpr double kTwoPi = 2.0 * std::numbers::pi;

// 8-point Gauss-Legendre on [-1, 1].
constexpr std::array<double, 4> kGaussX = {0.1834346424956498, 0.5255324099163290,
                                           0.7966664774136267, 0.9602898564975363};
constexpr std::array<double, 4> kGaussW = {0.3626837833783620, 0.3137066458778873,
                                           0.2223810344533745, 0.1012285362903763};

class IntervalsProfile final : public Profile1D {
 public:
  explicit IntervalsProfile(std::vector<std::pair<double, double>> iv) : iv_(std::move(iv)) {
    std::sort(iv_.begin(), iv_.end());
  }
  Complex Value(double x, double) const override {
    for (const auto& [lo, hi] : iv_) {
      if (x >= lo && x <= hi) return 1.0;
    }
    return 0.0;
  }
  void Breakpoints(double lo, double hi, std::vector<double>* out) const override {
    for (const auto& [a, b] : iv_) {
      if (a > lo && a < hi) out->push_back(a);
      if (b > lo && b < hi) out->push_back(b);
    }
  }
  bool PiecewiseConstant() const override { return true; }
  double HalfWidth() const override {
    double h = 0;
    for (const auto& [a, b] : iv_) h = std::max({h, std::abs(a), std::abs(b)});
    return h;
  }
  bool IsOpen() const override {
    return iv_.size() == 1 && iv_[0].first == -kUnbounded && iv_[0].second == kUnbounded;
  }

 private:
  std::vector<std::pair<double, double>> iv_;
};

class CellsProfile final : public Profile1D {
 public:
  CellsProfile(Grid1D cells, std::vector<Complex> values)
      : cells_(cells), values_(std::move(values)) {}
  Complex Value(double x, double) const override {
    const std::int64_t i = cells_.NearestIndex(x);
    if (i < 0 || i >= cells_.n) return 0.0;
    return values_[static_cast<std::size_t>(i)];
  }
  void Breakpoints(double lo, double hi, std::vector<double>* out) const override {
    const double edge0 = cells_.origin - 0.5 * cells_.pitch;
    const auto first =
        static_cast<std::int64_t>(std::max(0.0, std::floor((lo - edge0) / cells_.pitch)));
    for (std::int64_t e = first; e <= cells_.n; ++e) {
      const double x = edge0 + static_cast<double>(e) * cells_.pitch;
      if (x >= hi) break;
      if (x > lo) out->push_back(x);
    }
  }
  bool PiecewiseConstant() const override { return true; }
  double HalfWidth() const override {
    return std::max(std::abs(cells_.origin - 0.5 * cells_.pitch),
                    std::abs(cells_.last() + 0.5 * cells_.pitch));
  }

 private:
  Grid1D cells_;
  std::vector<Complex> values_;
};

// Shared periodic machinery: the shape is a function of the phase
// xi = x / period (its fractional part), windowed to |x| <= half_.
class PeriodicProfile : public Profile1D {
 public:
  PeriodicProfile(double period, double half, std::vector<double> inner_breaks)
      : period_(period), half_(half), inner_(std::move(inner_breaks)) {}
  Complex Value(double x, double wavelength) const final {
    if (std::abs(x) > half_) return 0.0;
    const double xi = x / period_;
    return Shape(xi - std::floor(xi), wavelength);
  }
  void Breakpoints(double lo, double hi, std::vector<double>* out) const final {
    if (half_ < kUnbounded) {
      if (-half_ > lo && -half_ < hi) out->push_back(-half_);
    }
    const double a = std::max(lo, -half_), b = std::min(hi, half_);
    if (a < b) {
      for (double k = std::floor(a / period_); k * period_ < b; k += 1.0) {
        for (double f : inner_) {
          const double x = (k + f) * period_;
          if (x > a && x < b) out->push_back(x);
        }
      }
    }
    if (half_ < kUnbounded && half_ > lo && half_ < hi) out->push_back(half_);
  }
  double HalfWidth() const final { return half_; }

 protected:
  // t at fractional phase xi in [0, 1).
  virtual Complex Shape(double xi, double wavelength) const = 0;

 private:
  double period_, half_;
  std::vector<double> inner_;  // breakpoints within one period, as fractions in [0, 1)
};

// Open fraction `duty` centred on xi = 0: [0, duty/2) and [1 - duty/2, 1).
std::vector<double> BinaryBreaks(double duty) { return {0.0, 0.5 * duty, 1.0 - 0.5 * duty}; }
bool InBinaryOpen(double xi, double duty) { return xi < 0.5 * duty || xi >= 1.0 - 0.5 * duty; }

class AmplitudeGratingProfile final : public PeriodicProfile {
 public:
  AmplitudeGratingProfile(const AmplitudeGrating& g, double half)
      : PeriodicProfile(g.period, half,
                        g.profile == AmplitudeProfile::kBinary ? BinaryBreaks(g.duty_cycle)
                                                               : std::vector<double>{0.0}),
        g_(g) {}
  bool PiecewiseConstant() const override { return g_.profile == AmplitudeProfile::kBinary; }

 private:
  Complex Shape(double xi, double) const override {
    if (g_.profile == AmplitudeProfile::kBinary) return InBinaryOpen(xi, g_.duty_cycle) ? 1.0 : 0.0;
    return 0.5 * (1.0 + std::cos(kTwoPi * xi));
  }
  AmplitudeGrating g_;
};

class PhaseGratingProfile final : public PeriodicProfile {
 public:
  PhaseGratingProfile(const PhaseGrating& g, double half)
      : PeriodicProfile(g.period, half,
                        g.profile == PhaseProfile::kBinary ? BinaryBreaks(g.duty_cycle)
                                                           : std::vector<double>{0.0}),
        g_(g) {}
  bool PiecewiseConstant() const override { return g_.profile == PhaseProfile::kBinary; }
  bool DependsOnWavelength() const override { return true; }

 private:
  double PeakPhase(double wavelength) const {
    if (g_.relief_depth > 0)
      return kTwoPi * (g_.refractive_index - 1.0) * g_.relief_depth / wavelength;
    return g_.phase_depth * g_.design_wavelength / wavelength;
  }
  Complex Shape(double xi, double wavelength) const override {
    const double phi_max = PeakPhase(wavelength);
    double phi = 0;
    switch (g_.profile) {
      case PhaseProfile::kBinary:
        phi = InBinaryOpen(xi, g_.duty_cycle) ? phi_max : 0.0;
        break;
      case PhaseProfile::kSinusoidal:
        phi = 0.5 * phi_max * std::cos(kTwoPi * xi);
        break;
      case PhaseProfile::kBlazed:
        phi = phi_max * xi;
        break;
    }
    return std::polar(1.0, phi);
  }
  PhaseGrating g_;
};

}  // namespace

std::unique_ptr<Profile1D> MakeIntervalsProfile(std::vector<std::pair<double, double>> intervals) {
  return std::make_unique<IntervalsProfile>(std::move(intervals));
}

std::unique_ptr<Profile1D> MakeCellsProfile(Grid1D cells, std::vector<Complex> values) {
  return std::make_unique<CellsProfile>(cells, std::move(values));
}

std::unique_ptr<Profile1D> MakeAmplitudeGratingProfile(const AmplitudeGrating& g, double half) {
  return std::make_unique<AmplitudeGratingProfile>(g, half);
}

std::unique_ptr<Profile1D> MakePhaseGratingProfile(const PhaseGrating& g, double half) {
  return std::make_unique<PhaseGratingProfile>(g, half);
}

namespace {

// Fine cells per coarse one: enough that the narrowest feature (the
// smallest gap between breakpoints) spans kCellsPerFeature of them, so what
// the cell averages fold back past Nyquist is weak; at most kMaxSupersample,
// and at most kMaxFineSamples in all.
constexpr double kCellsPerFeature = 8;
constexpr int kMaxSupersample = 16;
constexpr int kMaxFineSamples = 1 << 20;

int SupersampleFactor(const Profile1D& profile, const Grid1D& grid) {
  const double half = profile.HalfWidth();
  std::vector<double> pts{-half};
  profile.Breakpoints(-half, half, &pts);
  pts.push_back(half);
  double gap = 2 * half;
  for (std::size_t i = 0; i + 1 < pts.size(); ++i) {
    if (pts[i + 1] > pts[i]) gap = std::min(gap, pts[i + 1] - pts[i]);
  }
  const double q = std::ceil(kCellsPerFeature * grid.pitch / gap);
  return static_cast<int>(
      std::clamp(q, 1.0, std::min<double>(kMaxSupersample, kMaxFineSamples / grid.n)));
}

// Averages of t over each of grid's cells.
Field1D CellAverages(const Profile1D& profile, const Grid1D& grid, double wavelength) {
  Field1D out(grid);
  const double half_width = profile.HalfWidth();
  const bool constant = profile.PiecewiseConstant();
  std::vector<double> pts;
  for (int i = 0; i < grid.n; ++i) {
    const double c = grid.at(i), lo = c - 0.5 * grid.pitch, hi = c + 0.5 * grid.pitch;
    if (lo > half_width || hi < -half_width) continue;  // outside the support: 0
    pts.clear();
    pts.push_back(lo);
    profile.Breakpoints(lo, hi, &pts);
    pts.push_back(hi);
    Complex sum = 0;
    for (std::size_t j = 0; j + 1 < pts.size(); ++j) {
      const double a = pts[j], b = pts[j + 1];
      if (b <= a) continue;
      const double mid = 0.5 * (a + b), h = 0.5 * (b - a);
      if (constant) {
        sum += profile.Value(mid, wavelength) * (b - a);
        continue;
      }
      Complex piece = 0;
      for (std::size_t g = 0; g < kGaussX.size(); ++g) {
        piece += kGaussW[g] * (profile.Value(mid - h * kGaussX[g], wavelength) +
                               profile.Value(mid + h * kGaussX[g], wavelength));
      }
      sum += piece * h;
    }
    out[i] = sum / grid.pitch;
  }
  return out;
}

}  // namespace

Field1D SampleProfile(const Profile1D& profile, const Grid1D& grid, double wavelength) {
  // A support the grid does not hold (an unbounded grating, an open axis)
  // keeps plain cell averages: band-limiting its cut-off ends would ring.
  const double half = profile.HalfWidth();
  const double reach = std::min(std::abs(grid.first()), std::abs(grid.last()));
  if (!(half < reach) || grid.n < 2) return CellAverages(profile, grid, wavelength);
  const int q = SupersampleFactor(profile, grid);
  const double h = grid.pitch / q;
  const Grid1D fine{grid.n * q, h, grid.origin - 0.5 * grid.pitch + 0.5 * h};
  return BandLimitedFromCellAverages(CellAverages(profile, fine, wavelength), q, grid);
}

}  // namespace fringe

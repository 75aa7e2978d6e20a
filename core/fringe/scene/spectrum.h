// Sampled light spectra: the wavelengths a render visits and their weights.
#pragma once

#include <vector>

#include "fringe/base/status.h"
#include "fringe/scene/colour.h"
#include "fringe/scene/scene.h"

namespace fringe {

inline constexpr double kMinWavelength = 10e-9;   // m
inline constexpr double kMaxWavelength = 100e-6;  // m
inline constexpr int kMaxSpectrumSamples = 1024;

struct Spectrum {
  std::vector<double> wavelengths;  // m, ascending
  std::vector<double> weights;      // relative power per sample, summing to 1

  int size() const { return static_cast<int>(wavelengths.size()); }
};

// One wavelength, 550 nm (the contract's default).
Spectrum DefaultSpectrum();

// Validates desc (errors name the field, e.g. "spectrum.band.count must be
// 1..1024, got 0") and samples it.
StatusOr<Spectrum> MakeSpectrum(const SpectrumDesc& desc);

// Per-sample colour weights: XYZ = sum_i I_i * weights[i] for per-wavelength
// intensities I_i, scaled so that I_i = 1 everywhere (the unobstructed
// illuminant) gives Y = 1.
// Error: FAILED_PRECONDITION when no sample is visible (sum w ybar = 0).
StatusOr<std::vector<XYZ>> ColourWeights(const Spectrum& spectrum);

}  // namespace fringe

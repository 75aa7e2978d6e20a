#include "fringe/scene/spectrum.h"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <string>

#include "fringe/base/format.h"

namespace fringe {
namespace {

Status CheckWavelength(double l, const std::string& field) {
  if (!std::isfinite(l) || l < kMinWavelength || l > kMaxWavelength) {
    return InvalidArgumentError(field + " must be in [" + FormatNumber(kMinWavelength) + ", " +
                                FormatNumber(kMaxWavelength) + "] m, got " + FormatNumber(l));
  }
  return OkStatus();
}

Status Normalise(Spectrum& s, const std::string& field) {
  const double total = std::accumulate(s.weights.begin(), s.weights.end(), 0.0);
  if (!(total > 0) || !std::isfinite(total)) {
    return InvalidArgumentError(field + " has no power: weights must sum to > 0");
  }
  for (double& w : s.weights) w /= total;
  return OkStatus();
}

// Midpoints of `count` equal bins over [min, max], weighted by power * width.
template <typename Power>
StatusOr<Spectrum> SampleRange(double min, double max, int count, const std::string& field,
                               const Power& power) {
  FRINGE_RETURN_IF_ERROR(CheckWavelength(min, field + ".min"));
  FRINGE_RETURN_IF_ERROR(CheckWavelength(max, field + ".max"));
  if (count < 1 || count > kMaxSpectrumSamples) {
    return InvalidArgumentError(field + ".count must be 1..1024, got " + std::to_string(count));
  }
  if (max < min || (max == min && count > 1)) {
    return InvalidArgumentError(field + ".max must be >= min (" + FormatNumber(min) + " m), got " +
                                FormatNumber(max));
  }
  Spectrum s;
  const double step = (max - min) / count;
  for (int i = 0; i < count; ++i) {
    const double l = count == 1 ? 0.5 * (min + max) : min + (i + 0.5) * step;
    s.wavelengths.push_back(l);
    s.weights.push_back(power(l));
  }
  FRINGE_RETURN_IF_ERROR(Normalise(s, field));
  return s;
}

StatusOr<Spectrum> Make(const WavelengthList& d) {
  if (d.wavelengths.empty() || d.wavelengths.size() > kMaxSpectrumSamples) {
    return InvalidArgumentError("spectrum.wavelengths must hold 1..1024 values, got " +
                                std::to_string(d.wavelengths.size()));
  }
  if (!d.weights.empty() && d.weights.size() != d.wavelengths.size()) {
    return InvalidArgumentError("spectrum.weights must be empty or match spectrum.wavelengths (" +
                                std::to_string(d.wavelengths.size()) + " values), got " +
                                std::to_string(d.weights.size()));
  }
  std::vector<std::pair<double, double>> pairs;
  for (std::size_t i = 0; i < d.wavelengths.size(); ++i) {
    FRINGE_RETURN_IF_ERROR(
        CheckWavelength(d.wavelengths[i], "spectrum.wavelengths[" + std::to_string(i) + "]"));
    const double w = d.weights.empty() ? 1.0 : d.weights[i];
    if (!std::isfinite(w) || w < 0) {
      return InvalidArgumentError("spectrum.weights[" + std::to_string(i) + "] must be >= 0, got " +
                                  FormatNumber(w));
    }
    pairs.emplace_back(d.wavelengths[i], w);
  }
  std::sort(pairs.begin(), pairs.end());
  Spectrum s;
  for (const auto& [l, w] : pairs) {
    s.wavelengths.push_back(l);
    s.weights.push_back(w);
  }
  FRINGE_RETURN_IF_ERROR(Normalise(s, "spectrum.weights"));
  return s;
}

StatusOr<Spectrum> Make(const Band& d) {
  return SampleRange(d.min, d.max, d.count, "spectrum.band", [](double) { return 1.0; });
}

StatusOr<Spectrum> Make(const Illuminant& d) {
  return SampleRange(d.min, d.max, d.count, "spectrum.illuminant",
                     [&d](double l) { return IlluminantPower(d.name, l); });
}

StatusOr<Spectrum> Make(const Blackbody& d) {
  if (!std::isfinite(d.temperature) || d.temperature < 100 || d.temperature > 1e5) {
    return InvalidArgumentError("spectrum.blackbody.temperature must be in [100, 100000] K, got " +
                                FormatNumber(d.temperature));
  }
  return SampleRange(d.min, d.max, d.count, "spectrum.blackbody",
                     [&d](double l) { return BlackbodyPower(d.temperature, l); });
}

}  // namespace

Spectrum DefaultSpectrum() { return Spectrum{{550e-9}, {1.0}}; }

StatusOr<Spectrum> MakeSpectrum(const SpectrumDesc& desc) {
  return std::visit([](const auto& d) { return Make(d); }, desc);
}

StatusOr<std::vector<XYZ>> ColourWeights(const Spectrum& spectrum) {
  std::vector<XYZ> out;
  double y_total = 0;
  for (int i = 0; i < spectrum.size(); ++i) {
    const XYZ c = CmfAt(spectrum.wavelengths[static_cast<std::size_t>(i)]);
    const double w = spectrum.weights[static_cast<std::size_t>(i)];
    out.push_back(XYZ{w * c.x, w * c.y, w * c.z});
    y_total += w * c.y;
  }
  if (!(y_total > 0)) {
    return FailedPreconditionError("RGB output needs at least one visible wavelength (360-830 nm)");
  }
  for (XYZ& c : out) c = XYZ{c.x / y_total, c.y / y_total, c.z / y_total};
  return out;
}

}  // namespace fringe

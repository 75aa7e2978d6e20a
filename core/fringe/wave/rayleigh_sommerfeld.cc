#include "fringe/wave/rayleigh_sommerfeld.h"

#include <cmath>
#include <numbers>

#include "fringe/base/format.h"
#include "fringe/base/parallel.h"
#include "fringe/wave/propagation_internal.h"
#include "fringe/wave/special_functions.h"

namespace fringe {

Status CheckDirectTerms(long long terms, const PropagationOptions& options) {
  if (terms > options.max_direct_terms) {
    return ResourceExhaustedError(
        "RAYLEIGH_SOMMERFELD needs " + std::to_string(terms) + " input x output terms, limit " +
        std::to_string(options.max_direct_terms) +
        " (the direct sum's limit); set method to ANGULAR_SPECTRUM or AUTO");
  }
  return OkStatus();
}

namespace {

constexpr double kPi = std::numbers::pi;

void WarnNearField(double z, double pitch, std::vector<Warning>* warnings) {
  if (z < 4 * pitch) {
    warnings->push_back(
        {WarningCode::kUndersampled, "distance " + FormatNumber(z) +
                                         " m is within 4 input samples (" + FormatNumber(pitch) +
                                         " m): the direct sum cannot resolve the kernel there"});
  }
}

}  // namespace

StatusOr<Propagated1D> PropagateRayleighSommerfeld(const Field1D& input, double z, double lambda,
                                                   const Grid1D& sensor,
                                                   const PropagationOptions& options) {
  FRINGE_RETURN_IF_ERROR(internal::ValidateRequest(input.grid, z, lambda, sensor));
  std::vector<int> nonzero;
  for (int i = 0; i < input.grid.n; ++i) {
    if (input[i] != Complex(0)) nonzero.push_back(i);
  }
  FRINGE_RETURN_IF_ERROR(
      CheckDirectTerms(static_cast<long long>(nonzero.size()) * sensor.n, options));
  Propagated1D out;
  out.sampling.form = "direct summation (cylindrical waves)";
  out.sampling.window_x = input.grid.n;
  internal::Diagnose(internal::SupportOf(input), input.grid.pitch, internal::SpanOf(sensor), z,
                     lambda, "x", &out.sampling, &out.warnings);
  WarnNearField(z, input.grid.pitch, &out.warnings);
  out.field = Field1D(sensor);
  const double k = 2 * kPi / lambda;
  const Complex pre = Complex(0, 0.5 * k * z) * input.grid.pitch;
  ParallelFor(sensor.n, options.threads, [&](int begin, int end) {
    for (int j = begin; j < end; ++j) {
      const double x = sensor.at(j);
      Complex sum = 0;
      for (int i : nonzero) {
        const double rho = std::hypot(x - input.grid.at(i), z);
        sum += input[i] * HankelH1Order1(k * rho) / rho;
      }
      out.field[j] = pre * sum;
    }
  });
  return out;
}

StatusOr<Propagated2D> PropagateRayleighSommerfeld(const Field2D& input, double z, double lambda,
                                                   const Grid2D& sensor,
                                                   const PropagationOptions& options) {
  FRINGE_RETURN_IF_ERROR(internal::ValidateRequest(input.grid.x, z, lambda, sensor.x));
  FRINGE_RETURN_IF_ERROR(internal::ValidateRequest(input.grid.y, z, lambda, sensor.y));
  struct Sample {
    double x, y;
    Complex value;
  };
  std::vector<Sample> nonzero;
  for (int iy = 0; iy < input.grid.y.n; ++iy)
    for (int ix = 0; ix < input.grid.x.n; ++ix)
      if (input.at(ix, iy) != Complex(0))
        nonzero.push_back({input.grid.x.at(ix), input.grid.y.at(iy), input.at(ix, iy)});
  FRINGE_RETURN_IF_ERROR(
      CheckDirectTerms(static_cast<long long>(nonzero.size()) * sensor.size(), options));
  Propagated2D out;
  out.sampling.form = "direct summation (spherical waves)";
  out.sampling.window_x = input.grid.x.n;
  out.sampling.window_y = input.grid.y.n;
  internal::Diagnose(internal::SupportAlongX(input), input.grid.x.pitch, internal::SpanOf(sensor.x),
                     z, lambda, "x", &out.sampling, &out.warnings);
  internal::Diagnose(internal::SupportAlongY(input), input.grid.y.pitch, internal::SpanOf(sensor.y),
                     z, lambda, "y", &out.sampling, &out.warnings);
  WarnNearField(z, std::max(input.grid.x.pitch, input.grid.y.pitch), &out.warnings);
  out.field = Field2D(sensor);
  const double k = 2 * kPi / lambda, cell = input.grid.x.pitch * input.grid.y.pitch;
  const int mx = sensor.x.n;
  ParallelFor(static_cast<int>(sensor.size()), options.threads, [&](int begin, int end) {
    for (int p = begin; p < end; ++p) {
      const double x = sensor.x.at(p % mx), y = sensor.y.at(p / mx);
      Complex sum = 0;
      for (const Sample& s : nonzero) {
        const double dx = x - s.x, dy = y - s.y;
        const double r2 = dx * dx + dy * dy + z * z, r = std::sqrt(r2);
        const double phase = k * r;
        // (z / r^2) (1 / (2 pi r) - i / lambda) exp(i k r)
        const Complex kernel = Complex(1 / (2 * kPi * r), -1 / lambda) * (z / r2);
        sum += s.value * kernel * Complex(std::cos(phase), std::sin(phase));
      }
      out.field.values[static_cast<std::size_t>(p)] = sum * cell;
    }
  });
  return out;
}

}  // namespace fringe

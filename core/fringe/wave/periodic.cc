#include "fringe/wave/periodic.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <optional>
#include <string>

#include "fringe/base/aligned.h"
#include "fringe/base/format.h"
#include "fringe/base/parallel.h"
#include "fringe/planning/sampling.h"
#include "fringe/wave/czt.h"
#include "fringe/wave/fft.h"

namespace fringe {
namespace {

constexpr double kPi = std::numbers::pi;
constexpr int kSamplesPerOrder = 64;
constexpr int kMaxWdfOrders = 8192;

// The orders k in [lo, hi] of t, from m cell averages over one period
// centred on x = 0: c_k = FFT_k / m, shifted to the cells' centres, divided
// by the cells' sinc (cell averages multiply the spectrum by it).
std::vector<Complex> Coefficients(const Transmittance& t, double period, double lambda, int m,
                                  int lo, int hi, double* mean_power = nullptr) {
  const Grid1D one{m, period / m, -0.5 * period + 0.5 * period / m};
  const Field1D s = SampleX(t, one, lambda);
  if (mean_power != nullptr) {
    *mean_power = 0;
    for (const Complex& v : s.values) *mean_power += std::norm(v) / m;
  }
  AlignedVector<Complex> a(s.values.begin(), s.values.end());
  FftPlan::Get1D(m, FftDirection::kForward).Execute(a.data());
  std::vector<Complex> c;
  c.reserve(static_cast<std::size_t>(hi - lo + 1));
  for (int k = lo; k <= hi; ++k) {
    const int bin = ((k % m) + m) % m;
    const double x = kPi * k / m;
    const double gain = (k == 0 ? 1.0 : x / std::sin(x)) / m;
    c.push_back(a[static_cast<std::size_t>(bin)] * std::polar(gain, kPi * k * (1.0 - 1.0 / m)));
  }
  return c;
}

// sum_k d_k z^k at z = exp(2 pi i x / period), k from lo, by Horner.
Complex OrderSum(const std::vector<Complex>& d, int lo, double x, double period) {
  const Complex z = std::polar(1.0, 2 * kPi * x / period);
  Complex acc(0);
  for (std::size_t k = d.size(); k-- > 0;) acc = acc * z + d[k];
  return acc * std::polar(1.0, 2 * kPi * lo * x / period);
}

}  // namespace

bool IsUnboundedPeriodic(const Transmittance& t) {
  return !std::isfinite(t.HalfWidthX()) && t.PeriodX() > 0;
}

namespace {

// The orders an unbounded periodic t leaves under a plane wave of direction
// sine `sine_in`: their range, coefficients, and what they carry.
struct Orders {
  int lo = 0, hi = -1;     // order indices k, u_k = u0 + k / period
  std::vector<Complex> c;  // c[k - lo]
  double u0 = 0, period = 0;
  double mean_power = 0;  // |t|^2 over a period: every order's power (Parseval)
  double evanescent = 0;  // the power of the orders past |lambda u| = 1
  PeriodicLine line;  // orders, samples_per_period, max_direction_sine, coefficient_error, warnings
};

StatusOr<Orders> OrdersOf(const Transmittance& t, double sine_in, double lambda, double distance,
                          Method method, int max_samples) {
  if (!IsUnboundedPeriodic(t)) {
    return InvalidArgumentError("grating." + t.KindName() +
                                " is not an unbounded periodic grating (width 0)");
  }
  if (method == Method::kFraunhofer) {
    return InvalidArgumentError(
        "method: FRAUNHOFER has no far-field pattern for an unbounded grating (its orders never "
        "separate from one another): use AUTO, FRESNEL, ANGULAR_SPECTRUM or WDF, or give the "
        "grating a width");
  }
  const double period = t.PeriodX(), u0 = sine_in / lambda;
  const bool exact = method == Method::kAngularSpectrum || method == Method::kRayleighSommerfeld;
  // Propagating orders: |lambda u_k| < 1. The exact methods add the
  // evanescent ones whose decay over `distance` leaves more than 1e-12.
  auto first_beyond = [&](double sine) { return (sine / lambda - u0) * period; };
  double lo_edge = first_beyond(-1), hi_edge = first_beyond(1);
  if (exact) {
    // exp(-2 pi z sqrt(u^2 - 1/lambda^2)) = 1e-12: u^2 = 1/lambda^2 + (ln(1e12) / (2 pi z))^2.
    const double decay = std::log(1e12) / (2 * kPi * distance);
    const double u_max = std::sqrt(1 / (lambda * lambda) + decay * decay);
    lo_edge = (-u_max - u0) * period;
    hi_edge = (u_max - u0) * period;
  }
  // In doubles first: at a tiny distance the exact methods' decaying
  // orders reach past any int.
  const double reach_d = std::ceil(std::max(std::abs(lo_edge), std::abs(hi_edge)));
  const double need_d = std::max(4096.0, kSamplesPerOrder * reach_d);
  if (8 * reach_d > max_samples) {
    return ResourceExhaustedError("an unbounded grating of period " + FormatNumber(period) +
                                  " m has orders up to " + FormatNumber(reach_d) + " at " +
                                  FormatNumber(lambda) + " m and " + FormatNumber(distance) +
                                  " m; their coefficients need " + FormatNumber(8 * reach_d) +
                                  " samples per period, over the limit of " +
                                  std::to_string(max_samples) + " (max-grating-samples)");
  }
  const int lo = static_cast<int>(std::ceil(lo_edge - 1e-9)),
            hi = static_cast<int>(std::floor(hi_edge + 1e-9));
  const int m = std::min(NextFftSize(static_cast<int>(std::min(need_d, 1e9))), max_samples);
  const int orders_total = hi - lo + 1;
  if (method == Method::kWdf && orders_total > kMaxWdfOrders) {
    return ResourceExhaustedError(
        "the WDF of an unbounded grating pairs its orders: " + std::to_string(orders_total) +
        " orders at " + FormatNumber(lambda) + " m, over the WDF's limit of " +
        std::to_string(kMaxWdfOrders) + ": use FRESNEL or ANGULAR_SPECTRUM");
  }
  Orders o;
  o.lo = lo;
  o.hi = hi;
  o.u0 = u0;
  o.period = period;
  PeriodicLine& out = o.line;
  out.samples_per_period = m;
  double& mean_power = o.mean_power;
  o.c = Coefficients(t, period, lambda, m, lo, hi, &mean_power);
  const std::vector<Complex>& c = o.c;
  {
    // Aliasing: the same coefficients from half the samples differ by about
    // twice what folds into these.
    const std::vector<Complex> half = Coefficients(t, period, lambda, m / 2, lo, hi);
    double d = 0, n = 0;
    for (std::size_t k = 0; k < c.size(); ++k) d += std::norm(c[k] - half[k]), n += std::norm(c[k]);
    out.coefficient_error = n > 0 ? 0.5 * std::sqrt(d / n) : 0.0;
  }
  double power = 0, propagating = 0;
  for (int k = lo; k <= hi; ++k) {
    const double p = std::norm(c[static_cast<std::size_t>(k - lo)]);
    power += p;
    if (std::abs(lambda * (u0 + k / period)) < 1) propagating += p;
  }
  // What the orders past |lambda u| = 1 carry: all of t's power less the
  // propagating orders' (cell averages make it a slight underestimate).
  const double evanescent = std::max(0.0, std::max(mean_power, power) - propagating);
  o.evanescent = evanescent;
  for (int k = lo; k <= hi; ++k) {
    const double s = lambda * (u0 + k / period);
    if (std::abs(s) < 1) {
      ++out.orders;
      if (std::norm(c[static_cast<std::size_t>(k - lo)]) > 1e-8 * power) {
        out.max_direction_sine = std::max(out.max_direction_sine, std::abs(s));
      }
    }
  }
  if (!exact && evanescent > 1e-3 * mean_power) {
    out.warnings.push_back(
        {WarningCode::kEvanescentDropped,
         "orders beyond |lambda u| = 1 carry " + FormatNumber(evanescent / mean_power, 2) +
             " of the grating's power and were dropped (they decay within a wavelength); "
             "ANGULAR_SPECTRUM keeps them"});
  }
  return o;
}

}  // namespace

struct PeriodicOrders::Data {
  Orders orders;
  double lambda = 0, nearest = 0;
  Method method = Method::kAngularSpectrum;
  // The orders' sum onto `sensor` as one chirp-z (a sweep's many planes
  // onto one sensor), where prepared.
  Grid1D sensor;
  std::optional<ChirpZ> onto_sensor;
};

StatusOr<PeriodicOrders> PeriodicOrders::Prepare(const Transmittance& t, double sine_in,
                                                 double lambda, double nearest, Method method,
                                                 int max_samples, const Grid1D* sensor) {
  FRINGE_ASSIGN_OR_RETURN(Orders o, OrdersOf(t, sine_in, lambda, nearest, method, max_samples));
  auto data = std::make_shared<Data>();
  if (sensor != nullptr && method != Method::kWdf && o.hi >= o.lo) {
    // sum_k d_k exp(i 2 pi (lo + k) x_j / period) at x_j = x0 + j pitch:
    // |.| is that of the chirp-z with alpha = x0 / period, beta = pitch /
    // period (the order lo's phase has modulus 1).
    data->sensor = *sensor;
    data->onto_sensor.emplace(o.hi - o.lo + 1, sensor->n, sensor->origin / o.period,
                              sensor->pitch / o.period, +1);
  }
  data->orders = std::move(o);
  data->lambda = lambda;
  data->nearest = nearest;
  data->method = method;
  PeriodicOrders out;
  out.data_ = std::move(data);
  return out;
}

int PeriodicOrders::samples_per_period() const { return data_->orders.line.samples_per_period; }

StatusOr<PeriodicLine> PeriodicOrders::Line(double distance, const Grid1D& sensor,
                                            RayMapping mapping) const {
  // (The exact methods' decaying orders were counted at the nearest plane:
  // a superset of what any farther one needs.)
  if (!(distance >= data_->nearest * (1 - 1e-12))) {
    return InvalidArgumentError("distance " + FormatNumber(distance) +
                                " is nearer than the prepared " + FormatNumber(data_->nearest) +
                                " m");
  }
  const Orders& o = data_->orders;
  const double lambda = data_->lambda;
  const Method method = data_->method;
  const int lo = o.lo, hi = o.hi;
  const double period = o.period, u0 = o.u0;
  const std::vector<Complex>& c = o.c;
  const bool exact = method == Method::kAngularSpectrum || method == Method::kRayleighSommerfeld;
  PeriodicLine out = o.line;
  out.intensity.assign(static_cast<std::size_t>(sensor.n), 0.0);
  if (method == Method::kWdf) {
    // Harmonics of the intensity from the pairs of propagating orders.
    auto ray = [&](double u) {
      const double s = lambda * u;
      return mapping == RayMapping::kExact ? s / std::sqrt(1 - s * s) : s;
    };
    std::vector<int> live;
    for (int k = lo; k <= hi; ++k) {
      if (std::abs(lambda * (u0 + k / period)) < 1) live.push_back(k);
    }
    if (live.empty()) return out;
    const int span = live.back() - live.front();
    std::vector<Complex> harmonic(static_cast<std::size_t>(2 * span + 1), Complex(0));
    for (int a : live) {
      for (int b : live) {
        const int h = a - b;
        const double u_bar = u0 + 0.5 * (a + b) / period;
        harmonic[static_cast<std::size_t>(h + span)] +=
            c[static_cast<std::size_t>(a - lo)] * std::conj(c[static_cast<std::size_t>(b - lo)]) *
            std::polar(1.0, -2 * kPi * (h / period) * distance * ray(u_bar));
      }
    }
    for (int j = 0; j < sensor.n; ++j) {
      out.intensity[static_cast<std::size_t>(j)] =
          OrderSum(harmonic, -span, sensor.at(j), period).real();
    }
    return out;
  }
  // Each order's phase over `distance`, less the common 2 pi z / lambda.
  std::vector<Complex> d(c.size());
  for (int k = lo; k <= hi; ++k) {
    const double u = u0 + k / period, s = lambda * u;
    const Complex ck = c[static_cast<std::size_t>(k - lo)];
    Complex phase(0);
    if (exact) {
      phase =
          std::abs(s) < 1
              ? std::polar(1.0, -2 * kPi * distance * u * u * lambda / (1 + std::sqrt(1 - s * s)))
              : std::exp(Complex(-2 * kPi * distance * std::sqrt(u * u - 1 / (lambda * lambda)),
                                 -2 * kPi * distance / lambda));
    } else if (std::abs(s) < 1) {
      phase = std::polar(1.0, -kPi * lambda * distance * u * u);
    }
    d[static_cast<std::size_t>(k - lo)] = ck * phase;
  }
  if (data_->onto_sensor && sensor == data_->sensor) {
    AlignedVector<Complex> in(d.begin(), d.end()), y(static_cast<std::size_t>(sensor.n));
    data_->onto_sensor->Apply(in.data(), y.data());
    for (int j = 0; j < sensor.n; ++j)
      out.intensity[static_cast<std::size_t>(j)] = std::norm(y[static_cast<std::size_t>(j)]);
    return out;
  }
  for (int j = 0; j < sensor.n; ++j) {
    out.intensity[static_cast<std::size_t>(j)] = std::norm(OrderSum(d, lo, sensor.at(j), period));
  }
  return out;
}

StatusOr<PeriodicLine> RenderPeriodicLine(const Transmittance& t, double sine_in, double lambda,
                                          double distance, const Grid1D& sensor, Method method,
                                          RayMapping mapping, int max_samples) {
  FRINGE_ASSIGN_OR_RETURN(
      const PeriodicOrders orders,
      PeriodicOrders::Prepare(t, sine_in, lambda, distance, method, max_samples));
  return orders.Line(distance, sensor, mapping);
}

}  // namespace fringe

namespace fringe {

StatusOr<PeriodicStrip> RenderPeriodicStrip(const Transmittance& a, const Field1D& b_lit,
                                            double sine_x, double lambda, double distance,
                                            const Grid1D& along, const Grid1D& across,
                                            Method method, const PropagationOptions& options,
                                            int max_samples) {
  if (method != Method::kAngularSpectrum && method != Method::kRayleighSommerfeld) {
    return InvalidArgumentError(std::string("method: a periodic strip is rendered exactly, by "
                                            "ANGULAR_SPECTRUM or RAYLEIGH_SOMMERFELD, not ") +
                                MethodName(method));
  }
  FRINGE_ASSIGN_OR_RETURN(Orders o, OrdersOf(a, sine_x, lambda, distance, method, max_samples));
  PeriodicStrip out;
  out.orders = o.line.orders;
  out.max_direction_sine = o.line.max_direction_sine;
  out.samples_per_period = o.line.samples_per_period;
  out.coefficient_error = o.line.coefficient_error;
  out.warnings = std::move(o.line.warnings);
  // Order k leaves b_lit(y) exp(2 pi i u_k x): a 2D wave in (y, z) of
  // wavenumber 2 pi sqrt(1/lambda^2 - u_k^2), propagated exactly as a line at
  // that effective wavelength. Evanescent orders decay as a whole: what they
  // would still bring at `distance` is reported, not rendered.
  const int count = o.hi - o.lo + 1;
  std::vector<Field1D> g(static_cast<std::size_t>(count));
  double decayed = 0;
  for (int k = o.lo; k <= o.hi; ++k) {
    const double u = o.u0 + k / o.period, q = 1 / (lambda * lambda) - u * u;
    const Complex ck = o.c[static_cast<std::size_t>(k - o.lo)];
    // Grazing (|lambda u_k| within 5e-5 of 1, effective wavelength over
    // 100 lambda, also a whole number of wavelengths a period, where round-off
    // leaves q ~ 1e-3 and 1/sqrt(q) metres) or evanescent: its flux along z
    // is nil; counted as left out, as an upper bound.
    if (q <= std::max(1e-4 / (lambda * lambda), 1.01e8)) {  // (and line solvers take <= 1e-4 m)
      decayed += std::norm(ck) * (q < 0 ? std::exp(-4 * kPi * distance * std::sqrt(-q)) : 1.0);
      continue;
    }
    if (std::norm(ck) == 0) continue;
    FRINGE_ASSIGN_OR_RETURN(Propagated1D p,
                            Propagate(method, b_lit, distance, 1 / std::sqrt(q), across, options));
    MergeWarnings(std::move(p.warnings), &out.warnings);
    for (Complex& v : p.field.values) v *= ck;
    g[static_cast<std::size_t>(k - o.lo)] = std::move(p.field);
  }
  out.evanescent_share = o.mean_power > 0 ? decayed / o.mean_power : 0;
  if (out.evanescent_share > 1e-6) {
    out.warnings.push_back({WarningCode::kEvanescentDropped,
                            "evanescent orders would still bring " +
                                FormatNumber(out.evanescent_share, 2) +
                                " of the grating's power to this distance and were left out"});
  }
  out.intensity.assign(static_cast<std::size_t>(along.n) * across.n, 0.0);
  ParallelFor(across.n, options.threads, [&](int begin, int end) {
    std::vector<Complex> d(static_cast<std::size_t>(count));
    for (int j = begin; j < end; ++j) {
      for (int k = 0; k < count; ++k) {
        const Field1D& gk = g[static_cast<std::size_t>(k)];
        d[static_cast<std::size_t>(k)] = gk.grid.n > 0 ? gk[j] : Complex(0);
      }
      for (int i = 0; i < along.n; ++i) {
        out.intensity[static_cast<std::size_t>(j) * along.n + i] =
            std::norm(OrderSum(d, o.lo, along.at(i), o.period));
      }
    }
  });
  return out;
}

}  // namespace fringe

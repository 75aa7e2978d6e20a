#include "fringe/scene/illumination.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <numbers>
#include <string>

#include "fringe/base/format.h"
#include "fringe/base/recent_cache.h"
#include "fringe/scene/profile.h"
#include "fringe/wave/special_functions.h"

namespace fringe {
namespace {

constexpr double kPi = std::numbers::pi;
constexpr double kMaxDistance = 1e6;  // m

Status RequireFinite(double v, const std::string& field) {
  if (!std::isfinite(v))
    return InvalidArgumentError(field + " must be finite, got " + FormatNumber(v));
  return OkStatus();
}

Status RequirePositive(double v, double max, const std::string& field) {
  if (!std::isfinite(v) || v <= 0 || v > max) {
    return InvalidArgumentError(field + " must be > 0 and <= " + FormatNumber(max) + " m, got " +
                                FormatNumber(v));
  }
  return OkStatus();
}

Status Validate(const PlaneWave& s) {
  for (auto [v, name] : {std::pair{s.angle_x, "angleX"}, std::pair{s.angle_y, "angleY"}}) {
    if (!std::isfinite(v) || std::abs(v) >= 0.5 * kPi) {
      return InvalidArgumentError(std::string("source.planeWave.") + name +
                                  " must be in (-pi/2, pi/2) rad, got " + FormatNumber(v));
    }
  }
  return OkStatus();
}

Status Validate(const PointSource& s) {
  FRINGE_RETURN_IF_ERROR(RequireFinite(s.x, "source.pointSource.x"));
  FRINGE_RETURN_IF_ERROR(RequireFinite(s.y, "source.pointSource.y"));
  return RequirePositive(s.distance, kMaxDistance, "source.pointSource.distance");
}

Status Validate(const ExtendedSource& s) {
  FRINGE_RETURN_IF_ERROR(
      RequirePositive(s.diameter, kMaxDistance, "source.extendedSource.diameter"));
  return RequirePositive(s.distance, kMaxDistance, "source.extendedSource.distance");
}

Status ValidateBeam(double waist, double waist_distance, const std::string& kind) {
  FRINGE_RETURN_IF_ERROR(RequirePositive(waist, 10.0, "source." + kind + ".waist"));
  FRINGE_RETURN_IF_ERROR(RequireFinite(waist_distance, "source." + kind + ".waistDistance"));
  if (std::abs(waist_distance) > kMaxDistance) {
    return InvalidArgumentError("source." + kind + ".waistDistance must be within +-1e6 m");
  }
  return OkStatus();
}

Status Validate(const GaussianBeam& s) {
  return ValidateBeam(s.waist, s.waist_distance, "gaussianBeam");
}
Status Validate(const RotatingBeam& s) {
  return ValidateBeam(s.waist, s.waist_distance, "rotatingBeam");
}

// A beam's complex q parameter, radius w(z) and Gouy phase psi(z).
struct BeamState {
  Complex q;
  double radius, gouy;
};
BeamState Beam(double waist, double z, double wavelength) {
  const double zr = kPi * waist * waist / wavelength;
  return {Complex(z, -zr), waist * std::sqrt(1 + (z / zr) * (z / zr)), std::atan2(z, zr)};
}

// v = pi D lag / (lambda d) at the widest lag: the argument of 2 J1(v) / v.
double MaxCoherenceArgument(const ExtendedSource& s, const SourceRule& rule) {
  return kPi * s.diameter * rule.max_lag / (rule.wavelength * s.distance);
}

double Jinc(double v) { return v < 1e-8 ? 1.0 - v * v / 8 : 2 * std::cyl_bessel_j(1.0, v) / v; }

// Arguments the rule's coherence is checked at: 16 up to 0.75 v_max, and
// up to 64 more, a quarter radian or closer, over the top quarter (a
// Gaussian rule's error grows with v; v_max itself is always checked).
std::vector<double> CheckArguments(double v_max) {
  std::vector<double> v;
  for (int i = 1; i <= 16; ++i) v.push_back(0.75 * v_max * i / 16);
  const int top = std::clamp(static_cast<int>(std::ceil(v_max)), 1, 64);
  for (int i = 1; i <= top; ++i) v.push_back(v_max * (0.75 + 0.25 * i / top));
  return v;
}

// Line sources at x = R t_i, t_i = cos(i pi / (n + 1)), weights 2 sin^2(i pi
// / (n + 1)) / (n + 1): Gauss-Chebyshev of the second kind (weight
// sqrt(1 - t^2), the disk's chord), exact through degree 2n - 1.
std::vector<CoherentSource> LineRule(const ExtendedSource& s, int n) {
  std::vector<CoherentSource> out;
  for (int i = 1; i <= n; ++i) {
    const double a = kPi * i / (n + 1), sine = std::sin(a);
    out.push_back(
        {PointSource{0.5 * s.diameter * std::cos(a), 0, s.distance}, 2 * sine * sine / (n + 1)});
  }
  return out;
}

// Gauss-Legendre in rho = (r / R)^2 (uniform over the disk's area) times an
// even count of equally spaced angles, staggered ring to ring.
std::vector<CoherentSource> DiskRule(const ExtendedSource& s, int rings, int angles) {
  const QuadratureRule q = GaussLegendre01(rings);
  std::vector<CoherentSource> out;
  for (int i = 0; i < rings; ++i) {
    const double r = 0.5 * s.diameter * std::sqrt(q.nodes[static_cast<std::size_t>(i)]);
    for (int j = 0; j < angles; ++j) {
      const double a = 2 * kPi * (j + 0.5 * (i % 2)) / angles;
      out.push_back({PointSource{r * std::cos(a), r * std::sin(a), s.distance},
                     q.weights[static_cast<std::size_t>(i)] / angles});
    }
  }
  return out;
}

// The rule's largest error against 2 J1(v) / v: its coherence at argument v
// along direction phi is sum w cos(v (x cos phi + y sin phi) / R) (the
// rules are symmetric under x -> -x, y -> -y, so the sine part vanishes).
double RuleError(const ExtendedSource& s, const std::vector<CoherentSource>& parts, double v_max,
                 bool two_d) {
  const double radius = 0.5 * s.diameter;
  double worst = 0;
  for (double phi : two_d ? std::vector<double>{0, 0.1309, 0.3927, 0.7854} : std::vector{0.0}) {
    const double cx = std::cos(phi) / radius, cy = std::sin(phi) / radius;
    for (double v : CheckArguments(v_max)) {
      double mu = 0;
      for (const CoherentSource& c : parts) {
        const auto& p = std::get<PointSource>(c.source);
        mu += c.weight * std::cos(v * (p.x * cx + p.y * cy));
      }
      worst = std::max(worst, std::abs(mu - Jinc(v)));
    }
  }
  return worst;
}

}  // namespace

Status ValidateSource(const SourceDesc& desc) {
  return std::visit([](const auto& s) { return Validate(s); }, desc);
}

double DiskCoherence(const ExtendedSource& s, double wavelength, double lag) {
  return Jinc(kPi * s.diameter * std::abs(lag) / (wavelength * s.distance));
}

std::vector<double> LineSourceCoherence(const ExtendedSource& s, double wavelength, double step,
                                        int count) {
  std::vector<double> mu(static_cast<std::size_t>(std::max(0, count)), 0.0);
  if (count <= 0) return mu;
  // Gauss-Chebyshev of the second kind integrates the chord's weight
  // exactly: n nodes resolve cos(v t) to v of about 2n / 1.4 (SampleSource's
  // 1D rule); twice that and 16 more keep the integral's error far below
  // 1e-9 at the largest lag.
  const double v_max = kPi * s.diameter * step * (count - 1) / (wavelength * s.distance);
  const int n = 16 + static_cast<int>(std::ceil(1.4 * v_max));
  for (const CoherentSource& p : LineRule(s, n)) {
    const double x = std::get<PointSource>(p.source).x;
    const double sine = x / std::hypot(x, s.distance);
    for (int m = 0; m < count; ++m)
      mu[static_cast<std::size_t>(m)] +=
          p.weight * std::cos(2 * kPi * m * step * sine / wavelength);
  }
  return mu;
}

namespace {

double CoherencePathErrorUncached(const ExtendedSource& s, double wavelength, double half_width) {
  const double a = half_width, d = s.distance, k = 2 * kPi / wavelength;
  // Lags to 2a, or to v = pi D s / (lambda d) = 100 where that is nearer:
  // the error is a Fourier sum over the chord of a smooth phase, largest
  // within a few coherence lengths and falling as v^(-1/2) beyond.
  constexpr int kLags = 128;
  constexpr double kMaxArgument = 100;
  const double per_lag = kPi * s.diameter / (wavelength * d);  // v per metre of lag
  const double max_lag = std::min(2 * a, kMaxArgument / per_lag);
  const std::vector<CoherentSource> rule =
      LineRule(s, 16 + static_cast<int>(std::ceil(1.4 * per_lag * max_lag)));
  const auto phase = [&](double x, double xs) {
    return k * (-6 * x * x * xs * xs + 4 * x * x * x * xs) / (8 * d * d * d);
  };
  double worst = 0;
  for (int j = 0; j <= kLags; ++j) {
    const double lag = max_lag * j / kLags, xc = a - 0.5 * lag;
    Complex sum(0);
    for (const CoherentSource& p : rule) {
      const double xs = std::get<PointSource>(p.source).x;
      // (The wave from xs at x carries e^(-i k x sin(theta)): J gathers
      // e^(-i k lag sin(theta)).)
      const double tilt = -2 * kPi * lag * xs / std::hypot(xs, d) / wavelength;
      const double error = phase(xc + 0.5 * lag, xs) - phase(xc - 0.5 * lag, xs);
      sum += p.weight * std::polar(1.0, tilt) * (std::polar(1.0, error) - 1.0);
    }
    worst = std::max(worst, std::abs(sum));
  }
  return worst + a * 0.5 * s.diameter / (d * d);
}

}  // namespace

double LineSourceCoherencePathError(const ExtendedSource& s, double wavelength, double half_width) {
  // A render asks once per wavelength, and a server asks again for every
  // render of the source (AUTO, then the render itself): 16k phases each,
  // as much as a warm projection of a small scene. Kept for the last few.
  static auto* const recent = new RecentCache<std::array<double, 4>, double>(64);
  return recent->GetOr({s.diameter, s.distance, wavelength, half_width},
                       [&] { return CoherencePathErrorUncached(s, wavelength, half_width); });
}

StatusOr<SampledSource> SampleSource(const SourceDesc& desc, const SourceRule& rule) {
  FRINGE_RETURN_IF_ERROR(ValidateSource(desc));
  const auto* ext = std::get_if<ExtendedSource>(&desc);
  if (ext == nullptr) return SampledSource{{{desc, 1.0}}, 0.0};
  if (!(rule.wavelength > 0) || !(rule.max_lag >= 0) || !(rule.tolerance > 0)) {
    return InvalidArgumentError(
        "a source rule needs a wavelength > 0, a lag >= 0 and a tolerance > 0");
  }
  const double v_max = MaxCoherenceArgument(*ext, rule);
  const bool two_d = rule.dimensions == 2;
  // The smallest rule that could hold, before any count is cast to int.
  const double least = two_d ? (0.25 * v_max + 1) * (v_max + 2) : 0.5 * v_max + 1;
  if (!(least <= rule.max_points)) {
    return ResourceExhaustedError(
        "source.extendedSource needs more than " + std::to_string(rule.max_points) +
        " coherent points to reproduce its coherence 2 J1(v) / v up to v = " + FormatNumber(v_max) +
        " (the grating's width): use a smaller or more distant source");
  }
  // The smallest rule that could hold (a Gaussian rule resolves e^(i v t)
  // from about v / 2 nodes, 2D rings from v / 4 as J0(v sqrt(rho)) is about
  // a polynomial of degree v / 2 in rho; the trapezoid in angle from v),
  // grown by an eighth, and at least a node, until its error is met.
  int n = 0, angles = 0;
  for (double scale = 1;; scale *= 1.125) {
    n = std::max(n + 1, 1 + static_cast<int>(scale * (two_d ? 0.25 : 0.5) * v_max));
    angles = std::max(angles + 2, 2 * (1 + static_cast<int>(scale * 0.5 * v_max)));
    const double points = two_d ? static_cast<double>(n) * angles : n;
    if (points > rule.max_points) {
      return ResourceExhaustedError(
          "source.extendedSource needs more than " + std::to_string(rule.max_points) +
          " coherent points to reproduce its coherence 2 J1(v) / v up to v = " +
          FormatNumber(v_max) + " (the grating's width) within " + FormatNumber(rule.tolerance) +
          ": use a smaller or more distant source");
    }
    SampledSource out;
    out.parts = two_d ? DiskRule(*ext, n, angles) : LineRule(*ext, n);
    out.error = RuleError(*ext, out.parts, v_max, two_d);
    if (out.error <= rule.tolerance) return out;
  }
}

Field2D IncidentField(const SourceDesc& source, double wavelength, const Grid2D& grid) {
  Field2D u(grid);
  const double k = 2 * kPi / wavelength;
  if (const auto* p = std::get_if<PlaneWave>(&source)) {
    const double fx = std::sin(p->angle_x) / wavelength, fy = std::sin(p->angle_y) / wavelength;
    for (int iy = 0; iy < grid.y.n; ++iy) {
      const Complex ey = std::polar(1.0, 2 * kPi * fy * grid.y.at(iy));
      for (int ix = 0; ix < grid.x.n; ++ix)
        u.at(ix, iy) = ey * std::polar(1.0, 2 * kPi * fx * grid.x.at(ix));
    }
  } else if (const auto* s = std::get_if<PointSource>(&source)) {
    const double r0 = std::sqrt(s->x * s->x + s->y * s->y + s->distance * s->distance);
    for (int iy = 0; iy < grid.y.n; ++iy) {
      const double dy = grid.y.at(iy) - s->y;
      for (int ix = 0; ix < grid.x.n; ++ix) {
        const double dx = grid.x.at(ix) - s->x;
        const double r = std::sqrt(dx * dx + dy * dy + s->distance * s->distance);
        u.at(ix, iy) = std::polar(r0 / r, k * (r - r0));
      }
    }
  } else if (const auto* g = std::get_if<GaussianBeam>(&source)) {
    const BeamState b = Beam(g->waist, g->waist_distance, wavelength);
    for (int iy = 0; iy < grid.y.n; ++iy) {
      for (int ix = 0; ix < grid.x.n; ++ix) {
        const double rho2 = grid.x.at(ix) * grid.x.at(ix) + grid.y.at(iy) * grid.y.at(iy);
        u.at(ix, iy) = std::exp(Complex(0, k) * rho2 / (2.0 * b.q));
      }
    }
  } else if (const auto* rb = std::get_if<RotatingBeam>(&source)) {
    // LG(0,0) + LG(0,2): the second carries (sqrt(2) rho / w)^2 exp(i 2 phi) =
    // 2 (x + i y)^2 / w^2 and two more Gouy phases.
    const BeamState b = Beam(rb->waist, rb->waist_distance, wavelength);
    const Complex mode = 2.0 / (b.radius * b.radius) * std::polar(1.0, -2 * b.gouy);
    for (int iy = 0; iy < grid.y.n; ++iy) {
      for (int ix = 0; ix < grid.x.n; ++ix) {
        const double x = grid.x.at(ix), y = grid.y.at(iy);
        const Complex w(x, y);
        u.at(ix, iy) =
            std::exp(Complex(0, k) * (x * x + y * y) / (2.0 * b.q)) * (1.0 + mode * w * w);
      }
    }
  }
  return u;
}

Field1D IncidentField(const SourceDesc& source, double wavelength, const Grid1D& grid) {
  Field1D u(grid);
  const double k = 2 * kPi / wavelength;
  for (int i = 0; i < grid.n; ++i) {
    const double x = grid.at(i);
    if (const auto* p = std::get_if<PlaneWave>(&source)) {
      u[i] = std::polar(1.0, k * std::sin(p->angle_x) * x);
    } else if (const auto* s = std::get_if<PointSource>(&source)) {
      // A line source: a cylindrical wave, amplitude falling as 1/sqrt(r).
      const double r0 = std::hypot(s->x, s->distance), r = std::hypot(x - s->x, s->distance);
      u[i] = std::polar(std::sqrt(r0 / r), k * (r - r0));
    } else if (const auto* g = std::get_if<GaussianBeam>(&source)) {
      u[i] =
          std::exp(Complex(0, k) * x * x / (2.0 * Beam(g->waist, g->waist_distance, wavelength).q));
    } else if (const auto* rb = std::get_if<RotatingBeam>(&source)) {
      // The y = 0 line of the 2D beam.
      const BeamState b = Beam(rb->waist, rb->waist_distance, wavelength);
      u[i] = std::exp(Complex(0, k) * x * x / (2.0 * b.q)) *
             (1.0 + 2.0 * x * x / (b.radius * b.radius) * std::polar(1.0, -2 * b.gouy));
    }
  }
  return u;
}

double IncidentDirectionSine(const SourceDesc& source, double wavelength, double half_width) {
  if (const auto* p = std::get_if<PlaneWave>(&source)) {
    return std::max(std::abs(std::sin(p->angle_x)), std::abs(std::sin(p->angle_y)));
  }
  if (const auto* s = std::get_if<PointSource>(&source)) {
    const double lateral = half_width + std::max(std::abs(s->x), std::abs(s->y));
    return lateral / std::hypot(lateral, s->distance);
  }
  if (const auto* e = std::get_if<ExtendedSource>(&source)) {
    const double lateral = half_width + 0.5 * e->diameter;
    return lateral / std::hypot(lateral, e->distance);
  }
  // Beams: the wavefront's curvature at the aperture's edge plus the
  // divergence (doubled for the rotating beam's second-order mode).
  double waist, z, order;
  if (const auto* g = std::get_if<GaussianBeam>(&source)) {
    waist = g->waist, z = g->waist_distance, order = 1;
  } else {
    const auto& r = std::get<RotatingBeam>(source);
    waist = r.waist, z = r.waist_distance, order = 2;
  }
  const double zr = kPi * waist * waist / wavelength;
  const double curvature = std::abs(z) / (z * z + zr * zr);
  const double divergence = order * wavelength / (kPi * waist);
  return std::min(1.0, half_width * curvature + divergence);
}

namespace {

// A beam's 1/e^2 radius at the grating, in units of `gaussian` for the
// Gaussian beam and `rotating` for the rotating beam; kUnbounded for waves.
double BeamRadii(const SourceDesc& source, double wavelength, double gaussian, double rotating) {
  if (const auto* g = std::get_if<GaussianBeam>(&source)) {
    return gaussian * Beam(g->waist, g->waist_distance, wavelength).radius;
  }
  if (const auto* r = std::get_if<RotatingBeam>(&source)) {
    return rotating * Beam(r->waist, r->waist_distance, wavelength).radius;
  }
  return kUnbounded;
}

}  // namespace

double IlluminatedHalfWidth(const SourceDesc& source, double wavelength) {
  // The rotating beam: |1 + 2 s|^2 e^(-2 s), s = rho^2 / w^2, peaks at
  // s = 1/2 (4 / e) and falls to 1/e^2 of that at s = 2.65 (1.627 radii).
  return BeamRadii(source, wavelength, 1.0, 1.627);
}

double SampledHalfWidth(const SourceDesc& source, double wavelength) {
  return BeamRadii(source, wavelength, 3.5, 4.2);
}

double LitHalfWidth(double grating_half, const SourceDesc& source, double wavelength) {
  const double beam = IlluminatedHalfWidth(source, wavelength);
  return grating_half <= 2 * beam ? grating_half : beam;
}

}  // namespace fringe

#include "fringe/illumination.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <string>

#include "fringe/format.h"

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

// Rings of points over the disk, each carrying its share of the area.
std::vector<CoherentSource> DiskPoints(const ExtendedSource& s, double step) {
  const double radius = 0.5 * s.diameter;
  const int rings = std::max(1, static_cast<int>(std::ceil(radius / step)));
  const double dr = radius / rings;
  std::vector<CoherentSource> out;
  for (int i = 0; i < rings; ++i) {
    const double r = (i + 0.5) * dr;
    const int count = std::max(1, static_cast<int>(std::ceil(2 * kPi * r / dr)));
    const double weight = 2 * kPi * r * dr / count / (kPi * radius * radius);
    for (int j = 0; j < count; ++j) {
      const double a = 2 * kPi * (j + 0.5 * (i % 2)) / count;  // stagger rings
      out.push_back({PointSource{r * std::cos(a), r * std::sin(a), s.distance}, weight});
    }
  }
  return out;
}

}  // namespace

StatusOr<std::vector<CoherentSource>> CoherentComponents(const SourceDesc& desc,
                                                         double angular_step, int max_points) {
  FRINGE_RETURN_IF_ERROR(std::visit([](const auto& s) { return Validate(s); }, desc));
  const auto* ext = std::get_if<ExtendedSource>(&desc);
  if (ext == nullptr) return std::vector<CoherentSource>{{desc, 1.0}};
  if (!(angular_step > 0)) return InvalidArgumentError("angular step must be > 0");
  const double step = angular_step * ext->distance;  // spacing on the source disk (m)
  const double rings = std::ceil(0.5 * ext->diameter / step);
  const double estimate = kPi * rings * rings * 1.2 + rings;
  if (estimate > max_points) {
    return ResourceExhaustedError("source.extendedSource needs about " + FormatNumber(estimate) +
                                  " point sources at the required angular step, limit " +
                                  std::to_string(max_points));
  }
  return DiskPoints(*ext, step);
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

}  // namespace fringe

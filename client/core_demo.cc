// fringe-demo: runs the core locally on Young's double slit and writes
//   wdf.png / wdf.exr   the slit pair's WDF W(x, u) (red +, blue -)
//   profile.csv         the far-field intensity against angle, from the WDF's
//                       frequency marginal, beside the closed form
//   wdf4d.png           the 4D WDF of the paper's rotating beam (Figure 7), tiled
//   near_field.csv      the intensity at Fresnel number 1 from the FRESNEL and
//                       ANGULAR_SPECTRUM solvers, side by side
//   grating_colour.png  a 10 um amplitude grating in D65 white light, 20 mm
//                       behind it, 16 wavelengths, by the method AUTO picks
// and prints what it measured.
#include <CLI/CLI.hpp>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <numbers>

#include "fringe/phase_space/phase_space_picture.h"
#include "fringe/phase_space/wdf.h"
#include "fringe/planning/sampling.h"
#include "fringe/render/line_render.h"
#include "fringe/scene/illumination.h"
#include "fringe/scene/transmittance.h"
#include "fringe/wave/propagation.h"
#include "image_file.h"

namespace {

double Sinc(double x) {
  return x == 0 ? 1.0 : std::sin(std::numbers::pi * x) / (std::numbers::pi * x);
}

int Fail(const fringe::Status& s) {
  std::cerr << "fringe-demo: " << s << "\n";
  return 1;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"fringe-demo: the phase-space core on Young's double slit"};
  std::string out_dir = "build/demo";
  double width = 20e-6, separation = 100e-6, wavelength = 550e-9, max_angle = 0.3;
  app.add_option("-o,--out", out_dir, "output folder")->capture_default_str();
  app.add_option("--width", width, "slit width (m)")->capture_default_str();
  app.add_option("--separation", separation, "slit separation, centre to centre (m)")
      ->capture_default_str();
  app.add_option("--wavelength", wavelength, "wavelength (m)")->capture_default_str();
  app.add_option("--max-angle", max_angle, "largest angle to resolve (rad)")->capture_default_str();
  CLI11_PARSE(app, argc, argv);
  std::filesystem::create_directories(out_dir);

  auto t = fringe::MakeTransmittance(fringe::DoubleSlit{width, separation});
  if (!t.ok()) return Fail(t.status());

  // The grid resolves |u| <= sin(max_angle)/lambda without aliasing.
  const double u_band = std::sin(max_angle) / wavelength;
  auto grid = fringe::ChooseWdfGrid((*t)->HalfWidthX(), u_band, 1 << 16);
  if (!grid.ok()) return Fail(grid.status());
  const fringe::Field1D field = fringe::SampleX(**t, *grid, wavelength);
  const fringe::PhaseSpace2D w = fringe::Wdf(field);

  // gamma 0.5 lifts the faint diffraction side lobes into view.
  const fringe::PictureOptions picture{.gamma = 0.5, .zoom = 2};
  if (auto s = fringe::WriteImageFile(fringe::PhaseSpacePicture(w, picture), out_dir + "/wdf.png");
      !s.ok()) {
    return Fail(s);
  }
  fringe::Image raw(w.x.n, w.u.n, {"W"}, fringe::ImageEncoding::kLinear);
  for (int ku = 0; ku < w.u.n; ++ku)
    for (int ix = 0; ix < w.x.n; ++ix)
      raw.at(ix, w.u.n - 1 - ku, 0) = static_cast<float>(w.at(ix, ku));
  if (auto s = fringe::WriteImageFile(raw, out_dir + "/wdf.exr"); !s.ok()) return Fail(s);

  // Far field: I(theta) ~ |T(u)|^2 at u = sin(theta)/lambda, the WDF's
  // frequency marginal. Closed form: T(u) = 2 w sinc(w u) cos(pi s u).
  const std::vector<double> marginal = w.IntegrateOverX();
  std::ofstream csv(out_dir + "/profile.csv");
  csv << "theta_rad,u_per_m,intensity_wdf,intensity_closed_form\n";
  const double peak = std::pow(2 * width, 2);
  double max_dev = 0;
  for (int k = 0; k < w.u.n; ++k) {
    const double u = w.u.at(k);
    if (std::abs(u) > u_band) continue;
    const double exact =
        std::pow(2 * width * Sinc(width * u) * std::cos(std::numbers::pi * separation * u), 2);
    max_dev = std::max(max_dev, std::abs(marginal[static_cast<std::size_t>(k)] - exact) / peak);
    csv << std::asin(wavelength * u) << "," << u << ","
        << marginal[static_cast<std::size_t>(k)] / peak << "," << exact / peak << "\n";
  }

  // 4D: the paper's Figure 7, a rotating beam at 32^4, tiled (u, v) per (x, y),
  // each tile normalised to its own maximum; its angular momentum shows as
  // the (u, v) content turning around the centre.
  const double w0 = 6e-6, zr = std::numbers::pi * w0 * w0 / wavelength;
  const fringe::Grid1D g32 = fringe::Grid1D::Centered(32, 1.25e-6);
  const fringe::Field2D beam =
      fringe::IncidentField(fringe::RotatingBeam{w0, zr}, wavelength, {g32, g32});
  auto w4 = fringe::Wdf4D(beam, 64 << 20);
  if (!w4.ok()) return Fail(w4.status());
  const fringe::PictureOptions tiles{.per_tile = true};
  if (auto s = fringe::WriteImageFile(fringe::PhaseSpaceTiles(*w4, tiles), out_dir + "/wdf4d.png");
      !s.ok()) {
    return Fail(s);
  }

  // Near field at Fresnel number 1 of the pair, by two wave solvers.
  const double span = separation + width, z = span * span / (4 * wavelength);
  const fringe::Grid1D sensor = fringe::Grid1D::Symmetric(512, 2 * span / 512);
  auto fresnel = fringe::Propagate(fringe::Method::kFresnel, field, z, wavelength, sensor);
  auto exact = fringe::Propagate(fringe::Method::kAngularSpectrum, field, z, wavelength, sensor);
  if (!fresnel.ok()) return Fail(fresnel.status());
  if (!exact.ok()) return Fail(exact.status());
  std::ofstream near(out_dir + "/near_field.csv");
  near << "x_m,intensity_fresnel,intensity_angular_spectrum\n";
  double num = 0, den = 0;
  for (int j = 0; j < sensor.n; ++j) {
    const double a = std::norm(fresnel->field[j]), b = std::norm(exact->field[j]);
    num += (a - b) * (a - b);
    den += b * b;
    near << sensor.at(j) << "," << a << "," << b << "\n";
  }

  // White light through a grating, by AUTO's method: the orders fan out in colour.
  fringe::LineScene colour{
      .grating = fringe::AmplitudeGrating{.period = 10e-6, .duty_cycle = 0.5, .width = 100e-6},
      .distance = 20e-3,
      .sensor = fringe::Grid1D::Symmetric(1200, 3e-6)};
  auto white =
      fringe::MakeSpectrum(fringe::Illuminant{fringe::IlluminantName::kD65, 400e-9, 700e-9, 16});
  if (!white.ok()) return Fail(white.status());
  colour.spectrum = *white;
  auto strip = fringe::RenderLine(colour);
  if (!strip.ok()) return Fail(strip.status());
  fringe::Image rgb(colour.sensor.n, 80, {"R", "G", "B"}, fringe::ImageEncoding::kLinear);
  double peak_first_order = 0;  // expose for the first orders, not the bright zeroth
  for (int i = 0; i < colour.sensor.n; ++i) {
    if (std::abs(colour.sensor.at(i)) > 0.5e-3)
      peak_first_order = std::max(peak_first_order, strip->intensity[static_cast<std::size_t>(i)]);
  }
  for (int row = 0; row < rgb.height; ++row) {
    for (int i = 0; i < rgb.width; ++i) {
      const fringe::LinearRGB c = strip->rgb[static_cast<std::size_t>(i)];
      rgb.at(i, row, 0) = static_cast<float>(std::max(0.0, c.r));
      rgb.at(i, row, 1) = static_cast<float>(std::max(0.0, c.g));
      rgb.at(i, row, 2) = static_cast<float>(std::max(0.0, c.b));
    }
  }
  if (auto s = fringe::WriteImageFile(rgb, out_dir + "/grating_colour.png",
                                      {.white = 1.5 * peak_first_order});
      !s.ok()) {
    return Fail(s);
  }

  std::cout << "double slit: width " << width * 1e6 << " um, separation " << separation * 1e6
            << " um, lambda " << wavelength * 1e9 << " nm\n"
            << "WDF grid: " << grid->n << " samples, pitch " << grid->pitch * 1e6 << " um, |u| < "
            << 1 / (4 * grid->pitch) << " /m (" << max_angle << " rad)\n"
            << "spectral energy beyond the WDF band (aliasing): "
            << fringe::HalfBandEnergyOutside(field) << "\n"
            << "far field from the WDF vs closed form: max deviation " << max_dev
            << " of the peak (pixel-averaged sampling and finite band)\n"
            << "near field at z = " << z * 1e3 << " mm (N = " << fresnel->sampling.fresnel_number
            << "): FRESNEL (" << fresnel->sampling.form << ") vs ANGULAR_SPECTRUM differ by "
            << std::sqrt(num / den) << " relative L2, "
            << fresnel->warnings.size() + exact->warnings.size() << " warnings\n"
            << "white-light grating: AUTO chose " << fringe::MethodName(strip->choice.method)
            << " (" << strip->choice.reason << "), " << colour.spectrum.size() << " wavelengths, "
            << strip->grating_grid.n << " grating samples\n"
            << "wrote " << out_dir
            << "/{wdf.png,wdf.exr,profile.csv,wdf4d.png,near_field.csv,grating_colour.png}\n";
  return 0;
}

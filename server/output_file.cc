#include "output_file.h"

#include <algorithm>
#include <cstdio>

#include "figure.h"
#include "fringe/base/scratch_pool.h"
#include "image_file.h"

namespace fringe::server {
namespace {

// The sensor's x axis in mm, at its n pixel centres.
FigureAxis SensorAxisMm(const v1::SweepRequest& request, int n) {
  const double width = request.scene().sensor().width(), px = width / std::max(1, n);
  return {"x (mm)", (-0.5 * width + 0.5 * px) * 1e3, (0.5 * width - 0.5 * px) * 1e3};
}

// The swept values in display units: mm, mrad or nm.
FigureAxis SweepAxisInUnits(const v1::SweepInfo& info) {
  const v1::SweepAxis& a = info.axis();
  switch (a.parameter()) {
    case v1::ANGLE_X:
      return {"angle x (mrad)", a.first() * 1e3, a.last() * 1e3};
    case v1::SOURCE_X:
      return {"source x (mm)", a.first() * 1e3, a.last() * 1e3};
    case v1::WAVELENGTH:
      return {"wavelength (nm)", a.first() * 1e9, a.last() * 1e9};
    default:
      return {"distance (mm)", a.first() * 1e3, a.last() * 1e3};
  }
}

// The sensor's x axis and the sweep's as attributes: rows of a carpet (or
// the subimages of a stack) are the planes, first at the top.
void SweepAttributes(const v1::SweepRequest& request, const v1::SweepInfo& info, Image* image) {
  const v1::Sensor& sensor = request.scene().sensor();
  const int nx = std::max(1, sensor.pixels_x());
  const double px = sensor.width() / nx;
  const v1::SweepAxis& a = info.axis();
  image->attributes = {
      {"fringe:sensorWidth", sensor.width()},
      {"fringe:xFirst", -0.5 * sensor.width() + 0.5 * px},
      {"fringe:xPitch", px},
      {"fringe:sweepFirst", a.first()},
      {"fringe:sweepLast", a.last()},
      {"fringe:sweepStep", a.count() > 1 ? (a.last() - a.first()) / (a.count() - 1) : 0.0},
      {"fringe:sweepCount", static_cast<double>(a.count())}};
  image->text_attributes = {{"fringe:sweepField", info.field()},
                            {"fringe:sweepUnit", info.unit()},
                            {"fringe:sweepMethod", v1::Method_Name(info.method())}};
}

// The phase space's axes as a float file's attributes.
void WdfAxes(const v1::WdfResponse& r, Image* image) {
  image->attributes = {{"fringe:samplesX", r.samples_x()}, {"fringe:xOrigin", r.x_origin()},
                       {"fringe:xPitch", r.x_pitch()},     {"fringe:samplesU", r.samples_u()},
                       {"fringe:uOrigin", r.u_origin()},   {"fringe:uPitch", r.u_pitch()}};
  if (r.samples_y() > 0) {
    image->attributes.insert(image->attributes.end(), {{"fringe:samplesY", r.samples_y()},
                                                       {"fringe:yOrigin", r.y_origin()},
                                                       {"fringe:yPitch", r.y_pitch()},
                                                       {"fringe:samplesV", r.samples_v()},
                                                       {"fringe:vOrigin", r.v_origin()},
                                                       {"fringe:vPitch", r.v_pitch()}});
  }
}

}  // namespace

Status CheckFileFormat(const std::string& format, const std::vector<std::string>& allowed,
                       bool spectral, const std::string& field) {
  if (std::find(allowed.begin(), allowed.end(), format) == allowed.end()) {
    std::string list;
    for (std::size_t i = 0; i < allowed.size(); ++i)
      list += (i == 0 ? "" : i + 1 == allowed.size() ? " or " : ", ") + ("\"" + allowed[i] + "\"");
    return InvalidArgumentError(field + " must be " + list + ", got \"" + format + "\"");
  }
  if (spectral && format == ".png") {
    return InvalidArgumentError(field +
                                " \".png\" cannot hold a SPECTRAL image (a channel per "
                                "wavelength): ask for \".exr\" or \".tif\", or set output to RGB "
                                "or INTENSITY");
  }
  return OkStatus();
}

StatusOr<std::string> RenderFile(const v1::Scene& scene, Image* image, const std::string& format) {
  // Pixel centres, column 0 at the left, row 0 at the top (EXR keeps them;
  // TIFF and PNG drop them).
  const v1::Sensor& sensor = scene.sensor();
  const double px = sensor.width() / std::max(1, image->width);
  const double py = image->height > 1 ? sensor.height() / image->height : 0.0;
  image->attributes = {{"fringe:sensorWidth", sensor.width()},
                       {"fringe:sensorHeight", sensor.height()},
                       {"fringe:xFirst", -0.5 * sensor.width() + 0.5 * px},
                       {"fringe:xPitch", px},
                       {"fringe:yFirst", image->height > 1 ? 0.5 * sensor.height() - 0.5 * py : 0.0},
                       {"fringe:yPitch", -py}};
  return EncodeImage(*image, format);
}

SweepFile::SweepFile(const v1::SweepRequest& request, const v1::SweepInfo& info)
    : request_(request), info_(info), line_(request.scene().sensor().pixels_y() <= 1) {}

void SweepFile::Add(Image plane) { planes_.push_back(std::move(plane)); }

StatusOr<std::string> SweepFile::Finish() {
  if (planes_.empty()) return InvalidArgumentError("the sweep has no planes to write");
  const std::string& format = request_.file_format();
  if (!line_) {
    for (Image& img : planes_) SweepAttributes(request_, info_, &img);
    return EncodeImageStack(planes_);
  }
  // A carpet: a row a plane. A wavelength sweep's planes are each one
  // wavelength's channel: the carpet's one channel is their intensity (the
  // wavelengths, its y axis).
  Image carpet;
  carpet.width = planes_.front().width;
  carpet.height = static_cast<int>(planes_.size());
  carpet.channels = info_.axis().parameter() == v1::WAVELENGTH &&
                            planes_.front().channel_count() == 1
                        ? std::vector<std::string>{"Y"}
                        : planes_.front().channels;
  carpet.pixels.reserve(planes_.size() * planes_.front().pixels.size());
  for (Image& p : planes_) {
    carpet.pixels.insert(carpet.pixels.end(), p.pixels.begin(), p.pixels.end());
    GiveBack(std::move(p.pixels));
  }
  SweepAttributes(request_, info_, &carpet);
  if (format == ".png") {
    // A figure: both axes in display units, and a colour bar.
    carpet = CarpetFigure(carpet, SensorAxisMm(request_, carpet.width), SweepAxisInUnits(info_),
                          carpet.channel_count() == 1 ? "intensity" : "");
  }
  return EncodeImage(carpet, format);
}

StatusOr<std::string> SweepPlanePng(const Image& plane) { return EncodeImage(plane, ".png"); }

StatusOr<std::string> WdfFile(const v1::WdfResponse& r, bool four_d, const std::string& format) {
  const float* v = reinterpret_cast<const float*>(r.values().data());
  const int nx = r.samples_x(), nu = r.samples_u();
  const std::size_t cells = static_cast<std::size_t>(nx) * nu *
                            (four_d ? static_cast<std::size_t>(r.samples_y()) * r.samples_v() : 1);
  if (r.values().size() != cells * sizeof(float) || (four_d && r.samples_y() < 1)) {
    return InternalError("the WDF's values (" + std::to_string(r.values().size()) +
                         " bytes) do not match its axes");
  }
  // 2D: x across, u down (u increasing upwards). 4D: the paper's tiles
  // without gutters, one (u, v) tile of samples_u x samples_v pixels per
  // (x, y) sample (x right, y up; u right, v up).
  Image image;
  if (!four_d) {
    image = Image(nx, nu, {"W"}, ImageEncoding::kLinear);
    for (int ix = 0; ix < nx; ++ix)
      for (int ku = 0; ku < nu; ++ku) image.at(ix, nu - 1 - ku, 0) = v[ix * nu + ku];
  } else {
    const int ny = r.samples_y(), nv = r.samples_v();
    image = Image(nx * nu, ny * nv, {"W"}, ImageEncoding::kLinear);
    for (int iy = 0; iy < ny; ++iy)
      for (int ix = 0; ix < nx; ++ix)
        for (int kv = 0; kv < nv; ++kv)
          for (int ku = 0; ku < nu; ++ku) {
            const std::size_t at = ((static_cast<std::size_t>(iy) * nx + ix) * nv + kv) *
                                       static_cast<std::size_t>(nu) +
                                   ku;
            image.at(ix * nu + ku, (ny - 1 - iy) * nv + (nv - 1 - kv), 0) = v[at];
          }
  }
  WdfAxes(r, &image);
  return EncodeImage(image, format);
}

}  // namespace fringe::server

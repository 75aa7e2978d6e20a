// libFuzzer target: the scene JSON parser and the request validation and
// planning path, as the server runs them on every request, never rendering.
// Input: bytes taken as a scene's JSON (SCENE.md), or, when it parses as a
// whole request, {"scene": ...}; bytes starting with PNG's signature are an
// image mask's PNG (the decoder: header checks, libpng through OpenImageIO). Every input must end
// in a value or a clear error; a crash, a sanitizer report, a hang or an uncaught exception is a
// finding (then add the input to tests/fuzz/regressions/).
#include <cstddef>
#include <cstdint>
#include <string>

#include "convert.h"
#include "fringe/planning/sampling.h"
#include "fringe/render/line_render.h"
#include "fringe/render/render.h"
#include "fringe/scene/spectrum.h"
#include "fringe/scene/transmittance.h"
#include "json.h"

namespace {

// The plan AUTO would make along x: the grating, its spectrum, the method
// choice and the grid, all bounded by the limits before any work.
void Plan(const fringe::SceneDesc& s, const fringe::RenderLimits& limits) {
  auto t = fringe::MakeTransmittance(s.grating);
  if (!t.ok()) return;
  fringe::Spectrum spectrum = fringe::DefaultSpectrum();
  if (s.spectrum) {
    auto made = fringe::MakeSpectrum(*s.spectrum);
    if (!made.ok()) return;
    spectrum = *std::move(made);
  }
  const double half = (*t)->HalfWidthX();
  if (!(half < 1e300)) return;  // uniform along x: the y axis carries it
  fringe::LineScene line;
  line.grating = s.grating;
  line.source = s.source;
  line.elements = s.elements;
  line.spectrum = spectrum;
  line.distance = s.distance;
  line.sensor = fringe::Grid1D{s.sensor.pixels_x, s.sensor.width / s.sensor.pixels_x,
                               -0.5 * s.sensor.width * (1 - 1.0 / s.sensor.pixels_x)};
  line.tolerance = s.tolerance;
  line.sampling_factor = s.sampling_factor;
  (void)fringe::ChooseLineMethod(line);
  (void)fringe::ChooseRenderGrid(half, line.sensor, s.distance, 0, spectrum.wavelengths.front(),
                                 spectrum.wavelengths.back(), 0, false, limits.max_grating_samples,
                                 s.sampling_factor);
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string json(reinterpret_cast<const char*>(data), size);
  fringe::v1::Scene scene;
  if (json.rfind("\x89PNG", 0) == 0) {
    // PNG bytes: an image mask's amplitude, then phase, decoded and planned.
    (void)fringe::v1::ParseJson(R"({"distance": 0.01, "method": "FRESNEL",
        "sensor": {"width": 1e-3, "height": 1e-3, "pixelsX": 32, "pixelsY": 32}})",
                                &scene);
    fringe::v1::ImageMask* mask = scene.mutable_grating()->mutable_image();
    mask->set_pixel_pitch(5e-6);
    mask->set_amplitude(json);
    if (!fringe::server::SceneFromProto(scene).ok()) return 0;
    mask->clear_amplitude();
    mask->set_phase(json);
    // Decoded and validated; planning a mask is the JSON inputs' part.
    fringe::StatusOr<fringe::SceneDesc> desc = fringe::server::SceneFromProto(scene);
    if (desc.ok()) (void)fringe::ValidateScene(*desc, fringe::RenderLimits{});
    return 0;
  } else if (!fringe::v1::ParseJson(json, &scene).empty()) {
    fringe::v1::RenderRequest request;
    if (!fringe::v1::ParseJson(json, &request).empty()) return 0;
    scene = request.scene();
  }
  (void)fringe::v1::ToJson(scene, true);  // the printer too
  fringe::StatusOr<fringe::SceneDesc> desc = fringe::server::SceneFromProto(scene);
  if (!desc.ok()) return 0;
  const fringe::RenderLimits limits;
  if (!fringe::ValidateScene(*desc, limits).ok()) return 0;
  Plan(*desc, limits);
  return 0;
}

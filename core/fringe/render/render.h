// A whole SCENE.md scene rendered to an image: the entry point the server,
// the CLI and the demo share. It models no more than the scene needs:
//   1D       t uniform along one axis: one line render (RenderLine) along the
//            other, times the source's own profile along the uniform axis;
//   SEPARABLE / LOW_RANK  t = sum of r products a(x) b(y) under a plane wave:
//            r(r+1)/2 pairs of 1D (cross-)WDF projections (RenderSeparable);
//   2D       anything else: a 2D wave solver on the full field.
// AUTO picks the method as RenderLine does (ChooseLineMethod) and says why,
// and from 8 wavelengths on renders every 4th (plus two held out) and
// interpolates the rest in lambda when the held-out error is within
// tolerance / 2 - saying so in the diagnostics.
#pragma once

#include <atomic>
#include <cmath>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "fringe/base/relative_l2.h"
#include "fringe/base/status.h"
#include "fringe/planning/regime.h"
#include "fringe/render/line_render.h"
#include "fringe/scene/scene.h"
#include "fringe/wave/propagation.h"

namespace fringe {

struct SensorDesc {
  double width = 0;   // m
  double height = 0;  // m (ignored for a line sensor, pixelsY = 1)
  int pixels_x = 0;
  int pixels_y = 1;
  bool integrate = false;  // pixel-area averages instead of point samples
};

enum class OutputKind { kIntensity, kRgb, kSpectral };
const char* OutputKindName(OutputKind kind);  // "INTENSITY", "RGB", "SPECTRAL"

// The request of SCENE.md as plain description types.
constexpr double kMinSamplingFactor = 0.25, kMaxSamplingFactor = 16;

struct SceneDesc {
  GratingDesc grating;
  SourceDesc source = PlaneWave{};
  std::optional<SpectrumDesc> spectrum;  // empty: one wavelength, 550 nm
  std::vector<ElementDesc> elements;
  double distance = 0;  // m
  SensorDesc sensor;
  Method method = Method::kAuto;
  double tolerance = 0.01;
  OutputKind output = OutputKind::kIntensity;
  // The grating grid relative to the sampling rule (0.25..16; 2 = twice as
  // fine): for convergence studies; AUTO's choice of method is unchanged.
  double sampling_factor = 1.0;
  // Whether the scene gave samplingFactor (even 1): a method asked for by
  // name then renders at it as given, without the convergence ladder.
  bool sampling_factor_given = false;
  // AUTO, where it weighs the paraxial methods (FRESNEL or the WDF) by
  // predicted time, takes this one instead (AUTO otherwise): a render's
  // held-out wavelengths keep its first wavelengths' method, with all of
  // AUTO's checks. Not a scene field.
  Method paraxial_preference = Method::kAuto;
};

// Limits a server sets from its flags (RESOURCE_EXHAUSTED names the limit).
struct RenderLimits {
  long long max_pixels = 16LL << 20;  // pixelsX * pixelsY
  int max_wavelengths = 256;
  int max_grating_samples = 1 << 15;         // per axis
  long long max_wdf_bytes = 1LL << 30;       // phase-space memory of one WDF render
  long long max_window_samples = 1LL << 26;  // 2D wave solvers
};

// One solver pass a render would make, as a dry run (PlanScene) records it:
// the executors choose their method and grid exactly as they would, add
// what that costs here, and stop before the work.
struct PlannedPass {
  std::string what;  // "a line render along x", "the 2D field", ...
  Method method = Method::kAuto;
  double sampling_factor = 1;
  int samples_x = 0, samples_y = 0;  // the grating grid (0: none along that axis)
  int wavelengths = 0;               // rendered in this pass
  int components = 1;                // coherent parts of the source summed
  double seconds = 0;                // predicted, single-threaded
  double bytes = 0;                  // working memory held at once
  bool factored = false;             // the low-rank WDF: t factored at render
};

struct RenderOptions {
  int threads = 0;
  RenderLimits limits;
  // Called with a stage name and the fraction done (0..1).
  std::function<void(const std::string& stage, double fraction)> progress;
  // Checked between wavelengths: set to stop with CANCELLED.
  const std::atomic<bool>* cancel = nullptr;
  PreparedWdfStore* store = nullptr;  // the server's WDF cache, if any
  // Set: a dry run. Nothing is rendered or stored; each solver pass the
  // render would make is appended here, and the image has no pixels.
  std::vector<PlannedPass>* plan = nullptr;
  // Set: a convergence ladder's comparison render, whose pixels alone are
  // read; FRESNEL's own check of its paraxial error (and its NON_PARAXIAL
  // warning) is skipped, and not priced by a dry run.
  bool comparison = false;
  // Set: AUTO's line choices are taken from this tape, a plan's
  // (RenderPlanned), rather than made again; a dry run records its own.
  DecisionTape* decisions = nullptr;
};

enum class Dimension { k1D, kSeparable, kLowRank, k2D };
const char* DimensionName(Dimension d);  // "1D", "SEPARABLE", "LOW_RANK", "2D"

struct RenderDiagnostics {
  Method method = Method::kAuto;  // the method used
  std::string reason;             // why (AUTO), or "as requested"
  Dimension dimension = Dimension::k2D;
  std::string dimension_reason;
  int rank = 1;  // terms of t (LOW_RANK)
  int grating_samples_x = 0, grating_samples_y = 0;
  double grating_pitch_x = 0, grating_pitch_y = 0;  // m
  int wavelengths = 0;                              // in the spectrum
  int wavelengths_rendered = 0;  // AUTO may render fewer and interpolate the rest
  std::string wavelength_reason;
  double wavelength_interpolation_error = 0;  // relative L2 on held-out wavelengths
  int coherent_components = 1;
  bool achromatic_wdf = false;
  std::size_t wdf_bytes = 0;   // WDF: phase space held at once (a band, or a block of its rows)
  int wdf_rows_per_block = 0;  // WDF: rows of a block when the band was not held (0: held)
  double fresnel_number = 0;   // D^2 / (4 lambda z) of the light (regime.h), any method
  double max_angle = 0;        // rad, the steepest direction present (regime.h)
  double estimated_error = 0;  // relative L2
  std::string error_basis;
  // Parts of estimated_error: the extended source's rule (or its coherence
  // on the WDF's lags), and the light a WDF's narrowed band leaves out.
  double source_error = 0, band_error = 0;
  double most_negative = 0;  // min / max of the intensity if negative
  std::vector<Warning> warnings;
  std::vector<StoreTier> store_uses;  // each prepared WDF: computed, or a cache tier
  // A dry run (RenderOptions::plan): the doublings the convergence ladder
  // may add where its check fails (0: no ladder).
  int ladder_refinements = 0;
  // The sensor's point samples cannot resolve the finest fringes (its
  // UNDERSAMPLED warning): the ladder checks on an offset grid too.
  bool sensor_aliases = false;
  // A WDF's paraxial rays' landing is checked on the result (its slices, or
  // a paraxial mapping): measured at render, as FRESNEL's.
  bool landing_checked = false;
  // A dry run: AUTO weighed the low-rank WDF against FRESNEL by forecast
  // (RankAwareChoice), which the render prices again on what the factoring
  // finds (the plan lists it as a check).
  bool rank_forecast = false;
  // Rendered from a plan (RenderPlanned): AUTO's line choices taken from
  // the plan, and those made at render (decision_tape.h says which; -1:
  // not rendered from a plan).
  int plan_decisions_taken = -1, decisions_made_at_render = -1;
};

struct RenderedImage {
  int width = 0, height = 0, channels = 1;
  std::vector<float> pixels;               // row-major from the top row, channel fastest
  std::vector<std::string> channel_names;  // "Y" / "R","G","B" / "550nm"...
  std::vector<double> wavelengths;         // m, the spectrum used
  RenderDiagnostics diagnostics;
};

// The source's intensity along the uniform axis of a 1D scene after free
// space over `length`, at the axis's points: 1 for a plane wave, d / (d + L)
// for a point or extended source (a cylindrical factor, paraxially
// uniform), a 1D Gaussian profile for a beam. Normalised to 1 at the
// grating's centre. A 1D render is its line render times this.
std::vector<double> FreeAxisFactor(const SourceDesc& source, double lambda, double length,
                                   const Grid1D& axis);

// Validates the scene (errors name the field and the limit) before any work.
Status ValidateScene(const SceneDesc& scene, const RenderLimits& limits);

// The grid the 2D wave solvers sample `t` on to give the field at the
// points `sensor` between lambda_min and lambda_max, through free space or
// the scene's elements (there, what their Collins integral needs).
// Errors: INVALID_ARGUMENT for an unbounded t or bad elements;
// RESOURCE_EXHAUSTED beyond limits.max_window_samples.
class Transmittance;
StatusOr<Grid2D> WaveGrid2D(const SceneDesc& scene, const Transmittance& t, double lambda_min,
                            double lambda_max, const Grid2D& sensor, const RenderLimits& limits);

// What RenderScene is made of, for renders that reuse work across scenes
// (sweep.h): the sensor's sample points along x (integrate: several per
// pixel), the image the contract asks for from spectral planes on the
// sensor's sample grid, and the scene's regime (regime.h) as every
// render reports it.
Grid1D SensorSamplesX(const SceneDesc& scene);
// The image's channels: 1 (INTENSITY), 3 (RGB), or one a wavelength.
int OutputChannels(const SceneDesc& scene);
StatusOr<RenderedImage> ComposeImage(const SceneDesc& scene, const Spectrum& spectrum,
                                     std::vector<std::vector<double>> spectral);
Regime SceneRegimeOf(const SceneDesc& scene, const Transmittance& t, const Spectrum& spectrum);
// CANCELLED ("render cancelled") once options.cancel is set, else OK.
Status CheckCancelled(const RenderOptions& options);

StatusOr<RenderedImage> RenderScene(const SceneDesc& scene, const RenderOptions& options = {});

}  // namespace fringe

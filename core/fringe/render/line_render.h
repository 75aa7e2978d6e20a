// Rendering a one-dimensional scene (a grating uniform along y, or the x
// factor of a separable one) onto a line sensor, by the WDF (the paper's
// light-propagation model: WDF of the field after the grating, free-space
// shear, projection) or by a wave solver, over a sampled spectrum.
//
// The WDF path models no more than the scene needs: an amplitude grating
// under a plane wave has an achromatic (x, u) WDF, computed and transformed
// once and sheared per wavelength (a tilt is a shift along u); a phase
// grating or a point source needs the WDF of each wavelength's field.
#pragma once

#include <atomic>
#include <functional>
#include <string>
#include <vector>

#include "fringe/phase_space/wdf_projection.h"
#include "fringe/phase_space/wdf_store.h"
#include "fringe/scene/colour.h"
#include "fringe/scene/scene.h"
#include "fringe/scene/spectrum.h"
#include "fringe/wave/propagation.h"

namespace fringe {

class DecisionTape;
class Transmittance;

// (A field added here joins LineDecisionKey, decision_tape.h: a plan's
// choice is taken only for the line it was made for.)
struct LineScene {
  GratingDesc grating;                // rendered along x; must be separable
  SourceDesc source = PlaneWave{};    // coherent: plane wave, point or Gaussian beam
  std::vector<ElementDesc> elements;  // propagate / lens / GRIN, in order, before `distance`
  Spectrum spectrum = DefaultSpectrum();
  double distance = 0;                      // m, grating to sensor
  Grid1D sensor;                            // sample positions along x (m)
  Method method = Method::kAuto;            // AUTO (the contract's default), WDF or a wave solver
  double tolerance = 0.01;                  // kAuto: relative L2 intensity error to meet
  RayMapping mapping = RayMapping::kExact;  // for kWdf
  double sampling_factor = 1.0;             // the grating grid relative to the rule (sampling.h)
  // Only the weighted sum over the spectrum is output (INTENSITY): FRESNEL's
  // NON_PARAXIAL warning, and so AUTO's exact re-render, judge that sum, not
  // each wavelength.
  bool sum_is_output = false;
  // AUTO's choice between FRESNEL and the WDF, where both meet the
  // tolerance, taken as given (SceneDesc::paraxial_preference).
  Method paraxial_preference = Method::kAuto;
};

struct LineRenderOptions {
  int threads = 0;
  int max_samples = 1 << 15;                  // the grating grid's limit
  long long max_wdf_bytes = 1LL << 30;        // a WDF render's phase-space memory
  PreparedWdfStore* store = nullptr;          // keeps prepared WDFs between renders (a cache)
  const std::atomic<bool>* cancel = nullptr;  // checked between a streamed WDF's blocks
  std::function<void(double)> progress;       // a streamed WDF's share of blocks done
  // A dry run: the method, grid and source are chosen as for the render,
  // which then stops (no spectral planes) and says what it would cost.
  bool plan_only = false;
  // A ladder's comparison render (RenderOptions::comparison): FRESNEL's
  // whole self-check and its NON_PARAXIAL warning are skipped
  // (PropagationOptions::check_paraxial).
  bool comparison = false;
  // Set: AUTO's choice is taken from (or, in a dry run, recorded on) this
  // tape (decision_tape.h) rather than made again.
  DecisionTape* decisions = nullptr;
};

// Bytes a square WDF of `samples` grating samples (a phase-space picture,
// ComputeSceneWdf) is bounded by: N^2 doubles and as many complex values
// twice over. Line renders hold a compact band instead (WdfBandBytes).
double WdfRenderBytes(int samples);

// What AUTO chose for a line scene, why, and the error it expects.
struct MethodChoice {
  Method method = Method::kFresnel;
  std::string reason;             // one sentence a user can act on
  double estimated_error = 0;     // relative, of the chosen method's approximation
  std::string error_basis;        // what the estimate rests on
  double fresnel_number = 0;      // D^2 / (4 lambda z), D the grating's width
  double max_direction_sine = 0;  // the steepest ray from the grating to the sensor
  // AUTO: FRESNEL's own check (past 45 degrees, or a grating's orders
  // landing off) is predicted to flag this scene, so the fallback from a
  // WDF over its memory limit does not take it.
  bool fresnel_flagged = false;
};

// What an exact ANGULAR_SPECTRUM choice's estimate rests on.
inline constexpr const char* kAngularSpectrumBasis =
    "sampling only: the angular spectrum is exact scalar theory";

// `c` turned to the exact ANGULAR_SPECTRUM: its estimate is the sampling's
// (1e-3), its reason and regime kept for the caller to add to.
MethodChoice AngularSpectrumChoice(MethodChoice c);

// Predicted single-threaded seconds of a line render of `scene` (every
// wavelength) by FRESNEL and by the WDF, cold (computed and prepared) and
// warm (prepared, from the cache): one achromatic WDF under a plane wave;
// under an extended source FRESNEL sums its rule's points and the WDF
// prepares one coherence-weighted WDF per wavelength. 0 when the grid cannot
// be chosen. The WDF's band is narrowed to where the light lands within
// what the tolerance leaves beside `wdf_estimate` (the WDF's own error).
struct PredictedCosts {
  double fresnel_s = 0;  // +inf: an extended source past FRESNEL's limit of points
  // Of which FRESNEL's own check of its result (FresnelCheckTerms, with
  // `wdf_estimate` as its paraxial estimate): exact sums on every pixel cost
  // a white-light grating's 30 wavelengths 0.09 s where its transforms cost
  // 0.001 s, and AUTO had weighed the WDF (0.005 s) against the transforms.
  double fresnel_check_s = 0;
  // ANGULAR_SPECTRUM over the same points, each a transform of its window
  // (three times the light's reach on the sensor, angular_spectrum.cc).
  double angular_spectrum_s = 0;
  double wdf_cold_s = 0;
  double wdf_warm_s = 0;
  bool wdf_cached = false;  // `store` holds every WDF the render would prepare
};
PredictedCosts PredictCosts(const LineScene& scene, const Transmittance& t,
                            const PreparedWdfStore* store = nullptr, double wdf_estimate = 0);

// The cheapest method whose approximation error estimate meets
// scene.tolerance: FRAUNHOFER (dropped phase pi a^2 / (lambda z)), then the
// paraxial methods (Fresnel phase error pi a^4 / (4 lambda z^3)) - the WDF
// where one achromatic WDF serving several wavelengths is predicted cheaper
// (PredictCosts), else FRESNEL - then
// ANGULAR_SPECTRUM, exact, for everything else (steep orders, high Fresnel
// numbers, sub-wavelength periods).
// With a store, a WDF it already holds is weighed at its warm cost.
StatusOr<MethodChoice> ChooseLineMethod(const LineScene& scene,
                                        const PreparedWdfStore* store = nullptr);

// A paraxial first-order system (the scene's elements, then free space of
// matrix m) along x of `t`: FRESNEL as the Collins integral of its ray
// matrix, its error the paraxial model's sin^2(theta) / 2 at the steepest
// ray leaving it (theta' = c x + d theta at the grating's edge, theta the
// source's tilt plus the grating's main spread at lambda_max).
struct RayMatrix;
// along_y: the same along y (its half height, no period: for a t without a
// transposed description, a disk, pinholes, a mask).
MethodChoice SystemChoice(const Transmittance& t, const SourceDesc& source, const RayMatrix& m,
                          double lambda_min, double lambda_max, double distance,
                          std::size_t elements, bool along_y = false);

// The field just after the grating: the incident field times t's samples
// (taken once per wavelength: cell-averaging t had been most of each of an
// extended source's points).
Field1D FieldAfterGrating(const Field1D& t, const SourceDesc& source, double lambda);

// The line's grid rule (sampling.h's ChooseRenderGrid) for `scene` at
// `factor` times the sampling: the directions reaching the sensor, the
// source's tilt, at least the grating's own main lobe.
StatusOr<Grid1D> LineGridRule(const LineScene& scene, const Transmittance& t, double factor,
                              int max_samples);

// What a method asked for by name costs in error on a free-space line
// scene: the regime (Fresnel number, steepest direction) and the estimate of
// that method's approximation, as a requested line render reports it (the
// 2D paths use it along each axis).
// Errors: INVALID_ARGUMENT for a bad grating or source.
StatusOr<MethodChoice> RequestedLineChoice(const LineScene& scene);

struct LineRender {
  std::vector<std::vector<double>> spectral;  // per wavelength, on the sensor
  std::vector<double> intensity;              // weighted mean over the spectrum
  std::vector<LinearRGB> rgb;                 // linear sRGB (empty without a visible wavelength)
  Grid1D grating_grid;                        // the sampling used
  bool achromatic_wdf = false;                // one WDF served every wavelength
  int coherent_components = 1;                // mutually incoherent source parts summed
  double source_error = 0;                    // an extended source's part of choice.estimated_error
  double band_error = 0;      // WDF: the light its narrowed band leaves out (part of the estimate)
  double most_negative = 0;   // worst over wavelengths (WDF)
  double mapping_shift = 0;   // WDF: largest |exact - paraxial| ray landing difference (m)
  std::size_t wdf_bytes = 0;  // WDF: the largest prepared phase space's bytes
  // WDF: rows of each block when the band was over max_wdf_bytes and was
  // made and projected a block at a time (ProjectInRowBlocks; 0: held whole).
  int wdf_rows_per_block = 0;
  double wdf_band_bytes = 0;          // WDF: what holding its whole band needs (WdfBandBytes)
  // WDF: its paraxial rays' landing (the slices', or a paraxial mapping's)
  // is checked on the result; the slices over the tolerance are sheared.
  bool landing_checked = false;
  std::vector<Warning> warnings;      // each code once
  MethodChoice choice;                // the method used (AUTO's pick, or the one asked for)
  double predicted_seconds = 0;       // plan_only: single-threaded, every wavelength
  double predicted_check_seconds = 0;  // of which FRESNEL's own check (not in a comparison)
  double predicted_bytes = 0;         // plan_only: the solver's working memory
  std::vector<StoreTier> store_uses;  // where each prepared WDF came from
};

// With elements the scene is a paraxial first-order system (ray_matrix.h):
// WDF projects the grating's WDF through the system's ray matrix (always the
// paraxial mapping), FRESNEL evaluates its Collins integral; AUTO picks
// FRESNEL; other methods are refused.
// Errors: INVALID_ARGUMENT for a non-separable grating, an unsupported
// source, a bad distance or element, or a wave solver other than FRESNEL
// with elements; RESOURCE_EXHAUSTED beyond max_samples.
StatusOr<LineRender> RenderLine(const LineScene& scene, const LineRenderOptions& options = {});

}  // namespace fringe

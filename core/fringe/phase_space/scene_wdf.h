// A scene's grating in phase space, for the service's ComputeWdf and
// RenderRays: the WDF of the field just after the grating (incident x t) at
// one wavelength, and ray batches sampled from it (SCENE.md "ray batches").
#pragma once

#include <functional>
#include <memory>

#include "fringe/phase_space/phase_space.h"
#include "fringe/phase_space/rays.h"
#include "fringe/render/render.h"

namespace fringe {

struct SceneWdf {
  PhaseSpace2D wdf;  // W(x, u) of the field's x factor
  double wavelength = 0;
  bool x_factor = true;  // false: a non-separable t, cut along y = 0
  bool at_sensor = false;
};

// The WDF along x at the spectrum's first wavelength, on a grid that carries
// the directions reaching the sensor (as RenderLine chooses it) or, with
// samples > 0, exactly that many samples over the grating. at_sensor: the
// same field's WDF at the sensor plane instead, after free space over the
// scene's distance (wdf_transport.h; the paper's Figure 3b): x at the
// sensor's pixels, the directions that reach them at the pitch the shear
// needs (ChooseWdfColumns), the exact ray map (x + z tan(asin(lambda u)));
// over u it is the intensity there.
// Behind elements: the WDF of the field their Collins integral gives at the
// sensor (each pixel the mean of 4 points), x at the pixels, u over the
// band they carry (the paper's Figure 3c).
// Errors: the scene's validation errors; RESOURCE_EXHAUSTED beyond
// limits.max_wdf_bytes; INVALID_ARGUMENT at the sensor when its pixels are
// too coarse for the directions reaching them behind elements (naming
// sensor.pixelsX and the count needed).
StatusOr<SceneWdf> ComputeSceneWdf(const SceneDesc& scene, int samples,
                                   const RenderLimits& limits = {}, bool at_sensor = false);

// The 4D WDF W(x, y, u, v) of the field just after the grating (issue 17):
// t(x, y) times the source's field, at the spectrum's first wavelength, on
// samples_x x samples_y cell centres over the grating's bounds (0: 24, and
// samples_y 0 takes samples_x's),
// its frequencies WdfFrequencyGrid's along each axis. Under an extended
// source, its coherent points' WDFs weighed (the WDF is linear in the
// mutual intensity). The paper's Figure 7.
struct SceneWdf4D {
  PhaseSpace4D wdf;
  double wavelength = 0;
  int source_parts = 1;  // coherent parts summed
  double bytes() const { return static_cast<double>(wdf.values.size() * sizeof(float)); }
  // For the tiers that outlive a process (wdf_store.h's Serializable);
  // Deserialize checks every size (DATA_LOSS).
  std::string Serialize() const;
  static StatusOr<SceneWdf4D> Deserialize(std::string_view bytes);
};
inline constexpr int kDefaultWdf4DSamples = 24;    // 24^4 floats: 1.3 MB, within a reply
inline constexpr int kMaxWdf4DSamples = 128;       // per axis: 128^4 floats is 1 GB
inline constexpr int kMaxWdf4DSourcePoints = 256;  // an extended source's, each a 4D WDF
// Errors: the scene's validation errors; INVALID_ARGUMENT for samples
// outside 0..kMaxWdf4DSamples or a grating unbounded along an axis;
// RESOURCE_EXHAUSTED beyond limits.max_wdf_bytes (or an extended source
// needing more points than the server allows).
// at_sensor: the same at the sensor plane instead, after free space over
// the scene's distance (the paper's Figure 3b in 4D): the cells over the
// sensor, each the mean of the field ANGULAR_SPECTRUM gives at 4 x 4 points
// in it; over (u, v) it is that field's intensity. Behind elements, the
// field their Collins integral gives there (the paper's Figure 3c: phase
// space after a lens, sheared along (u, v) by -x / (lambda f)).
StatusOr<SceneWdf4D> ComputeSceneWdf4D(const SceneDesc& scene, int samples_x, int samples_y,
                                       const RenderLimits& limits = {}, bool at_sensor = false);
// The same through `store` (the server's WDF cache; null: computed): a
// scene asked before is found in whichever tier holds it (memory, disk,
// redis), under a key of everything the WDF depends on (the grating, the
// source, the first wavelength, the samples, the source rule's tolerance;
// at the sensor also the distance, the elements, the sensor and the
// sampling factor).
struct FoundSceneWdf4D {
  std::shared_ptr<const SceneWdf4D> wdf;
  StoreTier tier = StoreTier::kComputed;
};
StatusOr<FoundSceneWdf4D> FindOrComputeSceneWdf4D(const SceneDesc& scene, int samples_x,
                                                  int samples_y, const RenderLimits& limits,
                                                  bool at_sensor, PreparedWdfStore* store);

// Rays leaving the grating, sampled from the compact WDF of each coherent
// stream of the scene: each wavelength, and under an extended source each
// point of its Gaussian rule (1D scenes), weights times the spectrum's and
// the rule's weights (so binning them gives the INTENSITY output):
//   1D scenes: RaySampler of each stream's W(x, u) (y = 0, dirY = 0,
//   weights per metre of y);
//   separable 2D scenes under a plane wave: x and y rays of W(x, u) and
//   W(y, v) paired by PairRays (weights per pixel area, m^2 at the sensor);
//   every other 2D scene (a grating that is not separable, or a source
//   that is not a plane wave: point, Gaussian, rotating beam, each point of
//   an extended source's rule): RaySampler4D of the field's 4D WDF on the
//   2D wave solvers' grid, band-limited, only the rays that reach the
//   sensor (and a strip two pixels wide around it) (weights as above).
// Every ray carries an equal share of the |W| power (signed); the count is
// split over streams by their |W| power, and each stream's rays are drawn
// systematically in the order they land on the scene's sensor.
//
// The count: options.count when > 0, exactly (less a 2D scene's evanescent
// pairs); else the fewest (doubling
// from pixels / tolerance) whose binning on the scene's sensor, pixel
// averages, meets `tolerance` (0: the scene's) against the scene's own
// render with sensor.integrate, measured, not predicted. The plan says
// that binned error, the render's own estimate, and warns UNDERSAMPLED
// where the count was too few (the count asked for, or max_rays).
class RaySampler4D;
struct RayStream {
  double wavelength = 0, weight = 1;
  PhaseSpace2D wx, wy;  // wy: separable 2D scenes only
  std::unique_ptr<RaySampler> x, y;
  std::unique_ptr<RaySampler4D> xy;  // the other 2D scenes: their 4D WDF's rays
  RayStream();
  ~RayStream();
  double power() const;  // weight x sum |W| (x sum |W_y|): its share of the rays
};

struct RayPlan {
  bool two_d = false;
  double distance = 0;
  Grid1D sensor_x, sensor_y;
  std::uint64_t seed = 1;
  std::vector<std::unique_ptr<RayStream>> streams;
  std::vector<std::int64_t> counts;  // rays per stream
  std::int64_t rays = 0;
  double binned_error = -1;  // relative L2 against the render; < 0: not measured
  double render_error = 0;   // the render's own estimatedError
  std::string render_basis;  // and what it rests on
  std::string error_basis;
  std::vector<Warning> warnings;
};

StatusOr<RayPlan> PlanSceneRays(const SceneDesc& scene, const RaySamplingOptions& options,
                                long long max_rays, const RenderLimits& limits = {},
                                double tolerance = 0);

// The plan's rays, stream by stream, in batches of at most `batch` rays to
// `sink` (false: stop, CANCELLED).
Status EmitRays(const RayPlan& plan, std::size_t batch,
                const std::function<bool(const RayBatch&)>& sink);

// PlanSceneRays and EmitRays into one batch.
StatusOr<RayBatch> SceneRays(const SceneDesc& scene, const RaySamplingOptions& options,
                             long long max_rays, const RenderLimits& limits = {},
                             double tolerance = 0);

}  // namespace fringe

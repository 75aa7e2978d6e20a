// Sweeps: one scene rendered over many values of one parameter (the
// distance: a Talbot carpet, a focus; the incidence angle; a point source's
// position; the wavelength), one plane at a time, each plane streamed to the
// caller as it is made and then dropped (the sweep holds no plane after its
// callback returns).
//
// One method serves the whole sweep, chosen so that every plane meets the
// tolerance: a method named by the scene, else the most exact of AUTO's
// choices over the planes (the worst plane decides). Where the work of one
// plane serves the others it is done once:
//   a line scene swept in distance (bounded grating, a plane wave, point
//       source or Gaussian beam, free space, a line sensor): the grating's
//       field and its angular spectrum are made once per wavelength
//       (AngularSpectrumLine) and each plane costs its transfer function
//       and one inverse transform; ANGULAR_SPECTRUM, exact at every plane.
//       Its planes are checked against single renders of the first and
//       last planes (whose sampling the line's is), and each plane's
//       estimate is what those renders estimate plus the largest
//       difference found;
//   the same line swept in a plane wave's angle, or in wavelength (a
//       grating that does not depend on it): the grating's field at normal
//       incidence and its spectrum once, each plane the transfer function
//       at its tilted directions and wavelength and one inverse transform
//       (AngularSpectrumLine::At(z, sine, wavelength)); checked the same way. Where a
//       check puts the shared planes over the tolerance (steep tilts), the
//       sweep renders each plane as its own scene instead, and says so;
//   the same line by WDF (named), swept in distance or in a plane wave's
//       angle: the WDF of the grating's field at normal incidence, on the
//       columns any plane's rays use (ChooseWdfColumns at the first and
//       last planes, the finer u step), once per wavelength, and each plane
//       its shear and projection (ShearableWdf::Project, the tilt an
//       offset along u); checked the same way;
//   an unbounded periodic grating swept in distance under a plane wave:
//       its orders' coefficients are made once per wavelength
//       (PeriodicOrders) and each plane is their phases and sum;
//   anything else: each plane is a render of its own scene by the sweep's
//       method, reusing what the caches hold (the prepared WDF in the
//       server's store, the angular spectrum's transfer functions).
#pragma once

#include <functional>
#include <string>
#include <vector>

#include "fringe/base/status.h"
#include "fringe/render/render.h"

namespace fringe {

enum class SweepParameter { kDistance, kAngleX, kSourceX, kWavelength };
const char* SweepParameterName(SweepParameter p);  // "DISTANCE", "ANGLE_X", ...
// The scene field a plane's value replaces ("distance", "source.planeWave.angleX", ...).
const char* SweepFieldName(SweepParameter p);
// The unit of its values ("m", "rad").
const char* SweepUnit(SweepParameter p);

constexpr int kMaxSweepPlanes = 4096;

// count values evenly from first to last (count 1: first alone).
struct SweepAxis {
  SweepParameter parameter = SweepParameter::kDistance;
  double first = 0;
  double last = 0;
  int count = 0;
};

double SweepValue(const SweepAxis& axis, int index);
// The scene of plane `index`: the swept field set to its value.
SceneDesc SweepPlaneScene(const SceneDesc& scene, const SweepAxis& axis, int index);

// INVALID_ARGUMENT naming the field (axis.count, axis.first, axis.last, or
// a plane's scene field with the plane named) for an empty, reversed or
// non-finite range, more planes than max_planes, a parameter the scene's
// source cannot take, or a plane whose scene is invalid.
Status ValidateSweep(const SceneDesc& scene, const SweepAxis& axis, const RenderLimits& limits,
                     int max_planes = kMaxSweepPlanes);

// The sweep's method and how its planes are made, said before the first.
struct SweepChoice {
  Method method = Method::kAuto;
  std::string reason;
  // The line carpet's: one angular spectrum (or an unbounded grating's
  // orders, or a WDF) per wavelength serves every plane.
  bool shared = false;
  std::string reuse;             // what is made once and what each plane costs
  int planned_planes = 0;        // planes planned to choose the method (AUTO)
  double predicted_seconds = 0;  // single-threaded, every plane (0: not predicted)
  int width = 0, height = 0, channels = 0;  // every plane's image
};

struct SweepResult {
  SweepChoice choice;
  int planes = 0;
  // The shared-spectrum sweep's planes against single renders of the
  // checked planes (relative L2, largest; -1: no check ran).
  double check_difference = -1;
  std::vector<int> checked_planes;
  double compute_seconds = 0;
};

struct SweepSink {
  // Before the first plane; false stops the sweep (CANCELLED).
  std::function<bool(const SweepChoice&)> start;
  // Each plane in order, its image moved in; false stops the sweep.
  std::function<bool(int index, double value, RenderedImage&& plane)> plane;
};

// Errors: ValidateSweep's; the first plane's render error (naming the
// plane); CANCELLED when options.cancel is set or a callback returns false.
StatusOr<SweepResult> RenderSweep(const SceneDesc& scene, const SweepAxis& axis,
                                  const RenderOptions& options, const SweepSink& sink,
                                  int max_planes = kMaxSweepPlanes);

// The method and reuse RenderSweep would take, without rendering.
StatusOr<SweepChoice> PlanSweep(const SceneDesc& scene, const SweepAxis& axis,
                                const RenderOptions& options, int max_planes = kMaxSweepPlanes);

}  // namespace fringe

// Plain description records of a scene, mirroring ../shared/SCENE.md (the
// fringe.v1 contract). SI units throughout: lengths and wavelengths in metres,
// angles in radians. Parsers (the server's proto conversion, the CLI) fill
// these; factories such as MakeTransmittance() validate them and build the
// runtime objects.
#pragma once

#include <cstdint>
#include <variant>
#include <vector>

namespace fringe {

// Which axis a periodic grating varies along. kX (the default): lines parallel
// to y, t varies with x. kY: lines parallel to x. kXY: crossed, t(x) t(y).
enum class Orientation { kX, kY, kXY };
enum class AmplitudeProfile { kBinary, kSinusoidal };
enum class PhaseProfile { kBinary, kSinusoidal, kBlazed };
enum class CodedPattern { kMura, kRandom };

struct RectAperture {
  double width = 0;   // m, along x
  double height = 0;  // m, along y
};

struct CircularAperture {
  double diameter = 0;  // m
};

// One-dimensional: unbounded along y.
struct Slit {
  double width = 0;  // m
};

// One-dimensional: two slits centred at +-separation/2.
struct DoubleSlit {
  double width = 0;       // m, each slit
  double separation = 0;  // m, centre to centre
};

struct Point2 {
  double x = 0;  // m
  double y = 0;  // m
};

// Circular pinholes of one diameter (Young's experiment: two centres).
struct Pinholes {
  double diameter = 0;          // m
  std::vector<Point2> centers;  // m; the holes must not overlap
};

// t in [0, 1]. BINARY: open for a fraction dutyCycle of each period, centred
// on x = 0. SINUSOIDAL: t = (1 + cos(2 pi x / period)) / 2.
struct AmplitudeGrating {
  double period = 0;        // m
  double duty_cycle = 0.5;  // open fraction (BINARY)
  AmplitudeProfile profile = AmplitudeProfile::kBinary;
  double width = 0;   // m, illuminated patch along x (0 = unbounded)
  double height = 0;  // m, along y (0 = unbounded)
  Orientation orientation = Orientation::kX;
};

// |t| = 1, t = exp(i phi). The peak phase Phi(lambda) is
// 2 pi (refractiveIndex - 1) reliefDepth / lambda when reliefDepth > 0, else
// phaseDepth * designWavelength / lambda (a non-dispersive relief).
// BINARY: phi = Phi on the dutyCycle part of each period (centred on 0), else 0.
// SINUSOIDAL: phi = (Phi / 2) cos(2 pi x / period).
// BLAZED: phi = Phi * frac(x / period) (a sawtooth; Phi = 2 pi puts all power
// in order +1).
struct PhaseGrating {
  double period = 0;  // m
  PhaseProfile profile = PhaseProfile::kBinary;
  double relief_depth = 0;            // m
  double refractive_index = 1.5;      // of the relief material
  double phase_depth = 0;             // rad, at design_wavelength
  double design_wavelength = 550e-9;  // m
  double duty_cycle = 0.5;            // BINARY
  double width = 0;                   // m (0 = unbounded)
  double height = 0;                  // m (0 = unbounded)
  Orientation orientation = Orientation::kX;
};

// A square mask of cells x cells open/opaque cells of side cellSize, centred.
// MURA needs cells prime with cells % 4 == 1; RANDOM opens each cell with
// probability fillFactor from a seeded generator (same seed, same mask).
struct CodedAperture {
  CodedPattern pattern = CodedPattern::kMura;
  double cell_size = 0;  // m
  int cells = 0;         // per side
  double fill_factor = 0.5;
  std::uint64_t seed = 0;
};

// A decoded image mask: one cell per pixel of side pixelPitch, centred, row 0
// at the top (+y). amplitude in [0, 1] (empty: all 1); phase in [0, 1] of a
// full turn (empty: all 0), i.e. PNG 0..255 -> 0..2 pi.
struct ImageMask {
  int width = 0;                 // pixels
  int height = 0;                // pixels
  std::vector<float> amplitude;  // width * height, row-major from the top row
  std::vector<float> phase;      // same layout
  double pixel_pitch = 0;        // m
};

using GratingDesc = std::variant<RectAperture, CircularAperture, Slit, DoubleSlit, Pinholes,
                                 AmplitudeGrating, PhaseGrating, CodedAperture, ImageMask>;

// ---------------------------------------------------------------- source

// A plane wave whose direction makes angles angleX, angleY with the axis in
// the x-z and y-z planes: t is multiplied by exp(i 2 pi (x sin ax + y sin ay) / lambda).
struct PlaneWave {
  double angle_x = 0;  // rad
  double angle_y = 0;  // rad
};

// A point source at (x, y) a distance upstream of the grating (> 0).
struct PointSource {
  double x = 0;         // m
  double y = 0;         // m
  double distance = 0;  // m, > 0
};

// A spatially incoherent uniform disk of `diameter`, centred on the axis a
// `distance` upstream: partial coherence (paper Eq 13).
struct ExtendedSource {
  double diameter = 0;  // m
  double distance = 0;  // m, > 0
};

// A Gaussian beam of 1/e^2 intensity radius `waist` at its waist, the waist
// lying waistDistance upstream of the grating (0: the waist is on the grating;
// negative: downstream, a converging beam).
struct GaussianBeam {
  double waist = 0;           // m
  double waist_distance = 0;  // m
};

// The paper's rotating beam (Figure 7): LG(0,0) + LG(0,2) of one waist,
// whose two-lobed intensity rotates with propagation (their Gouy phases
// differ by 2 psi) and which carries orbital angular momentum. Placed like
// GaussianBeam; 1.0 at the beam's centre.
struct RotatingBeam {
  double waist = 0;           // m
  double waist_distance = 0;  // m
};

// Default: a plane wave at normal incidence.
using SourceDesc = std::variant<PlaneWave, PointSource, ExtendedSource, GaussianBeam, RotatingBeam>;

// ---------------------------------------------------------------- elements

// Optical elements between the grating and the sensor, in order (SCENE.md
// `elements`); the scene's distance is then the last gap before the sensor.
struct PropagateElement {
  double distance = 0;  // m
};
struct LensElement {
  double focal_length = 0;  // m; thin, paraxial: phase -pi r^2 / (lambda f)
};
struct GrinElement {
  double length = 0;  // m
  double pitch = 0;   // m, the length of one full period of the quadratic-index medium
};
using ElementDesc = std::variant<PropagateElement, LensElement, GrinElement>;

// ---------------------------------------------------------------- spectrum

enum class IlluminantName { kD65, kA, kE };

// Explicit wavelengths (m) with optional relative weights (empty: equal).
struct WavelengthList {
  std::vector<double> wavelengths;
  std::vector<double> weights;
};

// `count` wavelengths spread evenly over [min, max] (m), at the midpoints of
// equal bins, each weighted by the spectral power of its bin.
struct Band {
  double min = 400e-9;
  double max = 700e-9;
  int count = 1;
};

struct Illuminant {
  IlluminantName name = IlluminantName::kD65;
  double min = 380e-9;
  double max = 780e-9;
  int count = 30;
};

struct Blackbody {
  double temperature = 5500;  // K
  double min = 380e-9;
  double max = 780e-9;
  int count = 30;
};

// Default: one wavelength, 550 nm.
using SpectrumDesc = std::variant<WavelengthList, Band, Illuminant, Blackbody>;

}  // namespace fringe

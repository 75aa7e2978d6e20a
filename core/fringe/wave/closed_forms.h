// Closed-form diffraction results (PHYSICS.md "Closed forms to test against"):
// the references the solvers, the WDF and the benchmarks are judged by.
// Intensities are relative to the incident plane wave.
#pragma once

namespace fringe {

// Fresnel diffraction of a unit plane wave by a slit [lo, hi] (1D, uniform
// along y), at lateral position x a distance z downstream:
//   I = 1/2 |F(s2) - F(s1)|^2, s = sqrt(2 / (lambda z)) (edge - x), F = C + iS.
double SlitFresnelIntensity(double lo, double hi, double wavelength, double z, double x);

// A centred rectangular aperture (Fresnel): the product of two slit factors.
double RectFresnelIntensity(double width, double height, double wavelength, double z, double x,
                            double y);

// On-axis intensity behind a circular aperture of radius a:
// Fresnel 4 sin^2(pi N / 2), N = a^2 / (lambda z); exact Rayleigh-Sommerfeld
// |1 - (z / R) exp(ik(R - z))|^2, R = sqrt(z^2 + a^2).
double CircularOnAxisFresnel(double radius, double wavelength, double z);
double CircularOnAxisExact(double radius, double wavelength, double z);

// Talbot self-imaging distance of a grating of period d: paraxial 2 d^2 /
// lambda; exact (first-order rephasing) lambda / (1 - sqrt(1 - lambda^2 / d^2)).
double TalbotDistanceParaxial(double period, double wavelength);
double TalbotDistanceExact(double period, double wavelength);

// The first zero of the Airy pattern, 1.21967 lambda z / D (Fraunhofer).
double AiryFirstZero(double diameter, double wavelength, double z);

}  // namespace fringe

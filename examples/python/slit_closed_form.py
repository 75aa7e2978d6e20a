#!/usr/bin/env python3
"""A slit's Fresnel pattern from a fringe-server against the closed form:
a 0.1 mm slit at 5 cm in 550 nm light (Fresnel number 0.09), whose
intensity is (1/2) |integral of exp(i pi t^2 / 2) dt|^2 over the slit's
Fresnel-scaled edges v = (x' - x) sqrt(2 / (lambda z)). Plots both and
their difference, and prints the relative L2 error against the tolerance
the render was asked for.

    /usr/bin/python3 examples/python/slit_closed_form.py [--server HOST:PORT] [-o slit.png] [--check]

--check exits 1 where the error is over the tolerance."""
import argparse
import sys

import matplotlib
import numpy as np

import fringe

WIDTH, DISTANCE, WAVELENGTH, TOLERANCE = 100e-6, 0.05, 550e-9, 0.01
SCENE = {
    "description": "A 0.1 mm slit at 5 cm, a line sensor (1D), against its closed form.",
    "grating": {"slit": {"width": WIDTH}},
    "spectrum": {"wavelengths": [WAVELENGTH]},
    "distance": DISTANCE,
    "sensor": {"width": 4e-3, "pixelsX": 1024},
    "tolerance": TOLERANCE,
}


def closed_form(x):
    """The slit's intensity at x (m), relative to the incident plane wave."""
    scale = np.sqrt(2.0 / (WAVELENGTH * DISTANCE))
    nodes, weights = np.polynomial.legendre.leggauss(64)
    panels = 16  # the integrand turns ~7 times over the slit at 2 mm
    total = np.zeros_like(x, dtype=complex)
    for p in range(panels):
        lo = -WIDTH / 2 + WIDTH * p / panels
        hi = lo + WIDTH / panels
        v1, v2 = (lo - x) * scale, (hi - x) * scale
        t = 0.5 * (v2 - v1)[:, None] * nodes[None, :] + 0.5 * (v1 + v2)[:, None]
        total += 0.5 * (v2 - v1) * (np.exp(0.5j * np.pi * t ** 2) @ weights)
    return 0.5 * np.abs(total) ** 2


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--server", help="HOST:PORT (default: $FRINGE_SERVER, else "
                        "localhost:50051)")
    parser.add_argument("-o", "--output", default="slit.png", help="the PNG to write")
    parser.add_argument("--check", action="store_true", help="exit 1 over the tolerance")
    args = parser.parse_args()
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    with fringe.Client(args.server) as client:
        r = client.render(SCENE)
    rendered = r.image[0, :, 0]
    exact = closed_form(r.x)
    error = float(np.linalg.norm(rendered - exact) / np.linalg.norm(exact))

    fig, (top, bottom) = plt.subplots(2, 1, figsize=(9, 6), sharex=True,
                                      gridspec_kw={"height_ratios": [3, 1]},
                                      constrained_layout=True)
    mm = r.x * 1e3
    top.plot(mm, exact, "k-", lw=2.5, alpha=0.35, label="closed form (Fresnel integrals)")
    top.plot(mm, rendered, "C0-", lw=1, label="fringe: %s" % r.method)
    top.set_ylabel("intensity (incident beam = 1)")
    top.set_title("0.1 mm slit at 5 cm, 550 nm (N = %.2g)\nrelative L2 error %.2g "
                  "against the closed form (tolerance %g; the server estimated %.2g)"
                  % (r.metadata["fresnelNumber"], error, TOLERANCE,
                     r.metadata["estimatedError"]))
    top.legend()
    bottom.plot(mm, rendered - exact, "C3-", lw=1)
    bottom.set_xlabel("x (mm)")
    bottom.set_ylabel("difference")
    fig.savefig(args.output, dpi=110)
    print("slit: %s, relative L2 error %.3g against the closed form (tolerance %g, "
          "estimated %.3g); wrote %s" % (r.method, error, TOLERANCE,
                                         r.metadata["estimatedError"], args.output))
    return 1 if args.check and error > TOLERANCE else 0


if __name__ == "__main__":
    try:
        sys.exit(main())
    except fringe.FringeError as e:
        sys.exit("slit_closed_form: %s" % e)

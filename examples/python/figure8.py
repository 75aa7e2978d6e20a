#!/usr/bin/env python3
"""The paper's Figure 8: a 0.5 mm square aperture's diffraction at three
depths (near field N = 22.7, mid N = 2.27, far N = 0.227), rendered by a
fringe-server and plotted side by side, axes in millimetres, each with its
colour bar and the method AUTO chose.

    /usr/bin/python3 examples/python/figure8.py [--server HOST:PORT] [-o figure8.png]

The server: --server, else $FRINGE_SERVER, else localhost:50051
(build/bin/fringe-server --listen 127.0.0.1:50051 starts one)."""
import argparse
import pathlib
import sys

import matplotlib

import fringe

EXAMPLES = pathlib.Path(__file__).resolve().parents[1]


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--server", help="HOST:PORT (default: $FRINGE_SERVER, else "
                        "localhost:50051)")
    parser.add_argument("-o", "--output", default="figure8.png", help="the PNG to write")
    parser.add_argument("--show", action="store_true", help="also open a window")
    args = parser.parse_args()
    if not args.show:
        matplotlib.use("Agg")  # headless: a file only
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(1, 3, figsize=(15, 4.8), constrained_layout=True)
    with fringe.Client(args.server) as client:
        for ax, depth in zip(axes, ("near", "mid", "far")):
            scene = fringe.load_scene(EXAMPLES / ("fig8-rect-psf-%s.json" % depth))
            r = client.render(scene)
            image = ax.imshow(r.image[:, :, 0], extent=r.extent(1e-3), origin="upper",
                              cmap="inferno", interpolation="nearest")
            ax.set_xlabel("x (mm)")
            ax.set_ylabel("y (mm)")
            ax.set_title("%s: z = %g mm, N = %.3g\n%s, estimated error %.2g" % (
                depth, scene["distance"] * 1e3, r.metadata["fresnelNumber"], r.method,
                r.metadata["estimatedError"]), fontsize=10)
            fig.colorbar(image, ax=ax, label="intensity (incident beam = 1)", shrink=0.85)
            print("%-4s N = %6.3g  %-16s %4dx%-4d estimated error %.2g" % (
                depth, r.metadata["fresnelNumber"], r.method, r.width, r.height,
                r.metadata["estimatedError"]))
    fig.suptitle("Figure 8: a 0.5 mm square aperture at 550 nm, from near to far field")
    fig.savefig(args.output, dpi=110)
    print("wrote", args.output)
    if args.show:
        plt.show()
    return 0


if __name__ == "__main__":
    try:
        sys.exit(main())
    except fringe.FringeError as e:
        sys.exit("figure8: %s" % e)

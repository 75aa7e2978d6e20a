#!/usr/bin/env python3
"""Issue 21's round trip, as a user runs it: whole-process wall times of the
thin CLI against a warm fringe-server on loopback, beside the server's own
compute time in the same run, and a numpy Fresnel (LightPipes' Fresnel():
direct integration by FFT on a doubled grid, each cell's kernel integrated)
on the same scene and grid. Every number is a minimum and a median over
--runs; the ratios are the issue's targets:

  fringe --version, fringe health   <= 10x (/bin/true + one loopback round trip)
  render to EXR (and PNG)           <= 2x (the server's compute + 0.1 s)
  numpy Fresnel / fringe render     >= 10x, at no worse error

Errors are relative L2 against the closed form (the square's Fresnel
integrals, separable). Usage:
  /usr/bin/python3 tests/bench/roundtrip_bench.py [--bin build/bin] [--runs 5] [--pixels 2048]
      [--numpy-runs N] [--server-threads N]
"""
import argparse
import json
import os
import pathlib
import shutil
import signal
import statistics
import subprocess
import sys
import tempfile
import time

import numpy as np

ROOT = pathlib.Path(__file__).resolve().parents[2]
if not os.environ.get("PYTHONPATH"):  # the build's client, unless given
    sys.path.insert(0, str(ROOT / "build" / "python"))

WAVELENGTH, DISTANCE, WIDTH, APERTURE = 550e-9, 0.1, 4e-3, 1e-3


def scene(pixels):
    """The issue's scene: a 1 mm square aperture (SEPARABLE) at 10 cm, on a
    4 mm sensor of pixels x pixels, by FRESNEL (N = 4.5)."""
    return {"description": "issue 21's round trip: a 1 mm square at 10 cm by FRESNEL",
            "grating": {"rectAperture": {"width": APERTURE, "height": APERTURE}},
            "spectrum": {"wavelengths": [WAVELENGTH]}, "distance": DISTANCE,
            "sensor": {"width": WIDTH, "height": WIDTH, "pixelsX": pixels, "pixelsY": pixels},
            "method": "FRESNEL"}


def fresnel_edge_integral(lo, hi):
    """integral of exp(i pi t^2 / 2) dt from lo to hi (arrays), by panels of
    Gauss-Legendre (the integrand turns about t times per unit)."""
    nodes, weights = np.polynomial.legendre.leggauss(32)
    span = np.max(np.abs(hi - lo))
    panels = max(1, int(np.ceil(span * (np.max(np.abs(np.concatenate([lo, hi]))) + 1) / 4)))
    total = np.zeros(lo.shape, dtype=complex)
    for p in range(panels):
        a = lo + (hi - lo) * p / panels
        b = lo + (hi - lo) * (p + 1) / panels
        t = 0.5 * (b - a)[:, None] * nodes[None, :] + 0.5 * (a + b)[:, None]
        total += 0.5 * (b - a) * (np.exp(0.5j * np.pi * t ** 2) @ weights)
    return total


def closed_form(x):
    """The square's intensity at (x, y) on the grid x (both axes): the
    product of its two edges' Fresnel integrals."""
    s = np.sqrt(2.0 / (WAVELENGTH * DISTANCE))
    edge = fresnel_edge_integral((-APERTURE / 2 - x) * s, (APERTURE / 2 - x) * s)
    line = 0.5 * np.abs(edge) ** 2
    return np.outer(line, line)


def numpy_grid(pixels, lightpipes):
    """The grid's points (m): the sensor's pixel centres, or LightPipes'
    own nodes, (i - N/2) dx."""
    dx = WIDTH / pixels
    return (np.arange(pixels) - (0.5 * pixels if lightpipes else 0.5 * (pixels - 1))) * dx


def numpy_fresnel(pixels, lightpipes):
    """LightPipes' Fresnel() in numpy: the field on the grid, zero-padded
    to 2N x 2N, convolved by FFT with the Fresnel kernel integrated over
    each cell (exact for a field constant over cells); the intensity on the
    N x N grid. lightpipes: the aperture as LightPipes' RectAperture samples
    it, the nodes with |x| <= w/2 (513 cells for a 512-cell width); else on
    the pixel centres, whose cells' edges fall on the aperture's (exact)."""
    n, dx = pixels, WIDTH / pixels
    x = numpy_grid(pixels, lightpipes)
    field = np.zeros((2 * n, 2 * n), dtype=complex)
    inside = np.abs(x) <= APERTURE / 2 + 1e-9 * dx
    field[:n, :n] = np.outer(inside, inside)
    # The kernel's cells: offsets m dx for m = -n..n-1, wrapped for the FFT.
    s = np.sqrt(2.0 / (WAVELENGTH * DISTANCE))
    m = np.fft.fftfreq(2 * n, 1.0 / (2 * n))
    k1 = fresnel_edge_integral((m - 0.5) * dx * s, (m + 0.5) * dx * s) / np.sqrt(2j)
    kernel = np.outer(k1, k1)  # LightPipes builds and transforms it in 2D
    out = np.fft.ifft2(np.fft.fft2(field) * np.fft.fft2(kernel))
    # field[j] sits at x[j]; out[i] = sum_j field[j] k(i - j): at x[i].
    return np.abs(out[:n, :n]) ** 2


def relative_l2(a, b):
    return float(np.linalg.norm(a - b) / np.linalg.norm(b))


def timed(command, runs, env=None):
    """(min, median) wall seconds of a whole process, and its last stdout."""
    walls, out = [], ""
    for _ in range(runs):
        t0 = time.perf_counter()
        done = subprocess.run(command, capture_output=True, text=True, env=env)
        walls.append(time.perf_counter() - t0)
        if done.returncode != 0:
            raise SystemExit("%s failed (%d): %s" % (" ".join(map(str, command)),
                                                     done.returncode, done.stderr))
        out = done.stdout
    return min(walls), statistics.median(walls), out


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--bin", default=str(ROOT / "build" / "bin"))
    parser.add_argument("--runs", type=int, default=5)
    parser.add_argument("--pixels", type=int, default=2048)
    parser.add_argument("--numpy-runs", type=int, default=None,
                        help="runs of the numpy Fresnel (default: min(runs, 3))")
    parser.add_argument("--server-threads", type=int, default=0,
                        help="the server's --threads (0: all cores; numpy's FFT uses one)")
    args = parser.parse_args()
    import fringe

    bin_dir = pathlib.Path(args.bin)
    work = pathlib.Path(tempfile.mkdtemp(prefix="fringe-roundtrip-"))
    server = subprocess.Popen([str(bin_dir / "fringe-server"), "--listen", "127.0.0.1:0",
                               "--port-file", str(work / "port"), "--cache-dir",
                               str(work / "cache"), "--threads", str(args.server_threads)],
                              stderr=subprocess.DEVNULL)
    try:
        for _ in range(600):
            if (work / "port").exists() and (work / "port").read_text().strip():
                break
            time.sleep(0.05)
        address = "127.0.0.1:" + (work / "port").read_text().strip()
        env = dict(os.environ, FRINGE_SERVER=address)
        cli = [str(bin_dir / "fringe")]
        scene_path = work / "scene.json"
        scene_path.write_text(json.dumps(scene(args.pixels)))

        rows = []

        def row(name, lo, med, note=""):
            rows.append((name, lo, med, note))

        true_lo, true_med, _ = timed([shutil.which("true") or "/bin/true"], args.runs * 4)
        with fringe.Client(address) as c:
            c.health()
            rtts = []
            for _ in range(args.runs * 4):
                t0 = time.perf_counter()
                c.health()
                rtts.append(time.perf_counter() - t0)
        rtt = min(rtts)
        base = true_lo + rtt
        row("/bin/true", true_lo, true_med)
        row("one loopback round trip (health, warm channel)", rtt, statistics.median(rtts))
        version = timed(cli + ["--version"], args.runs, env)
        health = timed(cli + ["health"], args.runs, env)
        row("fringe --version", version[0], version[1],
            "%.1fx of true + round trip (target <= 10x)" % (version[0] / base))
        row("fringe health", health[0], health[1],
            "%.1fx of true + round trip (target <= 10x)" % (health[0] / base))

        # The render: warm first (FFTW's plans, the server's pools), then timed.
        raw = work / "out.f32"
        subprocess.run(cli + ["render", scene_path, "-o", raw], env=env, check=True,
                       capture_output=True)
        computes = {}
        for ext in (".exr", ".png", ".f32"):
            out = work / ("out" + ext)
            walls, compute = [], []
            for _ in range(args.runs):
                t0 = time.perf_counter()
                done = subprocess.run(cli + ["render", scene_path, "-o", out, "--json"], env=env,
                                      capture_output=True, text=True, check=True)
                walls.append(time.perf_counter() - t0)
                compute.append(json.loads(done.stdout)["timings"]["computeSeconds"])
            computes[ext] = (min(compute), statistics.median(compute))
            target = 2 * (computes[ext][1] + 0.1)
            row("render %dx%d to %s" % (args.pixels, args.pixels, ext), min(walls),
                statistics.median(walls),
                "server compute %.3f/%.3f s; median wall %.2fx of (compute + 0.1 s) "
                "(target <= 2x)" % (computes[ext][0], computes[ext][1],
                                    statistics.median(walls) / (computes[ext][1] + 0.1)))
            if ext == ".exr":
                exr_wall = statistics.median(walls), target, 2 * computes[ext][1] + 0.1
            if ext == ".f32":
                f32_walls = walls
        rendered = np.fromfile(raw, dtype="<f4").reshape(args.pixels, args.pixels)

        # Rows of the image run from the top (y falls): flip to the grid's y.
        fringe_error = relative_l2(rendered[::-1, :], closed_form(numpy_grid(args.pixels, False)))
        row("  its error against the closed form (tolerance 1 %)", fringe_error, fringe_error)
        runs = args.numpy_runs or min(args.runs, 3)
        numpy_errors, numpy_walls = {}, []
        for lightpipes in (True, False):
            walls = []
            for _ in range(runs):
                t0 = time.perf_counter()
                numpy_image = numpy_fresnel(args.pixels, lightpipes)
                walls.append(time.perf_counter() - t0)
            numpy_walls += walls
            numpy_errors[lightpipes] = relative_l2(
                numpy_image.T, closed_form(numpy_grid(args.pixels, lightpipes)))
            row("numpy Fresnel, %s" % ("LightPipes' grid and aperture" if lightpipes
                                       else "cells on the aperture's edges"),
                min(walls), statistics.median(walls),
                "error %.2e against the closed form (fringe's %.2e)"
                % (numpy_errors[lightpipes], fringe_error))
        speedup = min(numpy_walls) / min(f32_walls)
    finally:
        server.send_signal(signal.SIGTERM)
        server.wait(timeout=60)
        shutil.rmtree(work, ignore_errors=True)

    print("%-58s %9s %9s  %s" % ("whole-process wall time (s)", "min", "median", ""))
    for name, lo, med, note in rows:
        print("%-58s %9.4f %9.4f  %s" % (name, lo, med, note))
    print()
    def verdict(ok):
        return "PASS" if ok else "FAIL"

    print("ratios: fringe --version %.1fx and fringe health %.1fx of true + round trip "
          "(target <= 10x: %s, %s); EXR round trip %.2f s (median) for 2 x (compute + 0.1 s) "
          "= %.2f s: %s, or 2 x compute + 0.1 s = %.2f s: %s; "
          "%.1fx faster than numpy Fresnel through the CLI, .f32 minimum against numpy's "
          "minimum (target >= 10x: %s), at %.2e error against its %.2e on LightPipes' grid "
          "(%.2e with cells on the aperture's edges); the server on %s thread(s), numpy's FFT "
          "on one"
          % (version[0] / base, health[0] / base, verdict(version[0] / base <= 10),
             verdict(health[0] / base <= 10), exr_wall[0], exr_wall[1],
             verdict(exr_wall[0] <= exr_wall[1]), exr_wall[2], verdict(exr_wall[0] <= exr_wall[2]),
             speedup, verdict(speedup >= 10), fringe_error, numpy_errors[True],
             numpy_errors[False], args.server_threads or os.cpu_count()))
    return 0


if __name__ == "__main__":
    sys.exit(main())

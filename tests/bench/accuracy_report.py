"""Charts and a Markdown report from fringe-bench-accuracy's CSV.
Usage: accuracy_report.py ACCURACY.csv OUTDIR
Writes OUTDIR/REPORT.md, error_vs_time.png, error_vs_fresnel.png, error_vs_angle.png,
error_vs_sampling.png."""
import csv
import math
import os
import sys
from collections import defaultdict

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

FLOOR = 1e-7  # errors below this are plotted at it (round-off)
TOLERANCE = 1e-2  # the scenes' tolerance (SCENE.md's default)
COLOURS = {"WDF": "tab:blue", "WDF_WARM": "tab:cyan", "FRESNEL": "tab:orange", "ANGULAR_SPECTRUM": "tab:green",
           "RAYLEIGH_SOMMERFELD": "tab:red", "FRAUNHOFER": "tab:purple", "AUTO": "black"}
SHORT = {"WDF": "WDF", "WDF_WARM": "WDFw", "FRESNEL": "FR", "ANGULAR_SPECTRUM": "AS", "RAYLEIGH_SOMMERFELD": "RS",
         "FRAUNHOFER": "FH", "AUTO": "AUTO"}


def load(path):
    rows = []
    with open(path) as f:
        for r in csv.DictReader(f):
            for key in ("median_ms", "rel_l2_error", "fresnel_number", "angle_deg", "sampling",
                        "reference_convergence", "exact_agreement"):
                r[key] = float(r[key])
            r["ok"] = r["status"] == "OK"
            if r["ok"]:
                r["rel_l2_error"] = max(r["rel_l2_error"], FLOOR)
            rows.append(r)
    return rows


def label(r):
    return "%s x%g" % (SHORT[r["method"]], r["sampling"])


def pareto(points):
    """(time, error, row) points on the front: nothing both faster and more accurate."""
    front, best = [], math.inf
    for t, e, r in sorted(points, key=lambda p: (p[0], p[1])):
        if e < best:
            front.append((t, e, r))
            best = e
    return front


def error_vs_time(scenes, out):
    n = len(scenes)
    cols = min(5, n)
    rows_n = math.ceil(n / cols)
    fig, axes = plt.subplots(rows_n, cols, figsize=(3.6 * cols, 3.0 * rows_n), squeeze=False)
    for ax, (scene, rs) in zip(axes.flat, scenes.items()):
        pts = [(r["median_ms"], r["rel_l2_error"], r) for r in rs if r["ok"] and r["method"] != "AUTO"]
        for t, e, r in pts:
            ax.loglog(t, e, "o", color=COLOURS[r["method"]], ms=2 + 2 * r["sampling"], alpha=0.8)
        front = pareto(pts)
        ax.loglog([p[0] for p in front], [p[1] for p in front], "k--", lw=0.8)
        for t, e, r in front:
            ax.annotate(label(r), (t, e), fontsize=5)
        for r in rs:
            if r["ok"] and r["method"] == "AUTO":
                ax.loglog(r["median_ms"], r["rel_l2_error"], "*", color="black", ms=11,
                          markerfacecolor="none")
        ax.axhline(TOLERANCE, color="grey", lw=0.5)
        ax.set_title(scene, fontsize=8)
        ax.set_xlabel("median ms", fontsize=6)
        ax.set_ylabel("relative L2 error", fontsize=6)
        ax.tick_params(labelsize=5)
    for ax in list(axes.flat)[n:]:
        ax.axis("off")
    handles = [plt.Line2D([], [], marker="o", ls="", color=c, label=m) for m, c in COLOURS.items()
               if m != "AUTO"]
    handles.append(plt.Line2D([], [], marker="*", ls="", color="black", markerfacecolor="none",
                              ms=10, label="AUTO"))
    fig.legend(handles=handles, loc="lower right", fontsize=7)
    fig.tight_layout()
    fig.savefig(os.path.join(out, "error_vs_time.png"), dpi=100)
    plt.close(fig)


def error_vs_parameter(rows, key, regime, name, xlabel, out):
    """Per method at the rule's sampling, over the scenes of one regime."""
    fig, ax = plt.subplots(figsize=(5, 3.5))
    by_method = defaultdict(list)
    for r in rows:
        if r["ok"] and r["regime"] == regime and r["sampling"] == 1:
            by_method[r["method"]].append((r[key], r["rel_l2_error"]))
    for m, pts in sorted(by_method.items()):
        pts.sort()
        ax.loglog([p[0] for p in pts], [p[1] for p in pts], "o-" if m != "AUTO" else "*--",
                  color=COLOURS[m], label=m, ms=4 if m != "AUTO" else 8, lw=1)
    ax.axhline(TOLERANCE, color="grey", lw=0.5)
    ax.set_xlabel(xlabel)
    ax.set_ylabel("relative L2 error")
    ax.legend(fontsize=6)
    fig.tight_layout()
    fig.savefig(os.path.join(out, name), dpi=110)
    plt.close(fig)


def error_vs_sampling(scenes, out):
    """Per method, error against the grating sampling (the scene's samplingFactor)."""
    chosen = [s for s in scenes if any(r["sampling"] != 1 for r in scenes[s])]
    chosen = [s for s in chosen if s.startswith(("slit N=1", "young double slit 400", "grating d=4",
                                                 "point source", "rect 2D N=2",
                                                 "disk on axis N=4"))]
    if not chosen:
        return False
    fig, axes = plt.subplots(1, len(chosen), figsize=(3.4 * len(chosen), 3.0), squeeze=False)
    for ax, scene in zip(axes.flat, chosen):
        by_method = defaultdict(list)
        for r in scenes[scene]:
            if r["ok"] and r["method"] != "AUTO":
                by_method[r["method"]].append((r["sampling"], r["rel_l2_error"]))
        for m, pts in sorted(by_method.items()):
            pts.sort()
            ax.loglog([p[0] for p in pts], [p[1] for p in pts], "o-", color=COLOURS[m], label=m,
                      ms=3, lw=1)
        ax.axhline(TOLERANCE, color="grey", lw=0.5)
        ax.set_title(scene, fontsize=8)
        ax.set_xlabel("samplingFactor", fontsize=7)
        ax.set_ylabel("relative L2 error", fontsize=7)
        ax.tick_params(labelsize=6)
    axes.flat[0].legend(fontsize=5)
    fig.tight_layout()
    fig.savefig(os.path.join(out, "error_vs_sampling.png"), dpi=100)
    plt.close(fig)
    return True


def main(csv_path, out):
    os.makedirs(out, exist_ok=True)
    rows = load(csv_path)
    scenes = defaultdict(list)
    for r in rows:
        scenes[r["scene"]].append(r)

    error_vs_time(scenes, out)
    error_vs_parameter(rows, "fresnel_number", "fresnel number", "error_vs_fresnel.png",
                       "Fresnel number (slit)", out)
    error_vs_parameter(rows, "fresnel_number", "fresnel number 2D", "error_vs_fresnel_2d.png",
                       "Fresnel number (2D rectangle)", out)
    error_vs_parameter(rows, "angle_deg", "angle", "error_vs_angle.png",
                       "first-order angle (deg, gratings)", out)
    sampling_chart = error_vs_sampling(scenes, out)

    lines = ["# Speed against accuracy", "",
             "Generated by `build/bin/fringe-bench-accuracy --out %s/accuracy.csv && "
             "/usr/bin/python3 tests/bench/accuracy_report.py %s/accuracy.csv %s` "
             "(README: Benchmarks). Every method runs at samplingFactor 0.5, 1 (the grid rule) "
             "and 2; AUTO at 1 with tolerance %g. Errors are relative L2 against the reference: "
             "the closed form where one exists (a disk on axis), else RAYLEIGH_SOMMERFELD "
             "(exact scalar theory, a direct sum) at samplingFactor 2. *ref. conv.* is that "
             "reference's distance from itself at samplingFactor 1, *RS vs AS* its distance from "
             "ANGULAR_SPECTRUM at 2 (two exact solvers agreeing). Times are medians on the machine "
             "that ran it; a method's point in a panel is larger the finer its sampling."
             % (out, out, out, TOLERANCE), "",
             "![error against time](error_vs_time.png)", "",
             "![error against Fresnel number](error_vs_fresnel.png) "
             "![error against Fresnel number, 2D](error_vs_fresnel_2d.png) "
             "![error against angle](error_vs_angle.png)", ""]
    if sampling_chart:
        lines += ["![error against sampling](error_vs_sampling.png)", ""]
    lines += ["| scene | fastest ≤ 1 % | fastest ≤ 0.1 % | AUTO chose | AUTO error | "
              "AUTO ms | AUTO / fastest ≤ 1 % | AUTO / fastest ≤ 1 % at x1 | ref. conv. | RS vs AS |",
              "|---|---|---|---|---|---|---|---|---|---|"]
    within_2x, within_2x_rule, above_tol, counted = [], [], [], 0
    for scene, rs in scenes.items():
        # AUTO renders cold: the warm WDF (a cache hit) is not its rival here.
        others = [r for r in rs if r["ok"] and r["method"] not in ("AUTO", "WDF_WARM")]

        def fastest(tol, rule_only=False):
            ok = [r for r in others if r["rel_l2_error"] <= tol and
                  (not rule_only or r["sampling"] == 1)]
            return min(ok, key=lambda r: r["median_ms"]) if ok else None

        f1, f01, f1_rule = fastest(1e-2), fastest(1e-3), fastest(1e-2, True)
        auto = next((r for r in rs if r["ok"] and r["method"] == "AUTO"), None)
        ratio = auto["median_ms"] / f1["median_ms"] if auto and f1 else None
        ratio_rule = auto["median_ms"] / f1_rule["median_ms"] if auto and f1_rule else None
        if auto:
            counted += 1
            if ratio is not None and ratio <= 2:
                within_2x.append(scene)
            if ratio_rule is None or ratio_rule <= 2:
                within_2x_rule.append(scene)
            if auto["rel_l2_error"] > TOLERANCE:
                above_tol.append(scene)
        lines.append("| %s | %s | %s | %s | %s | %s | %s | %s | %.2g | %.2g |" % (
            scene,
            "%s (%.3g ms)" % (label(f1), f1["median_ms"]) if f1 else "none",
            "%s (%.3g ms)" % (label(f01), f01["median_ms"]) if f01 else "none",
            auto["chosen"] if auto else "-",
            "%.2g" % auto["rel_l2_error"] if auto else "-",
            "%.3g" % auto["median_ms"] if auto else "-",
            "%.2f" % ratio if ratio is not None else "-",
            "%.2f" % ratio_rule if ratio_rule is not None else "-",
            rs[0]["reference_convergence"], rs[0]["exact_agreement"]))
    lines += ["", "AUTO within 2x of the fastest method meeting 1 %%: %d of %d scenes%s." % (
        len(within_2x), counted,
        "" if len(within_2x) == counted else " (not: %s)" % ", ".join(
            s for s in scenes if s not in within_2x)),
        "Against the methods at AUTO's own sampling (the rule's, x1; none there meeting 1 %% "
        "counts as within): %d of %d%s." % (
            len(within_2x_rule), counted,
            "" if len(within_2x_rule) == counted else " (not: %s)" % ", ".join(
                s for s in scenes if s not in within_2x_rule)),
        "AUTO above the tolerance: %s." % (", ".join(above_tol) if above_tol else "none")]
    summary = lines[-3:]
    wdf = wdf_section(scenes)
    growth_csv = os.path.join(os.path.dirname(os.path.abspath(csv_path)), "growth.csv")
    if os.path.exists(growth_csv):
        wdf += growth_section(growth_csv, out)
    with open(os.path.join(out, "REPORT.md"), "w") as f:
        f.write("\n".join(lines + wdf) + "\n")
    print("\n".join(summary + wdf[-4:-2]))
    print("report: %s/REPORT.md" % out)


def growth_section(path, out):
    """The cost growth of a non-separable scene by the WDF (LOW_RANK) and by
    FRESNEL (fringe-bench-accuracy --growth): a table and growth.png."""
    with open(path) as f:
        rows = list(csv.DictReader(f))
    for r in rows:
        for k in ("pixels", "rank"):
            r[k] = int(r[k])
        for k in ("diameter_mm", "median_ms", "wdf_bytes", "rel_l2_vs_fresnel"):
            r[k] = float(r[k])
    fig, axes = plt.subplots(1, 2, figsize=(10, 4))
    for ax, sweep, key, xlabel in ((axes[0], "pixels", "pixels", "sensor pixels per side"),
                                   (axes[1], "grating", "diameter_mm", "disk diameter (mm)")):
        for method, style in (("WDF", "o-"), ("FRESNEL", "s--")):
            pts = [r for r in rows if r["sweep"] == sweep and r["method"] == method]
            ax.loglog([r[key] for r in pts], [r["median_ms"] for r in pts], style,
                      label=method + (" (LOW_RANK)" if method == "WDF" else ""))
        ax.set_xlabel(xlabel)
        ax.set_ylabel("median ms")
        ax.grid(True, which="both", alpha=0.3)
        ax.legend()
    axes[0].set_title("0.3 mm disk at 2 cm, 1 mm sensor")
    axes[1].set_title("disks at 2 cm, 128^2, sensor 3.3 widths")
    fig.tight_layout()
    fig.savefig(os.path.join(out, "growth.png"), dpi=100)
    plt.close(fig)
    lines = ["", "## Cost growth of a non-separable scene (issue 17)", "",
             "Generated by `build/bin/fringe-bench-accuracy --growth docs/accuracy/growth.csv` "
             "(then this script). A disk at 2 cm by the WDF (LOW_RANK: the field's SVD, each "
             "axis's pairs by their slices) and by FRESNEL, warm medians in one run.", "",
             "![cost growth](growth.png)", "",
             "| sweep | pixels | disk mm | WDF ms | FRESNEL ms | WDF / FRESNEL | WDF bytes | rank "
             "| WDF vs FRESNEL |", "|---|---|---|---|---|---|---|---|---|"]
    for r in rows:
        if r["method"] != "WDF":
            continue
        f = next((q for q in rows if q["method"] == "FRESNEL" and q["sweep"] == r["sweep"] and
                  q["pixels"] == r["pixels"] and q["diameter_mm"] == r["diameter_mm"]), None)
        lines.append("| %s | %d | %g | %.3g | %s | %s | %.3g | %d | %.2g |" % (
            r["sweep"], r["pixels"], r["diameter_mm"], r["median_ms"],
            "%.3g" % f["median_ms"] if f else "-",
            "%.2f" % (r["median_ms"] / f["median_ms"]) if f else "-",
            r["wdf_bytes"], r["rank"], r["rel_l2_vs_fresnel"]))
    return lines


def wdf_section(scenes):
    """The WDF cold and warm (its prepared WDF held, a cache hit) against the
    fastest wave solver meeting the tolerance, scene by scene."""
    lines = ["", "## The WDF, cold and warm", "",
             "WDF: each render computes and prepares its WDF; WDF warm (WDFw): a store holds "
             "the prepared WDF from an untimed first render, as the server's cache does from a "
             "grating's second request on (any distance, sensor or source its grid serves). "
             "Both at the coarsest sampling meeting 1 %, against the fastest wave solver "
             "(FRESNEL, ANGULAR_SPECTRUM, RAYLEIGH_SOMMERFELD, FRAUNHOFER) meeting it.", "",
             "| scene | WDF cold | WDF warm | cold / warm | fastest wave solver | "
             "warm / wave | cold / wave |", "|---|---|---|---|---|---|---|"]
    hits, within, faster, counted = [], [], [], 0
    for scene, rs in scenes.items():
        def best(methods):
            ok = [r for r in rs if r["ok"] and r["method"] in methods and
                  r["rel_l2_error"] <= TOLERANCE]
            return min(ok, key=lambda r: (r["sampling"], r["median_ms"])) if ok else None
        cold = best(("WDF",))
        warm = next((r for r in rs if r["ok"] and r["method"] == "WDF_WARM" and cold and
                     r["sampling"] == cold["sampling"]), None)
        waves = [r for r in rs if r["ok"] and r["method"] in
                 ("FRESNEL", "ANGULAR_SPECTRUM", "RAYLEIGH_SOMMERFELD", "FRAUNHOFER") and
                 r["rel_l2_error"] <= TOLERANCE]
        wave = min(waves, key=lambda r: r["median_ms"]) if waves else None
        if cold and warm:
            hits.append(cold["median_ms"] / warm["median_ms"])
        if warm and wave:
            counted += 1
            ratio = warm["median_ms"] / wave["median_ms"]
            if ratio <= 2:
                within.append(scene)
            if ratio < 1:
                faster.append(scene)
        lines.append("| %s | %s | %s | %s | %s | %s | %s |" % (
            scene,
            "%s (%.3g ms)" % (label(cold), cold["median_ms"]) if cold else "none meets 1 %",
            "%.3g ms" % warm["median_ms"] if warm else "-",
            "%.1f" % (cold["median_ms"] / warm["median_ms"]) if cold and warm else "-",
            "%s (%.3g ms)" % (label(wave), wave["median_ms"]) if wave else "none",
            "%.2f" % (warm["median_ms"] / wave["median_ms"]) if warm and wave else "-",
            "%.2f" % (cold["median_ms"] / wave["median_ms"]) if cold and wave else "-"))
    hits.sort()
    lines += ["",
              "A cache hit against the cold WDF render: %s." % (
                  "median %.1fx, least %.1fx, over %d scenes" % (hits[len(hits) // 2], hits[0],
                                                                   len(hits)) if hits else "none"),
              "Warm WDF within 2x of the fastest wave solver: %d of %d scenes (%s); faster: %s." % (
                  len(within), counted, ", ".join(within) if within else "none",
                  ", ".join(faster) if faster else "none"), "",
              "Where the WDF wins and where it cannot: a coherent WDF holds n x K cells (the "
              "grating's samples by the directions reaching the sensor) where a wave solver "
              "transforms n + pixels values, so one cold projection costs 50-700x a FRESNEL "
              "transform. It wins back where one prepared WDF serves many renders: every "
              "wavelength of an amplitude grating under a plane wave (achromatic), every point "
              "of an extended source (its coherence weighs the lags, Eq 13, where FRESNEL sums "
              "the points: from about 30 of them on the WDF is faster cold as well as warm), "
              "and every later request the cache serves. A single coherent wavelength on a "
              "small scene it cannot win: FRESNEL is one FFT; nor, yet, many wavelengths (one "
              "achromatic WDF projects each of them at n x K cells, where FRESNEL transforms "
              "each once), and a cache hit saves only the WDF's making, about half of a small "
              "scene's render, the projection being the rest."]
    return lines


if __name__ == "__main__":
    main(sys.argv[1], sys.argv[2])

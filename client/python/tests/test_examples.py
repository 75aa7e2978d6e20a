"""examples/python/ run headless against a real server and write their PNGs
(to $FRINGE_ARTIFACTS, else a temporary folder)."""
import os
import pathlib
import re
import subprocess
import sys

import pytest

SCRIPTS = pathlib.Path(__file__).resolve().parents[3] / "examples" / "python"


@pytest.fixture(scope="module")
def artifacts(tmp_path_factory):
    folder = os.environ.get("FRINGE_ARTIFACTS")
    if not folder:
        return tmp_path_factory.mktemp("artifacts")
    path = pathlib.Path(folder)
    path.mkdir(parents=True, exist_ok=True)
    return path


def run(script, server, *args):
    env = dict(os.environ, MPLBACKEND="Agg")
    env.pop("DISPLAY", None)
    done = subprocess.run([sys.executable, str(SCRIPTS / script), "--server", server.address,
                           *map(str, args)], capture_output=True, text=True, env=env,
                          timeout=300)
    assert done.returncode == 0, done.stderr
    return done.stdout


def is_png(path, min_bytes=20000):
    data = path.read_bytes()
    return data.startswith(b"\x89PNG\r\n\x1a\n") and len(data) > min_bytes


def test_figure8_renders_its_three_depths(server, artifacts):
    out = artifacts / "figure8.png"
    printed = run("figure8.py", server, "-o", out)
    depths = re.findall(r"^(near|mid|far) +N = +([0-9.e+-]+)", printed, re.M)
    assert [d for d, _ in depths] == ["near", "mid", "far"], printed
    n = [float(v) for _, v in depths]
    assert n[0] > n[1] > n[2] and n[0] / n[2] == pytest.approx(100, rel=0.01)
    assert is_png(out)


def test_slit_meets_its_closed_form(server, artifacts):
    out = artifacts / "slit.png"
    printed = run("slit_closed_form.py", server, "-o", out, "--check")
    error = float(re.search(r"relative L2 error ([0-9.e+-]+)", printed).group(1))
    assert 0 < error < 0.01, printed
    assert is_png(out)

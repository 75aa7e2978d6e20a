"""fringe.Client against a real fringe-server: the C++ client's floats bit
for bit, axes and metadata, closed forms, rays, the WDF, plans, sweeps,
every error class, and cancellation."""
import json
import pickle
import select
import struct
import subprocess
import sys
import textwrap
import time

import grpc
import numpy as np
import pytest

import fringe


def relative_l2(a, b):
    return float(np.linalg.norm(a - b) / np.linalg.norm(b))


# -- render ------------------------------------------------------------------

def test_render_floats_are_the_cpp_clients_bit_for_bit(client, cli, examples, tmp_path):
    for name in ("fig8-rect-psf-mid.json", "slit.json", "grating-white-light.json"):
        out = tmp_path / (name + ".f32")
        cli("render", examples / name, "-o", out)
        cpp = np.fromfile(out, dtype="<f4")
        by_path = client.render(examples / name)
        by_dict = client.render(json.loads((examples / name).read_text()))
        assert by_path.image.dtype == np.float32
        assert by_path.image.tobytes() == cpp.tobytes(), name
        assert by_dict.image.tobytes() == cpp.tobytes(), name


def test_render_axes_and_metadata_match_the_cli(client, cli, examples, tmp_path):
    r = client.render(examples / "slit.json")
    assert r.image.shape == (64, 512, 1) and r.channel_names == ["Y"]
    # SCENE.md: x = (i - (n - 1) / 2) width / n; y falls from the top row.
    assert r.x[0] == pytest.approx(-2e-3 + 2e-3 / 512, rel=1e-12)
    assert np.allclose(np.diff(r.x), 4e-3 / 512, rtol=1e-9)
    assert r.y[0] == pytest.approx(0.5e-3 - 0.5e-3 / 64, rel=1e-12)
    assert np.allclose(np.diff(r.y), -1e-3 / 64, rtol=1e-9)
    assert r.extent(1e-3) == pytest.approx((-2.0, 2.0, -0.5, 0.5))
    printed = json.loads(cli("render", examples / "slit.json", "-o", tmp_path / "s.f32",
                             "--json").stdout)
    for key in ("method", "reason", "dimension", "fresnelNumber", "maxAngle", "estimatedError"):
        assert r.metadata[key] == printed[key], key
    assert r.method == printed["method"] and r.metadata["fresnelNumber"] > 0
    assert r.metadata["plan"]["choice"]["method"] == r.method  # the server's plan beside it


def test_slit_against_the_fraunhofer_closed_form_with_progress(client):
    width, z, lam, n, sensor = 50e-6, 1.0, 550e-9, 201, 40e-3
    events = []
    r = client.render({"grating": {"slit": {"width": width}}, "spectrum": {"wavelengths": [lam]},
                       "distance": z, "sensor": {"width": sensor, "pixelsX": np.int64(n)},
                       "method": "FRAUNHOFER"},
                      progress=lambda stage, fraction: events.append((stage, fraction)))
    assert r.method == "FRAUNHOFER" and r.image.shape == (1, n, 1)
    a = np.pi * width * r.x / (lam * z)
    want = width ** 2 / (lam * z) * np.sinc(a / np.pi) ** 2
    assert np.max(np.abs(r.image[0, :, 0] - want)) < 5e-3 * want.max()
    assert events and all(0.0 <= f <= 1.0 for _, f in events)
    assert all(isinstance(stage, str) and stage for stage, _ in events)


def test_png_and_spectral_channels(client, examples):
    r = client.render(examples / "grating-white-light.json", png=True)
    assert r.png.startswith(b"\x89PNG\r\n\x1a\n")
    scene = json.loads((examples / "slit.json").read_text())
    scene.update(output="SPECTRAL", spectrum={"wavelengths": [450e-9, 650e-9]})
    r = client.render(scene)
    assert r.image.shape[2] == 2 and np.allclose(r.wavelengths, [450e-9, 650e-9])


# -- rays and the WDF ----------------------------------------------------------

def test_rays_equal_the_cpp_clients_and_carry_the_contracts_columns(client, cli, examples,
                                                                     tmp_path):
    rays = client.rays(examples / "slit.json", count=1000, seed=7)
    assert rays.dtype.names == fringe.RAY_COLUMNS == ("x", "y", "dirX", "dirY", "wavelength",
                                                      "weight")
    assert rays.shape == (1000,) and rays.metadata["method"] == "WDF"
    assert np.all(rays["wavelength"] == 550e-9)
    out = tmp_path / "rays.bin"
    cli("rays", examples / "slit.json", "-o", out, "--count", 1000, "--seed", 7)
    data = out.read_bytes()
    assert data[:8] == b"FRAYS1\0\0"
    (count,) = struct.unpack("<Q", data[8:16])
    columns = np.frombuffer(data[16:], dtype="<f8").reshape(6, count)
    for i, name in enumerate(fringe.RAY_COLUMNS):
        assert rays[name].tobytes() == columns[i].tobytes(), name
    # A subset keeps the metadata.
    assert rays[:10].metadata is rays.metadata


def test_wdf_axes_shape_and_marginal(client, cli, examples, tmp_path):
    w = client.wdf(examples / "slit.json")
    nx, nu = w.values.shape
    assert (nx, nu) == (len(w.x), len(w.u)) and w.y is None
    printed = json.loads(cli("wdf", examples / "slit.json", "-o", tmp_path / "w.exr",
                             "--json").stdout)
    assert printed["samplesX"] == nx and printed["samplesU"] == nu
    assert w.x[0] == pytest.approx(printed["xOrigin"]) and w.u[1] - w.u[0] == pytest.approx(
        printed["uPitch"])
    # The x marginal of W is |t(x)|^2: 1 inside the 0.1 mm slit, 0 outside.
    marginal = w.values.sum(axis=1) * (w.u[1] - w.u[0])
    inside, outside = np.abs(w.x) < 0.4 * 100e-6, np.abs(w.x) > 0.6 * 100e-6
    assert inside.sum() > 10 and outside.sum() > 4
    assert np.allclose(marginal[inside], 1.0, atol=0.1), marginal[inside]
    assert np.all(np.abs(marginal[outside]) < 0.1), marginal[outside]


def test_wdf_4d_and_picture(client, examples):
    w = client.wdf(examples / "fig7-rotating-beam.json", four_d=True, samples=4, samples_y=6)
    assert w.values.shape == (6, 4, len(w.v), len(w.u)) and (len(w.x), len(w.y)) == (4, 6)
    p = client.wdf(examples / "slit.json", picture=True)
    assert p.png.startswith(b"\x89PNG") and p.values is None


# -- plan and sweep ------------------------------------------------------------

def test_plan_says_how_without_rendering(client, examples):
    before = client.cache_stats()
    p = client.plan(examples / "talbot-binary-grating.json")
    assert p["choice"]["method"] == "WDF" and p["passes"] and p["predictedSeconds"] > 0
    assert p["memoryBytes"] > 0 and p["errorBudget"]
    after = client.cache_stats()
    entries = lambda s: sum(t.get("entries", 0) for t in s["tiers"])  # noqa: E731
    assert entries(after) == entries(before)  # nothing prepared


def test_sweep_planes_match_single_renders(client, examples):
    sweep_file = json.loads((examples / "sweeps" / "talbot-carpet.json").read_text())
    sweep_file["axis"]["count"] = 4
    seen = []
    s = client.sweep(sweep_file, on_plane=lambda i, value, image, meta: seen.append((i, value,
                                                                                     image)))
    assert s.planes.shape == (4, 1, 512, 1) and s.field == "distance" and s.unit == "m"
    axis = sweep_file["axis"]
    assert np.allclose(s.values, np.linspace(axis["first"], axis["last"], 4))
    assert [i for i, _, _ in seen] == [0, 1, 2, 3]
    assert all(np.array_equal(image, s.planes[i]) for i, _, image in seen)
    assert s.summary["checkedPlanes"] and len(s.metadata) == 4
    for i, value in enumerate(s.values):
        single = client.render(dict(sweep_file["scene"], distance=float(value)))
        assert relative_l2(s.planes[i], single.image) < 0.01, i
    # The axis by name (also over a sweep file's scene), display PNGs, a dry run.
    by_name = client.sweep(examples / "slit.json", "distance", 0.05, 0.1, 3, png=True)
    assert by_name.planes.shape == (3, 64, 512, 1) and len(by_name.pngs) == 3
    assert all(p.startswith(b"\x89PNG") for p in by_name.pngs) and s.pngs is None
    over_file = client.sweep(sweep_file, "distance", axis["first"], axis["last"], 4)
    assert np.array_equal(over_file.planes, s.planes)
    dry = client.sweep(examples / "slit.json", "angleX", 0.0, 0.01, 3, plan_only=True)
    assert dry.planes is None and dry.info["method"] and len(dry.values) == 3
    sweep_file["planOnly"] = True  # a file's own flags hold unless given
    assert client.sweep(sweep_file).planes is None


def test_mask_files_are_read_relative_to_their_scene_or_sweep_file(client, tmp_path):
    # A PNG the server made (a slit's fringes) as an amplitude mask.
    png = client.render({"grating": {"slit": {"width": 1e-4}}, "distance": 0.05,
                         "sensor": {"width": 1e-3, "height": 1e-3, "pixelsX": 32,
                                    "pixelsY": 32}}, png=True).png
    (tmp_path / "masks").mkdir()
    (tmp_path / "masks" / "mask.png").write_bytes(png)
    scene = {"grating": {"image": {"amplitudeFile": "masks/mask.png", "pixelPitch": 10e-6}},
             "distance": 0.02, "sensor": {"width": 1e-3, "pixelsX": 64}}
    inline = dict(scene, grating={"image": {"amplitude": png, "pixelPitch": 10e-6}})
    (tmp_path / "scene.json").write_text(json.dumps(scene))
    (tmp_path / "sweep.json").write_text(json.dumps(
        {"scene": scene, "axis": {"parameter": "DISTANCE", "first": 0.02, "last": 0.03,
                                  "count": 2}}))
    want = client.render(inline).image
    assert np.array_equal(client.render(tmp_path / "scene.json").image, want)
    swept = client.sweep(tmp_path / "sweep.json")
    assert np.array_equal(swept.planes[0], want)
    expect_error(grpc.StatusCode.NOT_FOUND, "grating.image.amplitudeFile", client.render,
                 scene)  # a dict's files: relative to the working directory


# -- errors --------------------------------------------------------------------

def expect_error(code, words, call, *args, **kwargs):
    with pytest.raises(fringe.FringeError) as caught:
        call(*args, **kwargs)
    e = caught.value
    assert e.code == code, e
    assert words in e.message, e.message
    assert str(e) == "%s: %s" % (code.name, e.message) and e.code_name == code.name
    return e


def test_each_error_class(client, server, examples, tmp_path):
    bad = {"grating": {"slit": {"width": 1e-4}}, "distance": 1.0,
           "sensor": {"width": 1e-3, "pixelsX": 0}}
    expect_error(grpc.StatusCode.INVALID_ARGUMENT, "sensor.pixelsX must be 1..16384, got 0",
                 client.render, bad)
    expect_error(grpc.StatusCode.INVALID_ARGUMENT, "grating", client.render,
                 {"distance": 1.0, "sensor": {"width": 1e-3, "pixelsX": 8}})
    # Found before sending: a field the contract does not have, named.
    expect_error(grpc.StatusCode.INVALID_ARGUMENT,
                 'grating.slit.widht is not a scene field; did you mean "width"?',
                 client.render, {"grating": {"slit": {"widht": 1e-4}}})
    expect_error(grpc.StatusCode.NOT_FOUND, "cannot read scene file", client.render,
                 tmp_path / "missing.json")
    expect_error(grpc.StatusCode.INVALID_ARGUMENT, "axis.parameter must be one of",
                 client.sweep, examples / "slit.json", "focus", 0.1, 0.2, 2)
    expect_error(grpc.StatusCode.INVALID_ARGUMENT, "give parameter, first, last and count",
                 client.sweep, examples / "slit.json")
    # Wrong types, said as errors of the field (never a TypeError).
    expect_error(grpc.StatusCode.INVALID_ARGUMENT, "count", client.sweep,
                 examples / "slit.json", "distance", 0.05, 0.1, 2.5)
    expect_error(grpc.StatusCode.INVALID_ARGUMENT, "seed", client.rays, examples / "slit.json",
                 count=10, seed=-1)
    expect_error(grpc.StatusCode.INVALID_ARGUMENT, "scene", client.render,
                 dict(bad, sensor={"width": {1e-3}, "pixelsX": 8}))
    expect_error(grpc.StatusCode.INVALID_ARGUMENT, "timeout_s", client.plan,
                 examples / "slit.json", timeout_s="5")
    e = expect_error(grpc.StatusCode.INVALID_ARGUMENT, "sensor.pixelsX must be", client.render,
                     bad)
    assert str(pickle.loads(pickle.dumps(e))) == str(e)  # through multiprocessing
    # Over a server limit.
    big = json.loads((examples / "slit.json").read_text())
    big["sensor"].update(pixelsX=16384, pixelsY=16384, height=4e-3)
    expect_error(grpc.StatusCode.RESOURCE_EXHAUSTED, "max-pixels", client.render, big)
    expect_error(grpc.StatusCode.RESOURCE_EXHAUSTED, "max-rays", client.rays,
                 examples / "slit.json", count=10 ** 9)
    expect_error(grpc.StatusCode.DEADLINE_EXCEEDED, "", client.render,
                 examples / "fig8-rect-psf-near.json", timeout_s=0.001)
    # No server there (a port just closed).
    with fringe.Client("127.0.0.1:%d" % closed_port(), timeout_s=5) as nobody:
        expect_error(grpc.StatusCode.UNAVAILABLE, "", nobody.render, examples / "slit.json")
    assert client.health() == "SERVING"
    assert client.server_info()["limits"]["maxPixels"] == 16777216
    closed = fringe.Client(server.address)
    closed.close()
    expect_error(grpc.StatusCode.FAILED_PRECONDITION, "closed", closed.render,
                 examples / "slit.json")


def test_tokens_and_tls(start_server, examples, tmp_path):
    tokens = tmp_path / "tokens"
    tokens.write_text("s3cret-token-for-tests\n")
    key, cert = tmp_path / "key.pem", tmp_path / "cert.pem"
    subprocess.run(["openssl", "req", "-x509", "-newkey", "rsa:2048", "-nodes", "-days", "1",
                    "-subj", "/CN=fringe-test", "-addext", "subjectAltName=DNS:fringe-test",
                    "-keyout", str(key), "-out", str(cert)], check=True, capture_output=True)
    guarded = start_server("--auth-token-file", str(tokens), "--tls-cert", str(cert),
                           "--tls-key", str(key))
    opts = dict(tls=cert, tls_server_name="fringe-test")
    with fringe.Client(guarded.address, **opts) as anonymous:
        expect_error(grpc.StatusCode.UNAUTHENTICATED, "", anonymous.render,
                     examples / "slit.json")
    with fringe.Client(guarded.address, token="wrong", **opts) as wrong:
        expect_error(grpc.StatusCode.UNAUTHENTICATED, "", wrong.plan, examples / "slit.json")
    with fringe.Client(guarded.address, token="s3cret-token-for-tests", **opts) as c:
        assert c.render(examples / "slit.json").image.shape == (64, 512, 1)
    with fringe.Client(guarded.address, token="s3cret-token-for-tests", tls=True,
                       tls_server_name="fringe-test", timeout_s=10) as untrusted:
        expect_error(grpc.StatusCode.UNAVAILABLE, "", untrusted.render, examples / "slit.json")
    expect_error(grpc.StatusCode.INVALID_ARGUMENT, "cannot be read", fringe.Client,
                 guarded.address, tls=tmp_path / "no-ca.pem")


def closed_port():
    import socket
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


# -- cancellation ----------------------------------------------------------------

# 2D FRESNEL over 200 wavelengths on one thread: many seconds of work, one
# wavelength at a time (the server checks for a cancel between them).
SLOW = {"grating": {"circularAperture": {"diameter": 0.5e-3}}, "distance": 0.05,
        "method": "FRESNEL", "spectrum": {"band": {"min": 4e-7, "max": 7e-7, "count": 200}},
        "sensor": {"width": 2e-3, "height": 2e-3, "pixelsX": 512, "pixelsY": 512}}
THREE = dict(SLOW, spectrum={"wavelengths": [4e-7, 5.5e-7, 7e-7]})
SMALL = dict(THREE, spectrum={"wavelengths": [5.5e-7]}, sensor={"width": 2e-3, "pixelsX": 64})


def one_slot_server(start_server):
    return start_server("--max-concurrent-renders", "1", "--threads", "1")


def seconds_per_wavelength(c):
    c.render(THREE)  # warm: FFTW's plans for these windows
    c.render(SMALL)
    t0 = time.monotonic()
    c.render(THREE)
    return (time.monotonic() - t0) / 3


def seconds_until_served(c, since):
    """Renders a small scene as soon as the server's one slot is free."""
    while True:
        try:
            c.render(SMALL)
            return time.monotonic() - since
        except fringe.FringeError as e:
            if e.code != grpc.StatusCode.RESOURCE_EXHAUSTED or time.monotonic() - since > 60:
                raise
            time.sleep(0.01)


def check_stopped_promptly(waited, per_wavelength, server):
    """Freed within a few wavelengths (plus scheduling), where finishing
    would take the ~200 left; and the server says it was cancelled."""
    bound = 0.3 + 4 * per_wavelength
    assert waited < bound, (waited, per_wavelength)
    assert bound < 0.5 * 200 * per_wavelength, "the bound is too loose to test"
    assert "CANCELLED" in server.log()


def read_line(stream, timeout_s=60):
    ready, _, _ = select.select([stream], [], [], timeout_s)
    assert ready, "the child said nothing for %s s" % timeout_s
    return stream.readline().strip()


def test_keyboard_interrupt_cancels_the_render_on_the_server(start_server, tmp_path):
    one = one_slot_server(start_server)
    with fringe.Client(one.address) as c:
        per_wavelength = seconds_per_wavelength(c)
        script = tmp_path / "interrupted.py"
        # The child stays connected after its Ctrl-C until told to go: the
        # render stops because the client cancelled it, not because it left.
        script.write_text(textwrap.dedent("""
            import json, signal, sys
            import fringe
            signal.signal(signal.SIGINT, signal.default_int_handler)  # ctest may ignore it
            c = fringe.Client(sys.argv[1])
            def progress(stage, fraction):
                if not getattr(progress, "said", False):
                    progress.said = True
                    print("started", flush=True)
            try:
                c.render(json.loads(sys.argv[2]), progress=progress)
                print("finished", flush=True)
            except KeyboardInterrupt:
                print("interrupted", flush=True)
                sys.stdin.readline()
                sys.exit(130)
            """))
        child = subprocess.Popen([sys.executable, str(script), one.address, json.dumps(SLOW)],
                                 stdin=subprocess.PIPE, stdout=subprocess.PIPE, text=True)
        try:
            assert read_line(child.stdout) == "started"
            time.sleep(0.2)  # into the wavelengths
            child.send_signal(2)
            sent = time.monotonic()
            assert read_line(child.stdout) == "interrupted"
            waited = seconds_until_served(c, sent)
            child.stdin.write("go\n")
            child.stdin.flush()
            assert child.wait(timeout=60) == 130
        finally:
            child.kill()
        check_stopped_promptly(waited, per_wavelength, one)


def test_an_exception_in_a_callback_cancels_the_render(start_server):
    one = one_slot_server(start_server)
    with fringe.Client(one.address) as c:
        per_wavelength = seconds_per_wavelength(c)

        class Stop(Exception):
            pass

        def progress(stage, fraction):
            if fraction > 0.02:
                raise Stop()

        with pytest.raises(Stop):
            c.render(SLOW, progress=progress)
        check_stopped_promptly(seconds_until_served(c, time.monotonic()), per_wavelength, one)

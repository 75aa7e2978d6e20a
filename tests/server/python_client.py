"""An independent client of fringe.v1 in Python (Debian's python3-grpcio,
stubs generated from proto/ at build time): renders a scene file and checks
its floats against the C++ client's (`fringe render SCENE -o OUT.f32`),
renders a slit and checks it against the Fraunhofer closed form, checks an
invalid request's status code, and reads the cache stats.
Usage: python_client.py HOST:PORT SCENE.json CPP_OUTPUT.f32"""
import math
import struct
import sys

import grpc
from google.protobuf import json_format

from fringe.v1 import fringe_pb2, fringe_pb2_grpc
from health_v1 import health_pb2, health_pb2_grpc


def render(stub, scene):
    """(info, pixels, progress events) of one Render stream."""
    info, pixels, progress = None, None, 0
    for event in stub.Render(fringe_pb2.RenderRequest(scene=scene), timeout=120):
        kind = event.WhichOneof("event")
        if kind == "progress":
            progress += 1
        elif kind == "result":
            info = event.result
            pixels = [0.0] * info.info.float_count
        else:
            n = len(event.chunk.data) // 4
            pixels[event.chunk.offset:event.chunk.offset + n] = struct.unpack(
                "<%df" % n, event.chunk.data)
    return info, pixels, progress


def main(address, scene_path, cpp_output):
    channel = grpc.insecure_channel(address)
    stub = fringe_pb2_grpc.RendererStub(channel)
    health = health_pb2_grpc.HealthStub(channel)
    status = health.Check(health_pb2.HealthCheckRequest(service="fringe.v1.Renderer"), timeout=10)
    assert status.status == health_pb2.HealthCheckResponse.SERVING, status

    # The same scene file as the C++ client: the same floats, bit for bit.
    with open(scene_path) as f:
        scene = json_format.Parse(f.read(), fringe_pb2.Scene())
    info, pixels, _ = render(stub, scene)
    with open(cpp_output, "rb") as f:
        data = f.read()
    cpp = struct.unpack("<%df" % (len(data) // 4), data)
    assert len(cpp) == len(pixels) == info.info.width * info.info.height * info.info.channels
    assert all(a == b for a, b in zip(cpp, pixels)), "the C++ and Python clients disagree"

    width, z, lam = 50e-6, 1.0, 550e-9
    scene = fringe_pb2.Scene(
        grating=fringe_pb2.Grating(slit=fringe_pb2.Slit(width=width)),
        spectrum=fringe_pb2.Spectrum(wavelengths=[lam]),
        distance=z,
        sensor=fringe_pb2.Sensor(width=40e-3, pixels_x=201),
        method=fringe_pb2.FRAUNHOFER)
    info, pixels, progress = render(stub, scene)
    assert info is not None and info.metadata.method == fringe_pb2.FRAUNHOFER, info
    assert progress > 0
    pitch = 40e-3 / 201
    worst = 0.0
    for i, v in enumerate(pixels):
        x = (i - 100) * pitch
        a = math.pi * width * x / (lam * z)
        want = width * width / (lam * z) * (1.0 if a == 0 else (math.sin(a) / a) ** 2)
        worst = max(worst, abs(v - want))
    peak = width * width / (lam * z)
    assert worst < 5e-3 * peak, (worst, peak)

    bad = fringe_pb2.Scene(distance=1.0, sensor=fringe_pb2.Sensor(width=1e-3, pixels_x=8))
    try:
        for _ in stub.Render(fringe_pb2.RenderRequest(scene=bad), timeout=10):
            pass
        raise AssertionError("a scene without a grating was accepted")
    except grpc.RpcError as e:
        assert e.code() == grpc.StatusCode.INVALID_ARGUMENT, e
        assert "grating" in e.details(), e.details()

    stats = stub.GetCacheStats(fringe_pb2.CacheStatsRequest(), timeout=10)
    assert any(t.name == "memory" for t in stats.tiers), stats
    print("python client: ok (%d floats equal to the C++ client's; slit within %.2e of the "
          "peak)" % (len(cpp), worst / peak))


if __name__ == "__main__":
    main(sys.argv[1], sys.argv[2], sys.argv[3])

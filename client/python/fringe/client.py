"""fringe.Client: the fringe.v1 service from Python, results as numpy arrays."""
import os
import re

import grpc
import numpy as np

from fringe.errors import FringeError
from fringe.results import (RAY_FIELDS, RayArray, RenderResult, SweepResult, WdfResult,
                            to_dict)
from fringe.scene import scene_dict, to_message
from fringe.v1 import fringe_pb2, fringe_pb2_grpc

__all__ = ["Client", "DEFAULT_TIMEOUT_S"]

DEFAULT_TIMEOUT_S = 300.0  # as the fringe CLI's --timeout
_SWEEP_PARAMETERS = tuple(fringe_pb2.SweepParameter.keys())


class Client:
    """A connection to a fringe-server.

    address: "host:port" (default $FRINGE_SERVER, else localhost:50051).
    token: a bearer token, for a server started with --auth-token-file.
    tls: None or False for plain gRPC; True for TLS with the system's roots;
        a path to a PEM file (or its bytes) of the CA to trust.
    tls_server_name: the name to check the server's certificate against,
        where it differs from the address's host.
    timeout_s: each call's deadline, seconds (None: none).

    Every call raises FringeError (its gRPC code and the server's message)
    on failure. Streaming calls take `progress`, a callable(stage, fraction)
    called as the server reports; an exception raised in it, or a
    KeyboardInterrupt (Ctrl-C in a notebook), cancels the call on the server
    and propagates.
    """

    def __init__(self, address=None, token=None, tls=None, tls_server_name=None,
                 timeout_s=DEFAULT_TIMEOUT_S):
        self.address = address or os.environ.get("FRINGE_SERVER") or "localhost:50051"
        self.timeout_s = timeout_s
        self._metadata = (("authorization", "Bearer " + token),) if token else ()
        # The server chunks images and sends a WDF whole (up to 3.5 MiB).
        options = [("grpc.max_receive_message_length", -1)]
        if tls_server_name:
            options.append(("grpc.ssl_target_name_override", tls_server_name))
        if tls:
            roots = None
            if isinstance(tls, (bytes, bytearray)):
                roots = bytes(tls)
            elif isinstance(tls, (str, os.PathLike)):
                try:
                    with open(tls, "rb") as f:
                        roots = f.read()
                except OSError as e:
                    raise FringeError(grpc.StatusCode.INVALID_ARGUMENT,
                                      "tls: the CA file %s cannot be read: %s" % (tls, e.strerror)
                                      ) from None
            self._channel = grpc.secure_channel(
                self.address, grpc.ssl_channel_credentials(root_certificates=roots), options)
        else:
            self._channel = grpc.insecure_channel(self.address, options)
        self._stub = fringe_pb2_grpc.RendererStub(self._channel)
        # grpc.health.v1 by hand (one string field out, one enum back): stubs
        # of our own would clash with grpcio-health-checking's in protobuf's
        # descriptor pool.
        self._health = self._channel.unary_unary(
            "/grpc.health.v1.Health/Check", request_serializer=_health_request,
            response_deserializer=_health_status)

    # -- the calls ---------------------------------------------------------

    def render(self, scene, progress=None, png=False, timeout_s=None):
        """Renders `scene` (a dict, JSON text, a JSON file's path or a Scene message):
        a RenderResult with .image (height, width, channels), .x and .y in
        metres, .metadata (a dict) and, with png=True, the display .png."""
        message = to_message(scene)
        request = _build(fringe_pb2.RenderRequest, scene=message, png=png)
        call = self._start(self._stub.Render, request, timeout_s)
        state = {"result": None, "pixels": None, "received": 0}

        def on(event):
            kind = event.WhichOneof("event")
            if kind == "progress":
                _report(progress, event.progress)
            elif kind == "result":
                state["result"] = event.result
                state["pixels"] = np.empty(event.result.info.float_count, dtype="<f4")
            elif kind == "chunk":
                state["received"] += _copy_chunk(event.chunk, state["pixels"])

        _consume(call, on)
        result = state["result"]
        if result is None:
            raise FringeError(grpc.StatusCode.DATA_LOSS, "the render ended without a result")
        _check_complete(state["received"], result.info.float_count, "the render")
        return RenderResult(result, state["pixels"], message.sensor)

    def rays(self, scene, count=0, seed=0, tolerance=0.0, batch_size=0, progress=None,
             timeout_s=None):
        """Rays leaving the grating plane: a RayArray (a numpy structured
        array with columns x, y, dirX, dirY, wavelength, weight, and
        .metadata). count 0: as many as binning on the scene's sensor needs
        for `tolerance` (0: the scene's); count > 0: exactly that many."""
        request = _build(fringe_pb2.RaysRequest, scene=to_message(scene), count=count, seed=seed,
                         tolerance=tolerance, batch_size=batch_size)
        call = self._start(self._stub.RenderRays, request, timeout_s)
        batches = {name: [] for name in RAY_FIELDS}
        state = {"metadata": None}

        def on(event):
            kind = event.WhichOneof("event")
            if kind == "progress":
                _report(progress, event.progress)
            elif kind == "metadata":
                state["metadata"] = to_dict(event.metadata)
            elif kind == "batch":
                for name, field in RAY_FIELDS.items():
                    batches[name].append(np.array(getattr(event.batch, field), dtype="<f8"))

        _consume(call, on)
        columns = {name: np.concatenate(parts) if parts else np.empty(0)
                   for name, parts in batches.items()}
        return RayArray(columns, state["metadata"])

    def wdf(self, scene, samples=0, four_d=False, samples_y=0, at_sensor=False, picture=False,
            timeout_s=None):
        """The WDF of the field just after the grating (at_sensor=True: at the
        sensor plane), at the scene's first wavelength: a WdfResult with
        .values and the axes .x, .u (4D: also .y, .v). picture=True returns
        the paper's red/blue picture as .png instead of values."""
        request = _build(fringe_pb2.WdfRequest, scene=to_message(scene), samples=samples,
                         four_d=four_d, samples_y=samples_y, at_sensor=at_sensor, picture=picture)
        response = self._unary(self._stub.ComputeWdf, request, timeout_s)
        return WdfResult(response, four_d)

    def plan(self, scene, timeout_s=None):
        """How the server would render `scene`, without rendering it (a dry
        run, milliseconds): the RenderPlan as a dict (choice, passes,
        predictedSeconds, memoryBytes, errorBudget, ...)."""
        request = fringe_pb2.PlanRequest(scene=to_message(scene))
        return to_dict(self._unary(self._stub.Plan, request, timeout_s))

    def sweep(self, scene, parameter=None, first=None, last=None, count=None, progress=None,
              on_plane=None, png=None, omit_floats=None, plan_only=None, timeout_s=None):
        """One scene over `count` values of one parameter, first..last:
        "distance" (m), "angle_x" (rad), "source_x" (m) or "wavelength" (m).
        `scene` may instead be a sweep file's path or dict ({"scene": ...,
        "axis": {...}}), the axis then taken from it (or from parameter...,
        where given). A SweepResult; with plan_only=True only its .info (the
        method, what is shared, the predicted time); png=True: each plane's
        display PNG in .pngs. on_plane(index, value, image, metadata) is
        called as each plane arrives (image: float32 (height, width,
        channels)). png, omit_floats and plan_only left None keep a sweep
        file's own."""
        request = _sweep_request(scene, parameter, first, last, count)
        for field, value in (("png", png), ("omit_floats", omit_floats),
                             ("plan_only", plan_only)):
            if value is not None:
                setattr(request, field, bool(value))
        call = self._start(self._stub.RenderSweep, request, timeout_s)
        state = {"info": None, "planes": None, "plane": None, "pixels": None, "received": 0,
                 "summary": None}
        metadata, pngs = {}, {}

        def finish_plane():
            plane = state["plane"]
            if plane is None:
                return
            state["plane"] = None
            shape = (plane.info.height, plane.info.width, plane.info.channels)
            image = None
            if plane.info.float_count > 0:
                _check_complete(state["received"], plane.info.float_count,
                                "sweep plane %d" % plane.index)
                image = state["pixels"].reshape(shape)
                if state["planes"] is None:
                    state["planes"] = np.empty((len(state["info"].values),) + shape, "<f4")
                if state["planes"].shape[1:] != shape or not 0 <= plane.index < len(
                        state["planes"]):
                    raise FringeError(grpc.StatusCode.DATA_LOSS,
                                      "sweep plane %d has shape %s, not the sweep's %s"
                                      % (plane.index, shape, state["planes"].shape[1:]))
                state["planes"][plane.index] = image
            metadata[plane.index] = to_dict(plane.metadata)
            if plane.png:
                pngs[plane.index] = bytes(plane.png)
            if on_plane is not None:
                on_plane(plane.index, plane.value, image, metadata[plane.index])

        def on(event):
            kind = event.WhichOneof("event")
            if kind == "progress":
                _report(progress, event.progress)
            elif kind == "info":
                state["info"] = event.info
            elif kind == "plane":
                finish_plane()
                state["plane"] = event.plane
                state["pixels"] = np.empty(event.plane.info.float_count, dtype="<f4")
                state["received"] = 0
            elif kind == "chunk":
                state["received"] += _copy_chunk(event.chunk, state["pixels"])
            elif kind == "summary":
                finish_plane()
                state["summary"] = event.summary

        _consume(call, on)
        finish_plane()
        if state["info"] is None:
            raise FringeError(grpc.StatusCode.DATA_LOSS, "the sweep ended without its info")
        planes = range(len(state["info"].values))
        return SweepResult(state["info"], state["planes"], [metadata.get(i) for i in planes],
                           state["summary"], request.scene.sensor,
                           [pngs.get(i) for i in planes] if pngs else None)

    def health(self, timeout_s=10.0):
        """The server's health ("SERVING", "NOT_SERVING", ...), by the standard
        gRPC health check of service fringe.v1.Renderer."""
        return self._unary(self._health, "fringe.v1.Renderer", timeout_s)

    def server_info(self, timeout_s=None):
        """The server's version, limits, methods, cache tiers (a dict)."""
        return to_dict(self._unary(self._stub.GetServerInfo, fringe_pb2.CacheStatsRequest(),
                                   timeout_s))

    def cache_stats(self, timeout_s=None):
        """The WDF cache's tiers, entries, bytes and hits (a dict)."""
        return to_dict(self._unary(self._stub.GetCacheStats, fringe_pb2.CacheStatsRequest(),
                                   timeout_s))

    def close(self):
        self._channel.close()

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()

    def __repr__(self):
        return "<fringe.Client %s>" % self.address

    # -- helpers -----------------------------------------------------------

    def _call_args(self, timeout_s):
        timeout = self.timeout_s if timeout_s is None else timeout_s
        if timeout is not None and not isinstance(timeout, (int, float)):
            raise FringeError(grpc.StatusCode.INVALID_ARGUMENT,
                              "timeout_s must be a number of seconds or None, got %r" % (timeout,))
        return {"timeout": timeout, "metadata": self._metadata}

    def _start(self, method, request, timeout_s):
        """A streaming call started (a closed client raises FringeError)."""
        try:
            return method(request, **self._call_args(timeout_s))
        except ValueError as e:  # grpc: "Cannot invoke RPC on closed channel!"
            raise FringeError(grpc.StatusCode.FAILED_PRECONDITION,
                              "this client is closed: %s" % e) from None

    def _unary(self, method, request, timeout_s):
        # Through a future: its wait polls, so Ctrl-C reaches Python (a plain
        # blocking call waits in C until the response), and cancels it.
        future = self._start(method.future, request, timeout_s)
        try:
            return future.result()
        except grpc.RpcError as e:
            raise FringeError.from_rpc(e) from None
        except BaseException:
            future.cancel()
            raise


def _sweep_request(scene, parameter, first, last, count):
    """The SweepRequest of sweep()'s arguments: a sweep file (a path or a
    dict with "scene" and "axis"), or a scene and an axis given here."""
    d = scene_dict(scene) if not isinstance(scene, fringe_pb2.Scene) else None
    is_file = d is not None and "scene" in d
    if parameter is None:
        if not is_file or "axis" not in d:
            raise FringeError(grpc.StatusCode.INVALID_ARGUMENT,
                              "sweep: give parameter, first, last and count, or a sweep file "
                              "with \"scene\" and \"axis\"")
        return to_message(d, fringe_pb2.SweepRequest)
    if first is None or count is None:
        raise FringeError(grpc.StatusCode.INVALID_ARGUMENT,
                          "sweep: first and count are needed beside parameter")
    request = to_message(dict(d, axis={}) if is_file else (d if d is not None else scene),
                         fringe_pb2.SweepRequest if is_file else fringe_pb2.Scene)
    if not is_file:
        request = fringe_pb2.SweepRequest(scene=request)
    request.axis.CopyFrom(_build(fringe_pb2.SweepAxis, parameter=_sweep_parameter(parameter),
                                 first=first, last=first if last is None else last, count=count))
    return request


def _build(message_type, **fields):
    """message_type(**fields), a wrong type or range raised as FringeError
    naming the field."""
    try:
        return message_type(**fields)
    except (TypeError, ValueError) as e:
        for name, value in fields.items():
            try:
                message_type(**{name: value})
            except (TypeError, ValueError):
                raise FringeError(grpc.StatusCode.INVALID_ARGUMENT, "%s: %r is not a valid %s (%s)"
                                  % (name, value, name, e)) from None
        raise FringeError(grpc.StatusCode.INVALID_ARGUMENT, str(e)) from None


def _sweep_parameter(name):
    """"distance", "angleX", "ANGLE_X", "angle_x" -> the enum's value."""
    text = str(name)
    key = text.upper() if "_" in text or text.isupper() else \
        re.sub(r"(?<!^)(?=[A-Z])", "_", text).upper()
    if key not in _SWEEP_PARAMETERS:
        raise FringeError(grpc.StatusCode.INVALID_ARGUMENT,
                          "axis.parameter must be one of %s, got %r"
                          % (", ".join(p.lower() for p in _SWEEP_PARAMETERS), text))
    return fringe_pb2.SweepParameter.Value(key)


def _health_request(service):
    """A grpc.health.v1.HealthCheckRequest's bytes: field 1, a string."""
    data = service.encode()
    return b"\x0a" + _varint(len(data)) + data


def _varint(n):
    out = bytearray()
    while True:
        out.append((n & 0x7F) | (0x80 if n > 0x7F else 0))
        n >>= 7
        if not n:
            return bytes(out)


_SERVING_STATUS = ("UNKNOWN", "SERVING", "NOT_SERVING", "SERVICE_UNKNOWN")


def _health_status(data):
    """A HealthCheckResponse's status (field 1, an enum) by name."""
    status, i = 0, 0
    while i < len(data):
        tag = data[i]
        i += 1
        value, shift = 0, 0
        while True:  # every field of this message is a varint
            b = data[i]
            i += 1
            value |= (b & 0x7F) << shift
            shift += 7
            if not b & 0x80:
                break
        if tag == 0x08:
            status = value
    return _SERVING_STATUS[status] if status < len(_SERVING_STATUS) else str(status)


def _report(progress, event):
    if progress is not None:
        progress(event.stage, event.fraction)


def _copy_chunk(chunk, pixels):
    """A chunk's floats into `pixels` at its offset; the count copied."""
    data = np.frombuffer(chunk.data, dtype="<f4")
    if pixels is None or chunk.offset < 0 or chunk.offset + data.size > pixels.size:
        raise FringeError(grpc.StatusCode.DATA_LOSS,
                          "the server sent floats %d..%d outside the image's %d"
                          % (chunk.offset, chunk.offset + data.size,
                             0 if pixels is None else pixels.size))
    pixels[chunk.offset:chunk.offset + data.size] = data
    return data.size


def _check_complete(received, expected, what):
    if received != expected:
        raise FringeError(grpc.StatusCode.DATA_LOSS,
                          "%s sent %d of its %d floats" % (what, received, expected))


def _consume(call, on_event):
    """Every event of a streaming call through on_event. A failed call
    raises FringeError; anything else raised meanwhile (KeyboardInterrupt,
    an exception in a callback) cancels the call on the server first."""
    try:
        for event in call:
            on_event(event)
    except grpc.RpcError as e:
        raise FringeError.from_rpc(e) from None
    except BaseException:
        call.cancel()
        raise

"""What the client's calls return: numpy arrays with their axes in metres
(or 1/m for spatial frequency) and the response's metadata as dicts."""
import numpy as np
from google.protobuf import json_format

__all__ = ["RenderResult", "RayArray", "WdfResult", "SweepResult", "RAY_COLUMNS",
           "RAY_FIELDS", "sensor_axes", "to_dict"]

# SCENE.md's ray columns, in its order, and their fields in a RayBatch.
RAY_FIELDS = {"x": "x", "y": "y", "dirX": "dir_x", "dirY": "dir_y", "wavelength": "wavelength",
              "weight": "weight"}
RAY_COLUMNS = tuple(RAY_FIELDS)
RAY_DTYPE = np.dtype([(name, "<f8") for name in RAY_COLUMNS])


def to_dict(message):
    """A response message as the contract's JSON (lowerCamel names, enum
    names, every field present, 64-bit integers as ints)."""
    try:
        d = json_format.MessageToDict(message, including_default_value_fields=True)
    except TypeError:  # protobuf >= 26 renamed the option
        d = json_format.MessageToDict(message, always_print_fields_with_no_presence=True)
    return _ints(message, d)


def _ints(message, d):
    # MessageToDict writes int64 fields as strings (proto3 JSON); give them
    # back as Python ints, recursively.
    for field in message.DESCRIPTOR.fields:
        key = field.json_name
        if key not in d:
            continue
        repeated = field.label == field.LABEL_REPEATED
        if field.type == field.TYPE_MESSAGE and not (field.message_type.GetOptions().map_entry):
            values = getattr(message, field.name)
            if repeated:
                d[key] = [_ints(v, x) for v, x in zip(values, d[key])]
            else:
                d[key] = _ints(values, d[key])
        elif field.cpp_type in (field.CPPTYPE_INT64, field.CPPTYPE_UINT64):
            d[key] = [int(x) for x in d[key]] if repeated else int(d[key])
    return d


def sensor_axes(sensor, width, height):
    """(x, y): the pixel centres of an image of `width` x `height` on
    `sensor` (a fringe.v1.Sensor), metres, as SCENE.md places them: x from
    the left, y from the top row down (y falls down the image)."""
    px = sensor.width / max(1, width)
    x = (np.arange(width) - 0.5 * (width - 1)) * px
    if height > 1:
        py = sensor.height / height
        y = (0.5 * (height - 1) - np.arange(height)) * py
    else:
        y = np.zeros(1)
    return x, y


class RenderResult:
    """One rendered image.

    image: float32 array (height, width, channels), row 0 at the top.
    x, y: pixel centres in metres (x: columns from the left; y: rows from
        the top, falling).
    channel_names, wavelengths: of the channels ("Y"; "R", "G", "B"; or one
        per wavelength for SPECTRAL, its wavelength in metres).
    metadata: the response's RenderMetadata as a dict: method and why,
        sampling, fresnelNumber, maxAngle, estimatedError, warnings, cache,
        timings, and the plan the server made (metadata["plan"]).
    png: the display PNG's bytes when asked for (render(..., png=True)).
    """

    def __init__(self, result, pixels, sensor):
        info = result.info
        self.width, self.height, self.channels = info.width, info.height, info.channels
        self.image = pixels.reshape(info.height, info.width, info.channels) \
            if pixels is not None else None
        self.channel_names = list(info.channel_names)
        self.wavelengths = np.array(info.wavelengths, dtype=float)
        self.x, self.y = sensor_axes(sensor, info.width, info.height)
        self.sensor_width, self.sensor_height = sensor.width, sensor.height
        self.metadata = to_dict(result.metadata)
        self.png = bytes(result.png)

    @property
    def method(self):
        """The method that rendered it (a name: "FRESNEL", "WDF", ...)."""
        return self.metadata.get("method", "AUTO")

    @property
    def warnings(self):
        """[(code, message)] of the response's warnings."""
        return [(w.get("code", ""), w.get("message", "")) for w in self.metadata.get("warnings", [])]

    def extent(self, unit=1.0):
        """(left, right, bottom, top) of the sensor in `unit` metres (1e-3:
        millimetres), for matplotlib's imshow(..., extent=...)."""
        half_x = 0.5 * self.sensor_width
        half_y = 0.5 * (self.sensor_height or self.sensor_width / self.width)
        return (-half_x / unit, half_x / unit, -half_y / unit, half_y / unit)

    def __repr__(self):
        return "<RenderResult %dx%dx%d %s, estimated error %.3g>" % (
            self.width, self.height, self.channels, self.method,
            self.metadata.get("estimatedError", 0.0))


class RayArray(np.ndarray):
    """Rays as a numpy structured array with SCENE.md's columns (float64):
    x, y (m, the grating plane), dirX, dirY (direction cosines), wavelength
    (m), weight (signed power). `metadata` is the response's metadata."""

    def __new__(cls, columns, metadata):
        n = len(columns["x"])
        out = np.empty(n, dtype=RAY_DTYPE).view(cls)
        for name in RAY_COLUMNS:
            out[name] = columns[name]
        out.metadata = metadata
        return out

    def __array_finalize__(self, obj):
        self.metadata = getattr(obj, "metadata", None)

    def __reduce__(self):  # pickles keep the metadata
        constructor, args, state = super().__reduce__()
        return constructor, args, (state, self.metadata)

    def __setstate__(self, state):
        array_state, self.metadata = state
        super().__setstate__(array_state)


class WdfResult:
    """A Wigner distribution on its grid.

    values: float32. 2D: (samples_x, samples_u), x-major; 4D: (samples_y,
        samples_x, samples_v, samples_u), one (v, u) tile per (y, x) sample.
    x, u (and in 4D y, v): the sample coordinates, x and y in metres, u and v
        spatial frequencies in 1/m (u = sin(theta) / lambda).
    png: the phase-space picture when asked for (wdf(..., picture=True)).
    metadata: the response's metadata as a dict.
    """

    def __init__(self, response, four_d):
        r = response
        self.x = r.x_origin + r.x_pitch * np.arange(r.samples_x)
        self.u = r.u_origin + r.u_pitch * np.arange(r.samples_u)
        self.four_d = four_d
        if four_d:
            self.y = r.y_origin + r.y_pitch * np.arange(r.samples_y)
            self.v = r.v_origin + r.v_pitch * np.arange(r.samples_v)
            shape = (r.samples_y, r.samples_x, r.samples_v, r.samples_u)
        else:
            self.y = self.v = None
            shape = (r.samples_x, r.samples_u)
        values = np.frombuffer(r.values, dtype="<f4")
        self.values = values.reshape(shape) if values.size else None
        self.png = bytes(r.png)
        self.metadata = to_dict(r.metadata)

    def __repr__(self):
        shape = None if self.values is None else self.values.shape
        return "<WdfResult %s%s>" % ("4D " if self.four_d else "", shape)


class SweepResult:
    """Every plane of a sweep.

    planes: float32 (count, height, width, channels), plane i at values[i]
        (for a line sensor, planes[:, 0, :, 0] is the carpet: x across,
        the swept value down); None with omit_floats or plan_only.
    values: the swept parameter's value at each plane, in `unit` ("m" or
        "rad") of the scene field `field`.
    x, y: the sensor's pixel centres (m).
    info: the SweepInfo (method, reason, what was shared, predicted time);
    metadata: each plane's RenderMetadata (a list of dicts);
    summary: the SweepSummary (checked planes, their difference, timings);
    pngs: each plane's display PNG (bytes) when asked for (png=True).
    """

    def __init__(self, info, planes, metadata, summary, sensor, pngs=None):
        self.info = to_dict(info)
        self.values = np.array(info.values, dtype=float)
        self.field, self.unit = info.field, info.unit
        self.planes = planes
        self.metadata = metadata
        self.summary = to_dict(summary) if summary is not None else None
        self.pngs = pngs
        self.x, self.y = sensor_axes(sensor, info.plane.width, info.plane.height)

    @property
    def method(self):
        return self.info.get("method", "AUTO")

    def __repr__(self):
        return "<SweepResult %d planes of %s over %s, %s>" % (
            len(self.values), self.field, self.unit, self.method)

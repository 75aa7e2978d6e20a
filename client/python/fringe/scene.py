"""Scenes: the contract's JSON (SCENE.md) as plain dicts, and their one
conversion to the wire's messages.

A scene is a dict shaped as the JSON of SCENE.md (``{"grating": {"slit":
{"width": 50e-6}}, "distance": 0.5, ...}``), a path to such a JSON file, or
a ``fringe.v1.Scene`` message. Numbers may be numpy scalars or arrays. An
image mask's ``amplitudeFile`` / ``phaseFile`` is read here into its PNG
bytes, as the ``fringe`` CLI does: relative to the scene file's folder, or
to the working directory for a dict. Everything else is the server's to
validate: its errors name the field and the limit.
"""
import base64
import difflib
import json
import os
import pathlib
import re

import grpc
from google.protobuf import json_format

from fringe.errors import FringeError
from fringe.v1 import fringe_pb2

__all__ = ["load_scene", "scene_dict", "to_message"]


def load_scene(path):
    """The scene in a JSON file as a dict, its image masks' files read into
    their bytes (base64, as the JSON form holds them)."""
    path = pathlib.Path(path)
    try:
        with open(path, encoding="utf-8") as f:
            scene = json.load(f)
    except OSError as e:
        raise FringeError(grpc.StatusCode.NOT_FOUND if isinstance(e, FileNotFoundError)
                          else grpc.StatusCode.INVALID_ARGUMENT,
                          "cannot read scene file %s: %s" % (path, e.strerror)) from None
    except ValueError as e:
        raise FringeError(grpc.StatusCode.INVALID_ARGUMENT,
                          "%s is not valid JSON: %s" % (path, e)) from None
    if not isinstance(scene, dict):
        raise FringeError(grpc.StatusCode.INVALID_ARGUMENT,
                          "%s holds a JSON %s, not a scene object" % (path, type(scene).__name__))
    return _inline_masks(scene, path.parent)


def scene_dict(scene):
    """A scene (or sweep file) as a dict: a dict as it is, a JSON file's
    path loaded (its mask files read), JSON text parsed."""
    if isinstance(scene, dict):
        return scene
    if isinstance(scene, str) and scene.lstrip().startswith("{"):
        try:
            parsed = json.loads(scene)
        except ValueError as e:
            raise FringeError(grpc.StatusCode.INVALID_ARGUMENT,
                              "the scene text is not valid JSON: %s" % e) from None
        if not isinstance(parsed, dict):
            raise FringeError(grpc.StatusCode.INVALID_ARGUMENT, "the scene text is not an object")
        return parsed
    if isinstance(scene, (str, os.PathLike)):
        return load_scene(scene)
    raise FringeError(grpc.StatusCode.INVALID_ARGUMENT,
                      "a scene is a dict, JSON text, a JSON file's path or a message, not %s"
                      % type(scene).__name__)


def to_message(scene, message_type=fringe_pb2.Scene):
    """A dict, JSON text, a JSON file's path or a message as a message of `message_type`
    (the contract's JSON mapping: lowerCamel or proto field names, enum
    names). A field the contract does not have raises FringeError
    (INVALID_ARGUMENT) naming it."""
    if isinstance(scene, message_type):
        return scene
    scene = _inline_masks(scene_dict(scene), pathlib.Path.cwd())  # a dict's: relative to here
    what = "sweep" if message_type is fringe_pb2.SweepRequest else "scene"
    try:  # numpy scalars and arrays to plain JSON values
        plain = json.loads(json.dumps(scene, default=_plain))
    except (TypeError, ValueError) as e:
        raise FringeError(grpc.StatusCode.INVALID_ARGUMENT, "%s: %s" % (what, e)) from None
    try:
        return json_format.ParseDict(plain, message_type())
    except json_format.ParseError as e:
        raise FringeError(grpc.StatusCode.INVALID_ARGUMENT, _explain(str(e), what)) from None


def _explain(text, what):
    """json_format's message for an unknown field, said as the CLI says it:
    the field's path as written and the nearest name."""
    m = re.search(r'has no field named "([^"]+)" at "([^"]*)"', text)
    if not m:
        return "%s: %s" % (what, text.split("\n")[0].rstrip("."))
    name, at = m.group(1), m.group(2)
    path = ".".join(at.split(".")[1:] + [name])  # "Scene.grating.slit" -> "grating.slit.NAME"
    fields = re.search(r'Available Fields\(except extensions\): "\[(.*)\]"', text)
    known = re.findall(r"'([^']+)'", fields.group(1)) if fields else []
    near = difflib.get_close_matches(name, known, n=1)
    return "%s is not a %s field%s" % (
        path, what, '; did you mean "%s"?' % near[0] if near else
        (" (fields here: %s)" % ", ".join(known) if known else ""))


def _plain(value):
    """numpy values as JSON's (json.dumps' default)."""
    if hasattr(value, "tolist"):  # numpy arrays and scalars
        return value.tolist()
    if isinstance(value, (bytes, bytearray)):
        return base64.b64encode(bytes(value)).decode("ascii")
    raise TypeError("%r (%s) is not a JSON value" % (value, type(value).__name__))


_MASK_FILES = (("amplitudeFile", "amplitude_file", "amplitude"),
               ("phaseFile", "phase_file", "phase"))


def _inline_masks(scene, folder):
    """`scene` with every image mask's files read into bytes: a copy where
    anything changes (the caller's dict is left as it was)."""
    if isinstance(scene.get("scene"), dict):  # a sweep file: its scene's masks
        inner = _inline_masks(scene["scene"], folder)
        return scene if inner is scene["scene"] else dict(scene, scene=inner)
    gratings = [("grating", scene.get("grating"))]
    for i, element in enumerate(scene.get("elements") or []):
        if isinstance(element, dict):
            gratings.append(("elements[%d].grating" % i, element.get("grating")))
    if not any(_mask_files(g) for _, g in gratings):
        return scene
    scene = json.loads(json.dumps(scene, default=_plain))  # a deep copy
    targets = [scene.get("grating")] + [e.get("grating") for e in scene.get("elements") or []
                                        if isinstance(e, dict)]
    for (at, _), grating in zip(gratings, targets):
        if not _mask_files(grating):
            continue
        image = grating["image"]
        for camel, snake, field in _MASK_FILES:
            name = image.pop(camel, None) or image.pop(snake, None)
            if not name:
                continue
            if not isinstance(name, str):
                raise FringeError(grpc.StatusCode.INVALID_ARGUMENT,
                                  "%s.image.%s must be a file name, got %r" % (at, camel, name))
            if image.get(field):
                raise FringeError(grpc.StatusCode.INVALID_ARGUMENT,
                                  "%s.image.%s and %s.image.%s are both given: keep one"
                                  % (at, camel, at, field))
            path = pathlib.Path(folder) / name
            try:
                data = path.read_bytes()
            except OSError as e:
                raise FringeError(grpc.StatusCode.NOT_FOUND if isinstance(e, FileNotFoundError)
                                  else grpc.StatusCode.INVALID_ARGUMENT,
                                  "cannot read %s.image.%s %s: %s" % (at, camel, path, e.strerror)
                                  ) from None
            image[field] = base64.b64encode(data).decode("ascii")
    return scene


def _mask_files(grating):
    if not isinstance(grating, dict) or not isinstance(grating.get("image"), dict):
        return False
    image = grating["image"]
    return any(image.get(camel) or image.get(snake) for camel, snake, _ in _MASK_FILES)

"""Fringe's Python client: diffraction renders from a fringe-server as numpy
arrays.

    import fringe
    with fringe.Client("127.0.0.1:50051") as c:
        r = c.render("examples/slit.json")          # or a dict of SCENE.md's JSON
        r.image, r.x, r.y, r.metadata["method"]

Client.render, rays, wdf, plan and sweep; every failure raises FringeError
(its gRPC code and the server's message, which names the field).
"""
from fringe._version import __version__
from fringe.client import DEFAULT_TIMEOUT_S, Client
from fringe.errors import FringeError
from fringe.results import RAY_COLUMNS, RayArray, RenderResult, SweepResult, WdfResult
from fringe.scene import load_scene, to_message

__all__ = ["Client", "FringeError", "RenderResult", "RayArray", "WdfResult", "SweepResult",
           "RAY_COLUMNS", "DEFAULT_TIMEOUT_S", "load_scene", "to_message", "__version__"]

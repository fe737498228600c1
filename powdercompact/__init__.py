"""powdercompact: finite-element compaction of an array of elastic-perfectly-plastic spheres.

Array conventions used throughout (see docs/architecture.md):
  e element, q quadrature point, a/b local node, d/f displacement component,
  i/j/k/l tensor indices of 3x3 tensors ordered (r, z, theta) in axisymmetry and
  (x, y, out-of-plane) in plane strain.
"""

__version__ = "0.1.0"


def __getattr__(name):
    """``powdercompact.run(scene)`` and ``powdercompact.resume(...)`` without importing the solver
    at package import time."""
    if name in ("run", "resume"):
        from powdercompact import runner

        return runner.run_scene if name == "run" else runner.resume
    raise AttributeError(f"module 'powdercompact' has no attribute {name!r}")

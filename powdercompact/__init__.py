"""powdercompact: finite-element compaction of an array of elastic-perfectly-plastic spheres.

- ``powdercompact.run(scene, out_dir=None)`` runs a scene (``powdercompact.scene.load_scene``)
  and returns its History; ``powdercompact.resume(...)`` continues from a checkpoint.
- ``powdercompact.scene``: scenes and their validation (docs/scene.md).
- ``powdercompact.studies``: many runs, parameter sweeps, yield surfaces, isodensity curves;
  ``powdercompact.paper``: the reproduction of the paper on top of them.

Array conventions used throughout (see docs/architecture.md):
  e element, q quadrature point, a/b local node, d/f displacement component,
  i/j/k/l tensor indices of 3x3 tensors ordered (r, z, theta) in axisymmetry and
  (x, y, out-of-plane) in plane strain.
"""

__version__ = "0.1.0"
__all__ = ["__version__", "resume", "run", "scene", "studies"]


def __getattr__(name):
    """``powdercompact.run(scene)``, ``powdercompact.resume(...)`` and the ``scene`` and
    ``studies`` subpackages without importing the solver at package import time."""
    if name in ("run", "resume"):
        # lazy: `import powdercompact` stays light; the solver loads on first use
        from powdercompact import runner

        return runner.run_scene if name == "run" else runner.resume
    if name in ("scene", "studies"):
        # lazy: `import powdercompact` stays light; the solver loads on first use
        import importlib

        return importlib.import_module(f"powdercompact.{name}")
    raise AttributeError(f"module 'powdercompact' has no attribute {name!r}")


def __dir__():
    return sorted(set(globals()) | set(__all__))

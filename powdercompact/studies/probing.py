"""Yield probing (paper, section 4.4): precompact, unload, re-load along many directions.

"The representative unit cell ... is first strained to a prescribed relative density and
unloaded to zero macroscopic stress. The compact that results from this operation (the
'precompact') is then re-loaded along a prescribed straining path until it yields. ... The
locus of macroscopic stress at the point of plastic collapse gives the shape of the limit yield
surface."

- :func:`precompact_spec`: one run, compaction (isostatic, closed die, or any stage kind /
  psi/pi that takes a density target) to ``density``, then an unload stage, checkpointing;
- :func:`probe_specs`: the precompact plus one probe per direction, each resuming from the
  unloaded precompact and re-loading by a path length ``strain`` (0.01: the paper sees the
  plateaus at 6e-4 to 2e-3). A direction is psi/pi (a proportional path, dEz = dEr tan psi),
  ``"Sz=0"`` (radial compression: only the lateral wall, the top wall left out) or ``"Sr=0"``
  (uniaxial compression: only the top wall). Probes take small steps (``strain / 100`` first,
  at most ``strain / 40``) so that the knee is resolved;
- :func:`yield_surface`: from the histories of :func:`~powdercompact.studies.runs.run_many`,
  the yield points (Sr, Sz), (Sm, S), the strain-rate normals (2 dEr, dEz) and the loading
  point of the precompact (where the paper finds a corner of the surface).

Runs are named ``<kind>_<density>`` (``isostatic_0.8``, ``psi1.35_0.8``) and
``<precompact>/<direction>`` flattened as ``<precompact>_<label>`` with labels ``Sz0``,
``psi1.25``, ``Sr0`` (:func:`precompact_name`, :func:`probe_name`).
"""

from __future__ import annotations

import copy
import logging
import math
from dataclasses import dataclass, field

import numpy as np

from powdercompact.cells.measures_2d import mean_and_deviatoric
from powdercompact.loadpaths.paths import LOADPATHS, Proportional, ProportionalParameters
from powdercompact.studies.loading import proportional, radial, stage, uniaxial, unload
from powdercompact.studies.runs import RunSpec
from powdercompact.studies.yield_point import YieldNotFound, YieldPoint, yield_point

log = logging.getLogger("powdercompact.studies")

DIRECTIONS = ("Sz=0", 1.0, 1.03, 1.15, 1.25, 1.35, 1.47, 1.5, "Sr=0")
MODEL_KEYS = ("scene", "geometry", "mesh", "material", "kinematics", "stepping", "output")
_KIND_PSI = {"isostatic": 1.25, "closed_die": 1.5}


def _base(base: dict, stage: dict | None = None) -> dict:
    """The model and option tables of ``base`` (its [load] is the study's), and its
    [walls.<label>] tables (shape, friction) of the walls ``stage`` has: every one for the
    precompact (``stage`` None), the top wall alone on an Sr = 0 probe, the lateral one on Sz
    = 0 (a probe's scene names no wall its stage leaves out)."""
    out = {k: copy.deepcopy(v) for k, v in base.items() if k in MODEL_KEYS}
    walls = {w: copy.deepcopy(v) for w, v in base.get("walls", {}).items()
             if stage is None or w in LOADPATHS.get(stage["kind"]).walls}
    if walls:
        out["walls"] = walls
    return out


def precompact_name(kind, density: float) -> str:
    return f"{_kind_label(kind)}_{density:g}"


def _kind_label(kind) -> str:
    return f"psi{float(kind):g}" if isinstance(kind, int | float) else str(kind)


def direction_label(direction) -> str:
    """``Sz0``, ``Sr0`` or ``psi<psi/pi>``."""
    if isinstance(direction, str):
        if direction not in ("Sz=0", "Sr=0"):
            raise ValueError(f"direction {direction!r}: psi/pi in [1, 1.5], 'Sz=0' or 'Sr=0'")
        return direction.replace("=", "")
    return f"psi{float(direction):g}"


def probe_name(precompact: str, direction) -> str:
    return f"{precompact}_{direction_label(direction)}"


def _compaction_stage(kind, density: float) -> dict:
    if isinstance(kind, int | float):
        return proportional(float(kind), to_density=float(density))
    return stage(str(kind), to_density=float(density))


def precompact_spec(base: dict, kind, density: float, name=None) -> RunSpec:
    """Compact along ``kind`` ("isostatic", "closed_die", another stage kind, or psi/pi as a
    number) to ``density``, unload to zero stress; checkpoints after each stage."""
    name = name or precompact_name(kind, density)
    scene = _base(base)
    scene["scene"] = {**scene.get("scene", {}), "name": name}
    scene["load"] = {"stage": [_compaction_stage(kind, density), unload()]}
    scene.setdefault("output", {})["checkpoint"] = True
    return RunSpec(name, scene)


def probe_stage(direction, strain: float) -> dict:
    """The re-loading stage along ``direction`` by path length ``strain``, its target an
    offset from where it starts (RunSpec ``relative``)."""
    if direction == "Sz=0":
        return radial(to_Er=-strain)
    if direction == "Sr=0":
        return uniaxial(to_Ez=-strain)
    if isinstance(direction, str):
        direction_label(direction)  # raises
    path = Proportional.from_parameters(ProportionalParameters(psi_pi=float(direction)))
    dEr, dEz = path.direction()
    if dEz == 0:  # psi = pi: radial straining, Ez = 0
        return proportional(float(direction), to_Er=strain * dEr)
    return proportional(float(direction), to_Ez=strain * dEz)


def probe_specs(base: dict, kind, density: float, directions=DIRECTIONS, strain=0.01, *,
                stepping: dict | None = None, name=None) -> list[RunSpec]:
    """The precompact and one probe per direction (each ``resume_from`` the precompact).

    ``stepping`` overrides the probes' [stepping] (default: first increment strain/100, at
    most strain/40).
    """
    pre = precompact_spec(base, kind, density, name)
    specs = [pre]
    for d in directions:
        reload = probe_stage(d, strain)
        scene = _base(base, reload)
        scene["scene"] = {**scene.get("scene", {}), "name": probe_name(pre.name, d)}
        scene["load"] = {"stage": [reload]}
        st = scene.setdefault("stepping", {})
        st.update({"initial_increment": strain / 100, "max_increment": strain / 40})
        if st.get("min_increment", 1e-7) >= st["initial_increment"]:
            st["min_increment"] = st["initial_increment"] / 1000
        st.update(stepping or {})
        out = scene.setdefault("output", {})
        out["checkpoint"] = False
        specs.append(RunSpec(probe_name(pre.name, d), scene, resume_from=pre.name,
                             relative=True))
    return specs


@dataclass
class YieldSurface:
    """Yield points of one precompact (paper, Figs. 14-16), in the order of ``directions``.

    ``Sr``, ``Sz``: the points in (Sr, Sz) / sigma_y (compression positive); ``Sm``, ``S``
    the same in (Sm, S); ``normals``: unit strain-rate vectors (2 dEr, dEz) at yield (normal
    to the surface by normality); ``loading_point``: (Sr, Sz) at the end of the precompact's
    compaction, ``loading_normal``: its (2 dEr, dEz), ``unloaded``: (Er, Ez) the probes start
    from. Directions whose probe failed or did not reach yield hold NaN; ``missing`` says why.
    """

    kind: object
    density: float
    directions: tuple
    Sr: np.ndarray
    Sz: np.ndarray
    normals: np.ndarray
    loading_point: tuple[float, float]
    loading_normal: tuple[float, float]
    unloaded: tuple[float, float]
    points: list = field(default_factory=list)
    missing: dict = field(default_factory=dict)
    method: str = "offset"

    @property
    def Sm(self) -> np.ndarray:
        return mean_and_deviatoric(self.Sz, self.Sr)[0]

    @property
    def S(self) -> np.ndarray:
        return mean_and_deviatoric(self.Sz, self.Sr)[1]

    @property
    def loading_point_mS(self) -> tuple[float, float]:
        """The loading point in (Sm, S)."""
        Sr, Sz = self.loading_point
        return mean_and_deviatoric(Sz, Sr)


def _unit(a, b):
    n = math.hypot(a, b)
    return (a / n, b / n) if n > 0 else (math.nan, math.nan)


def yield_surface(histories, kind, density, method="offset", offset=0.002, *,
                  directions=DIRECTIONS, name=None, **options) -> YieldSurface:
    """The yield surface of the precompact ``kind``/``density`` from ``histories`` (the
    run_many result of :func:`probe_specs`); ``options`` go to
    :func:`~powdercompact.studies.yield_point.yield_point` (stress, fraction, fit, ...)."""
    pre_name = name or precompact_name(kind, density)
    pre = histories[pre_name]
    if pre.status != "completed" or len(pre) == 0:
        raise ValueError(f"precompact {pre_name!r} did not complete: "
                         f"{pre.info.get('message', pre.status)}")
    load = pre.stage(1)
    loading = (float(load["Sr_sy"][-1]), float(load["Sz_sy"][-1]))
    if len(load["Er"]) > 1:
        n = _unit(2 * (load["Er"][-1] - load["Er"][-2]), load["Ez"][-1] - load["Ez"][-2])
    else:
        n = _unit(2 * load["Er"][-1], load["Ez"][-1])
    last = {k: float(pre[k][-1]) for k in ("Er", "Ez", "Sr_sy", "Sz_sy")}
    Sr, Sz, normals, points, missing = [], [], [], [], {}
    for d in directions:
        pname = probe_name(pre_name, d)
        h = histories.get(pname)
        p: YieldPoint | None = None
        if h is None:
            missing[d] = "not run"
        elif h.status != "completed" and len(h) == 0:
            missing[d] = h.info.get("message", "failed")
        else:
            try:
                p = yield_point(h, method, offset, start=last, **options)
            except YieldNotFound as exc:
                missing[d] = str(exc)
        if p is None:
            log.warning("yield surface %s: no yield point along %s: %s", pre_name, d,
                        missing[d])
            Sr.append(math.nan), Sz.append(math.nan), normals.append((math.nan, math.nan))
        else:
            Sr.append(p.Sr_sy), Sz.append(p.Sz_sy), normals.append(_unit(*p.normal))
        points.append(p)
    return YieldSurface(kind, float(density), tuple(directions), np.array(Sr), np.array(Sz),
                        np.array(normals, dtype=float).reshape(-1, 2), loading, n,
                        (last["Er"], last["Ez"]), points, missing, method)

"""Isodensity curves (paper, section 4.3.2, Fig. 12).

"The procedure consists of deforming a powder aggregate continuously along different stress
paths, and evaluating the locus of stress states required to produce a compact of prescribed
relative density." The paper plots the loci for density 0.7, 0.8 and 0.95 in (Sm, S) / sigma_y,
Sm = (2 Sr + Sz)/3, S = Sz - Sr.

- :func:`path_specs`: one continuous proportional path per psi/pi (dEz = dEr tan psi) to
  ``to_density``. psi = pi is radial straining (Ez = 0: the top wall held, density grows by Er
  alone, density = (2/3) exp(-2 Er)); psi = 1.5 pi is closed die (Er = 0). Every target below
  full density is reachable by the kinematics of any such path; whether the solver gets there
  (psi = pi drives material into the shrinking gap at the pole) is the run's business: a run
  that fails keeps its rows and :func:`isodensity` uses the densities it did reach.
- :func:`isodensity`: for each density, the (Sm, S) where each history's density first
  crosses it, interpolated linearly in density between the two increments that bracket it.
  A history that starts from the undeformed cell (not resumed) begins at density 2/3 with zero
  stress, which is prepended.
"""

from __future__ import annotations

import copy
import logging

import numpy as np

from powdercompact.scene import INITIAL_DENSITY
from powdercompact.solver.landing import tolerance
from powdercompact.studies.loading import proportional
from powdercompact.studies.runs import RunSpec

log = logging.getLogger("powdercompact.studies")

PSIS = (1.0, 1.1, 1.25, 1.35, 1.5)
DENSITIES = (0.7, 0.8, 0.95)
_MODEL_KEYS = ("scene", "geometry", "mesh", "material", "kinematics", "stepping", "output")


def path_name(psi_pi: float, to_density: float) -> str:
    return f"path_psi{float(psi_pi):g}_{float(to_density):g}"


def path_specs(base: dict, psis=PSIS, to_density=0.95) -> list[RunSpec]:
    """One proportional path per psi/pi in ``psis`` to ``to_density``, from the model and
    option tables of ``base``; named ``path_psi<psi>_<density>``."""
    specs = []
    for psi in psis:
        scene = {k: copy.deepcopy(v) for k, v in base.items() if k in _MODEL_KEYS}
        name = path_name(psi, to_density)
        scene["scene"] = {**scene.get("scene", {}), "name": name}
        scene["load"] = {"stage": [proportional(float(psi), to_density=float(to_density))]}
        specs.append(RunSpec(name, scene))
    return specs


def crossing(history, density: float):
    """(Sm_sy, S_sy) where ``history`` first reaches ``density`` (linear interpolation in
    density), or None if it never does. A run that stopped on it reaches it to the landing
    tolerance (solver/landing.py), from either side."""
    c = history.columns if hasattr(history, "columns") else history
    d = np.asarray(c["density"], float)
    Sm, S = np.asarray(c["Sm_sy"], float), np.asarray(c["S_sy"], float)
    info = getattr(history, "info", {}) or {}
    if "resumed_from" not in info:
        d, Sm, S = np.r_[INITIAL_DENSITY, d], np.r_[0.0, Sm], np.r_[0.0, S]
    hits = np.nonzero(d >= density - tolerance("density", density))[0]
    if not len(hits):
        return None
    i = int(hits[0])
    if i == 0:
        return (float(Sm[0]), float(S[0])) if d[0] == density else None
    f = min((density - d[i - 1]) / (d[i] - d[i - 1]), 1.0)
    return (float(Sm[i - 1] + f * (Sm[i] - Sm[i - 1])), float(S[i - 1] + f * (S[i] - S[i - 1])))


def isodensity(histories, densities=DENSITIES) -> dict[float, np.ndarray]:
    """{density: array (n, 2) of (Sm_sy, S_sy)}, one row per history (in the mapping's order)
    that reaches the density; the ones that do not are left out (and logged)."""
    items = list(histories.items()) if hasattr(histories, "items") else list(
        enumerate(histories))
    out = {}
    for density in densities:
        rows = []
        for name, h in items:
            p = crossing(h, density)
            if p is None:
                log.info("isodensity %g: run %s does not reach it", density, name)
            else:
                rows.append(p)
        out[density] = np.array(rows, dtype=float).reshape(-1, 2)
    return out


def isodensity_points(histories, density: float) -> dict[str, tuple[float, float] | None]:
    """{name: (Sm_sy, S_sy) or None} at one density: which path gave which point."""
    return {name: crossing(h, density) for name, h in histories.items()}

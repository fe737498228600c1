"""The yield point of a re-loading (probe) history: offset and plateau definitions.

The paper (section 4.4) re-loads a precompact along a straining path "until it yields": "In
general, plastic collapse of a precompact occurs in an elastic, perfectly plastic manner. The
macroscopic stress displays a plateau at a macroscopic strain of 6e-4 to 2e-3 as psi varies
from pi to 3 pi/2. For cases where the limiting yield stress is not clear, we have evaluated
yield at 0.002 plastic strain." (paper, sec. 4.4: yield is the plateau stress, or where
the response departs by a plastic (offset) strain of 0.002 from the elastic reloading line.)

Both definitions work on one curve, stress against strain along the path:

- the path strain ``e`` is the length of the macroscopic strain path, the arc length of
  (Er, Ez) from the first point (for a proportional path the control length; for radial or
  uniaxial re-loading it includes the free strain component);
- the path stress ``sigma`` is, by default, the size of the macroscopic stress,
  sqrt(Sr^2 + Sz^2) / sigma_y (``stress="norm"``), or any history column (``stress="Sm_sy"``);
- the elastic reloading line ``sigma = k (e - e0)`` is a least-squares line through the
  stiffest linear run of increments before the first plateau: the increments whose rate
  d sigma / d e is within ``linearity`` (10 %) of the largest rate seen before the rate first
  falls below ``fraction`` of it. Re-loading a precompact starts with a softer "toe" while the
  unloaded contacts re-seat (level-1 closed-die precompact at density 0.69: rates 27, 110, 117,
  then 258 sigma_y per unit strain up to the plateau), so the line is not forced through the
  first increment; ``e0`` (the strain where the line meets zero stress) absorbs the toe, as
  in toe-compensated offset yield of a tensile test. A bilinear curve gives its own line.

``method="offset"``: yield is where the plastic (offset) strain ``e - e0 - sigma / k`` first
reaches ``offset`` (0.002), interpolated linearly between the two increments that bracket it.
``method="plateau"``: yield is the start of the first increment whose rate d sigma / d e falls
below ``fraction`` (5 %) of the elastic slope k: the plateau stress.

The strain-rate direction returned with the point, (dEr, dEz) as a unit vector (compression
negative), is that of the increment at yield (the one bracketing the offset point, or the
first plateau increment); the yield surface's outward normal in (Sr, Sz) is along
(2 dEr, dEz) with the signs of compression (paper, Fig. 14).
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass

import numpy as np

from powdercompact.cells.measures_2d import mean_and_deviatoric

METHODS = ("offset", "plateau")
OFFSET = 0.002  # plastic strain at yield where no plateau is clear (paper, sec. 4.4)


class YieldNotFound(ValueError):
    """The history does not reach yield by the chosen definition (a probe too short)."""


@dataclass(frozen=True)
class YieldPoint:
    """A yield point. Unpacks as ``(index, Sr_sy, Sz_sy, dEr, dEz)``.

    ``index``: the row of the history at yield, fractional when interpolated (offset);
    ``strain``/``stress``: the path strain and path stress there; ``slope``/``e0``: the
    elastic reloading line ``stress = slope (strain - e0)``; ``plastic_strain``: the offset
    strain there; ``Er``/``Ez``: the macroscopic strains at yield.
    """

    index: float
    Sr_sy: float
    Sz_sy: float
    dEr: float
    dEz: float
    strain: float = float("nan")
    stress: float = float("nan")
    slope: float = float("nan")
    e0: float = 0.0
    plastic_strain: float = float("nan")
    Er: float = float("nan")
    Ez: float = float("nan")
    method: str = "offset"

    def __iter__(self):
        return iter((self.index, self.Sr_sy, self.Sz_sy, self.dEr, self.dEz))

    @property
    def Sm_sy(self) -> float:
        """Mean stress (2 Sr + Sz) / 3 (measures_2d.mean_and_deviatoric)."""
        return mean_and_deviatoric(self.Sz_sy, self.Sr_sy)[0]

    @property
    def S_sy(self) -> float:
        """Deviatoric measure Sz - Sr (measures_2d.mean_and_deviatoric)."""
        return mean_and_deviatoric(self.Sz_sy, self.Sr_sy)[1]

    @property
    def normal(self) -> tuple[float, float]:
        """The strain-rate vector (2 dEr, dEz) at yield (normal to the yield surface)."""
        return 2 * self.dEr, self.dEz


def _columns(history) -> Mapping[str, np.ndarray]:
    return history.columns if hasattr(history, "columns") else history


def _row(start) -> dict[str, float]:
    """A start point: a mapping with Er, Ez (and Sr_sy, Sz_sy, zero when absent)."""
    if isinstance(start, Mapping):
        return {k: float(start.get(k, 0.0)) for k in ("Er", "Ez", "Sr_sy", "Sz_sy")}
    Er, Ez, *rest = (float(x) for x in start)
    Sr, Sz = (rest + [0.0, 0.0])[:2]
    return {"Er": Er, "Ez": Ez, "Sr_sy": Sr, "Sz_sy": Sz}


def path_curve(history, start=None, stress="norm"):
    """Arrays (Er, Ez, Sr, Sz, e, sigma) of a history, ``start`` (if given) prepended;
    ``e`` is the arc length of (Er, Ez) from the first point."""
    c = _columns(history)
    Er, Ez = np.asarray(c["Er"], float), np.asarray(c["Ez"], float)
    n = len(Er)
    Sr = np.asarray(c["Sr_sy"], float) if "Sr_sy" in c else np.zeros(n)
    Sz = np.asarray(c["Sz_sy"], float)
    extra = None
    if stress not in ("norm",):
        extra = np.asarray(c[stress], float)
    if start is not None:
        s = _row(start)
        Er, Ez = np.r_[s["Er"], Er], np.r_[s["Ez"], Ez]
        Sr, Sz = np.r_[s["Sr_sy"], Sr], np.r_[s["Sz_sy"], Sz]
        if extra is not None:
            Sm0, S0 = mean_and_deviatoric(s["Sz_sy"], s["Sr_sy"])
            first = {"Sm_sy": Sm0, "S_sy": S0, "Sr_sy": s["Sr_sy"],
                     "Sz_sy": s["Sz_sy"]}.get(stress, 0.0)
            extra = np.r_[first, extra]
    e = np.r_[0.0, np.cumsum(np.hypot(np.diff(Er), np.diff(Ez)))]
    sigma = np.hypot(Sr, Sz) if extra is None else extra
    return Er, Ez, Sr, Sz, e, sigma


def _rates(e, sigma) -> np.ndarray:
    de, ds = np.diff(e), np.diff(sigma)
    with np.errstate(divide="ignore", invalid="ignore"):
        return np.where(de > 0, ds / np.where(de > 0, de, 1.0), np.nan)


def elastic_line(e, sigma, linearity=0.1, fraction=0.05):
    """(k, e0, last) of the elastic reloading line sigma = k (e - e0): a least-squares line
    through the increments of the stiffest linear run before the first plateau (rates within
    ``linearity`` of the largest rate before the rate first falls below ``fraction`` of it);
    ``last`` is the index of the last point of that run."""
    rate = _rates(e, sigma)
    ok = np.isfinite(rate)
    if not ok.any():
        raise YieldNotFound("the history does not move along its path")
    top, end = -np.inf, len(rate)
    for j, r in enumerate(rate):
        if not ok[j]:
            continue
        if top > 0 and r < fraction * top:
            end = j  # the first plateau increment
            break
        top = max(top, r)
    if not top > 0:
        raise YieldNotFound(f"the stress does not rise along the path (rate {top:.3g})")
    peak = int(np.nanargmax(np.where(ok[:end], rate[:end], -np.inf)))
    lo = hi = peak
    near = ok & (rate >= (1 - linearity) * top)
    while lo > 0 and (near[lo - 1] or not ok[lo - 1]):
        lo -= 1
    while hi + 1 < end and (near[hi + 1] or not ok[hi + 1]):
        hi += 1
    x, y = e[lo:hi + 2], sigma[lo:hi + 2]
    if len(x) == 2:
        k = float(rate[peak])
    else:
        k = float(np.polyfit(x, y, 1)[0])
    e0 = float(np.mean(x) - np.mean(y) / k)
    return k, e0, hi + 1


def _unit(dEr, dEz):
    n = float(np.hypot(dEr, dEz))
    return (float(dEr) / n, float(dEz) / n) if n > 0 else (0.0, 0.0)


def yield_point(history, method: str = "offset", offset: float = OFFSET, *, start=None,
                stress: str = "norm", fraction: float = 0.05,
                linearity: float = 0.1) -> YieldPoint:
    """The yield point of a re-loading history (module docstring for the definitions).

    ``history``: a History or a mapping of columns (Er, Ez, Sz_sy and, axisymmetric, Sr_sy);
    ``start``: the state the re-loading starts from (the unloaded precompact: a mapping with
    Er, Ez, Sr_sy, Sz_sy, or a tuple (Er, Ez[, Sr_sy, Sz_sy])), prepended to the rows; a probe's
    own history starts with its first increment. Raises :class:`YieldNotFound` when the
    history does not reach yield.
    """
    if method not in METHODS:
        raise ValueError(f"method {method!r}: allowed {', '.join(METHODS)}")
    Er, Ez, Sr, Sz, e, sigma = path_curve(history, start, stress)
    if len(e) < 3:
        raise YieldNotFound(f"{len(e)} points: too few for an elastic line and yield")
    shift = 1 if start is not None else 0
    k, e0, last = elastic_line(e, sigma, linearity, fraction)
    common = dict(slope=k, e0=e0, method=method)
    if method == "offset":
        g = e - e0 - sigma / k - offset
        hits = np.nonzero(g[last:] >= 0)[0]
        if not len(hits):
            raise YieldNotFound(f"plastic strain reaches {g[last:].max() + offset:.3g} < "
                                f"offset {offset:g}: re-load further")
        i = int(hits[0]) + last
        f = float(-g[i - 1] / (g[i] - g[i - 1])) if g[i] != g[i - 1] else 1.0

        def at(a):
            return float(a[i - 1] + f * (a[i] - a[i - 1]))

        dEr, dEz = _unit(Er[i] - Er[i - 1], Ez[i] - Ez[i - 1])
        return YieldPoint(i - 1 + f - shift, at(Sr), at(Sz), dEr, dEz, strain=at(e),
                          stress=at(sigma), plastic_strain=at(e) - e0 - at(sigma) / k,
                          Er=at(Er), Ez=at(Ez), **common)
    rate = _rates(e, sigma)
    hits = last + np.nonzero(rate[last:] < fraction * k)[0]
    if not len(hits):
        raise YieldNotFound(f"no increment with a rate below {fraction:g} of the elastic "
                            f"slope {k:.3g}: no plateau yet, re-load further")
    j = int(hits[0])  # segment j runs from point j to j + 1: the plateau starts at point j
    dEr, dEz = _unit(Er[j + 1] - Er[j], Ez[j + 1] - Ez[j])
    return YieldPoint(float(j - shift), float(Sr[j]), float(Sz[j]), dEr, dEz,
                      strain=float(e[j]), stress=float(sigma[j]),
                      plastic_strain=float(e[j] - e0 - sigma[j] / k), Er=float(Er[j]),
                      Ez=float(Ez[j]), **common)

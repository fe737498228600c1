"""Richardson extrapolation of a quantity over three meshes and its grid convergence index.

The estimator is Roache's (Roache 1994, "Perspective: a method for uniform reporting of grid
refinement studies", J. Fluids Eng. 116; Roache 1998, "Verification and Validation in
Computational Science and Engineering", ch. 5) in the form of Celik et al. (2008), "Procedure
for estimation and reporting of uncertainty due to discretization in CFD applications",
J. Fluids Eng. 130, 078001, for a constant refinement ratio r (docs/accuracy.md, "The
estimator"):

    e21 = f2 - f1, e32 = f3 - f2 (f1 the finest of the three meshes, f3 the coarsest)
    R = e21 / e32; 0 < R < 1: monotone convergence, observed order p = ln(1/R) / ln r
    f_ext = f1 + (f1 - f2) / (r^p' - 1), GCI = Fs |f1 - f2| / (r^p' - 1)

with p' the observed order bounded to [P_MIN, formal order] (Roache's advice: never credit a
mesh with more than its formal order) and Fs = 1.25 while the observed order lies in that band,
Fs = 3 when it had to be bounded (outside the asymptotic range). R <= 0 is oscillatory
convergence and R >= 1 divergence: there is no order; f_ext is the finest value and the
uncertainty the largest change between the three, times Fs = 3 for divergence (a bound in the
spirit of Stern et al. 2001, J. Fluids Eng. 123, who take half the range for oscillation).
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass

FS_ASYMPTOTIC = 1.25
FS_OUTSIDE = 3.0
P_MIN = 0.5


@dataclass(frozen=True)
class Estimate:
    """A quantity's extrapolated value from its three finest meshes (module docstring).

    ``values``: coarse to fine; ``order``: the observed order (nan without one);
    ``uncertainty``: the absolute error band of the finest value ``values[-1]`` (its
    GCI), which also bounds the extrapolation; ``behaviour``: monotone, bounded (monotone,
    order outside [P_MIN, formal]), oscillatory, divergent, converged (no change), two meshes
    (no observed order: :func:`two_meshes`) or insufficient.
    """

    values: tuple
    ratio: float
    order: float
    extrapolated: float
    uncertainty: float
    behaviour: str

    @property
    def relative_uncertainty(self) -> float:
        den = abs(self.extrapolated)
        return self.uncertainty / den if den > 0 else math.nan

    def as_dict(self) -> dict:
        return {**asdict(self), "relative_uncertainty": self.relative_uncertainty}


def two_meshes(values, ratio: float, formal_order: float) -> Estimate:
    """Two meshes only: no observed order; Roache's two-grid GCI with the formal order and
    Fs = 3 (Roache 1998, sec. 5.9), the extrapolation made with the formal order."""
    f2, f1 = (float(v) for v in values[-2:])
    denom = ratio**formal_order - 1.0
    return Estimate(tuple(float(v) for v in values), ratio, math.nan,
                    f1 + (f1 - f2) / denom, FS_OUTSIDE * abs(f1 - f2) / denom, "two meshes")


def richardson(values, ratio: float = 2.0, formal_order: float = 2.0) -> Estimate:
    """The estimate from the three finest of ``values`` (coarse to fine, refined by ``ratio``
    each; nan values are not meshes and give "insufficient")."""
    vals = tuple(float(v) for v in values)
    nan = math.nan
    if len(vals) >= 2 and all(math.isfinite(v) for v in vals[-2:]) and (
            len(vals) == 2 or not math.isfinite(vals[-3])):
        return two_meshes(vals, ratio, formal_order)
    if len(vals) < 3 or not all(math.isfinite(v) for v in vals[-3:]):
        last = vals[-1] if vals else nan
        return Estimate(vals, ratio, nan, last, nan, "insufficient")
    f3, f2, f1 = vals[-3:]
    e21, e32 = f2 - f1, f3 - f2
    scale = max(abs(f1), abs(f2), abs(f3), 1e-300)
    if abs(e21) <= 1e-14 * scale:
        return Estimate(vals, ratio, nan, f1, abs(e21), "converged")
    R = e21 / e32 if e32 != 0 else math.inf
    if not 0 < R < 1:
        spread = max(abs(e21), abs(e32))
        if R <= 0:
            return Estimate(vals, ratio, nan, f1, spread, "oscillatory")
        return Estimate(vals, ratio, nan, f1, FS_OUTSIDE * spread, "divergent")
    p = math.log(1.0 / R) / math.log(ratio)
    p_used = min(max(p, P_MIN), formal_order)
    fs = FS_ASYMPTOTIC if p_used == p else FS_OUTSIDE
    denom = ratio**p_used - 1.0
    return Estimate(vals, ratio, p, f1 + (f1 - f2) / denom, fs * abs(f1 - f2) / denom,
                    "monotone" if p_used == p else "bounded")

"""YieldSurfaceModel: the abstract base for yield surfaces and the curves derived from them."""

from __future__ import annotations

from abc import abstractmethod

import numpy as np

from powdercompact.cells.measures_2d import axial_and_radial
from powdercompact.comparators.base import ComparatorModel
from powdercompact.comparators.quantities import quantity


class YieldSurfaceModel(ComparatorModel, abstract=True):
    """A macroscopic yield surface phi(Sm, S; density) = 0 for axisymmetric stress states.

    A subclass fills three hooks, all in units of sigma_y with compression negative:
    ``yield_function`` (phi itself, < 0 inside), ``hydrostatic_sy`` (the magnitude P of the
    hydrostatic yield point (Sm, S) = (-P, 0)) and ``deviatoric_sy`` (|S| on the surface at
    Sm, NaN where the line Sm = const misses it). The base then predicts ``Py_sy(density)``,
    ``yield_S_sy(Sm_sy; density)`` and the curves ``yield_surface(density)`` in (Sm, S) and
    ``yield_surface_rz(density)`` in (Sr, Sz), with Sz = Sm + 2 S / 3 and Sr = Sm - S / 3
    (inverting Sm = (2 Sr + Sz) / 3, S = Sz - Sr; docs/theory.md section 9).
    """

    @abstractmethod
    def yield_function(self, Sm_sy, S_sy, density, **params):
        """phi(Sm, S; density): negative inside the surface, zero on it."""

    @abstractmethod
    def hydrostatic_sy(self, density, **params):
        """P/sigma_y > 0 such that (Sm, S) = (-P, 0) is on the surface."""

    @abstractmethod
    def deviatoric_sy(self, Sm_sy, density, **params):
        """|S|/sigma_y on the surface at Sm/sigma_y; NaN where there is no such point."""

    @quantity("Py_sy(density)")
    def _py_sy(self, density, **params):
        return self.hydrostatic_sy(density, **params)

    @quantity("yield_S_sy(Sm_sy; density)")
    def _yield_s_sy(self, Sm_sy, *, density, **params):
        return self.deviatoric_sy(Sm_sy, np.asarray(density, float), **params)

    @quantity("yield_surface(density)", curve=("Sm_sy", "S_sy"))
    def _yield_surface(self, density, *, n: int = 201, **params):
        """The compressive half Sm <= 0, from (0, +S0) through the hydrostatic point (-P, 0)
        to (0, -S0). Points follow Sm = -P cos(theta), theta in [-pi/2, pi/2], so they gather
        near the hydrostatic point where a smooth surface turns fastest. S > 0 above the
        hydrostatic point means Sz less compressive than Sr. NaN where P is infinite.
        """
        density = np.asarray(density, float)[..., None]  # (..., 1) against theta (n,)
        pressure = self.hydrostatic_sy(density, **params)
        theta = np.linspace(-np.pi / 2, np.pi / 2, int(n))
        cos = np.cos(theta)
        cos[[0, -1]] = 0.0  # exact Sm = 0 at both ends
        with np.errstate(invalid="ignore"):
            sm = np.where(np.isfinite(pressure), -pressure * cos, np.nan)
            s = -np.sign(theta) * self.deviatoric_sy(sm, density, **params)
        return sm, s

    @quantity("yield_surface_rz(density)", curve=("Sr_sy", "Sz_sy"))
    def _yield_surface_rz(self, density, *, n: int = 201, **params):
        sm, s = self._yield_surface(density, n=n, **params)
        Sz, Sr = axial_and_radial(sm, s)
        return Sr, Sz

    def sample(self, quantity: str) -> tuple[float, dict[str, float]]:
        """For ``yield_S_sy`` the default Sm = 0 is replaced by half the hydrostatic pressure."""
        x, keywords = super().sample(quantity)
        if quantity.startswith("yield_S_sy("):
            params = dict(self.parameters)
            x = -0.5 * float(self.hydrostatic_sy(keywords["density"], **params))
        return x, keywords

"""Stage targets no run could reach, found before any work from the unit cell alone.

- Kinematics: density = (2/3) exp(-(2 Er + Ez)) for the sphere, (pi/4) exp(-(Er + Ez)) for the
  cylinder (measures_2d.density_at, eq. 1), scaled to the density of the undeformed cell when the
  model is known (the meshed particle's volume); the pores close at FULL_DENSITY.
- Limit analysis: in uniaxial compression between frictionless walls a perfectly plastic J2
  particle carries at most Sz <= k sigma_y density, k = 1 (axisymmetric) or 2/sqrt(3) (plane
  strain): the upper-bound theorem with the homogeneous compression field (docs/theory.md,
  "Targets no run can reach").
- Under a curved wall neither bound is drawn (the cell is not the plane's; docs/theory.md,
  "The cell under a curved wall"), and where the walls do not close the cell no density target
  is taken.
"""

from __future__ import annotations

import math

from powdercompact.cells.measures_2d import FULL_DENSITY, density_at
from powdercompact.loadpaths.stops import DELTA_KEY, delta_of_ez, ez_of_delta
from powdercompact.scene.stages import Stage

# Sz / (sigma_y density) of homogeneous frictionless compression, by section
UNIAXIAL_LIMIT = {"axisymmetric": 1.0, "plane_strain": 2.0 / math.sqrt(3.0), "3d": 1.0}


class _Path:
    """Where a run stands between stages: Er, Ez when known, and a density it has reached."""

    def __init__(self, section: str = "axisymmetric", initial: float | None = None,
                 perfectly_plastic: bool = False, kinematic: bool = True) -> None:
        self.section = section
        # the density is reported (nan: the walls do not close the cell) and follows from the
        # strains by eq. 1 (plane walls), so that the kinematic and limit bounds hold
        self.reported = initial is None or math.isfinite(initial)
        self.kinematic = kinematic and self.reported
        initial = initial if self.reported else None
        # the meshed particle's volume over the exact one (1: the exact particle)
        self.fill = 1.0 if initial is None else initial / density_at(0.0, 0.0, section)
        self.pore = self.fill * density_at(0.0, 0.0, section) < FULL_DENSITY
        self.perfectly_plastic = perfectly_plastic
        self.Er: float | None = 0.0
        self.Ez: float | None = 0.0
        self.density = density_at(0.0, 0.0, section, self.fill)
        self.exact = True  # density is the density, not only a lower bound

    def check(self, n: int, stage: Stage) -> list[str]:
        """Problems with stage ``n``'s target given where it starts; then move to its end."""
        if stage.stop is None:  # a path that ends by itself: only its density bound is kept
            self.Er = self.Ez = None
            self.exact = False
            return []
        key, target = stage.stop
        where = f"[load.stage {n}] {key}"
        if key == DELTA_KEY:  # the top wall's approach: Ez = ln(1 - delta/R0), said in delta
            return self._delta(where, stage, target)
        start = {"to_Ez": self.Ez, "to_Er": self.Er, "to_density": self.density}.get(key)
        if key == "to_density" and not self.reported:
            return [f"{where}: the density is not reported for this cell: its top wall is "
                    "narrower than the cell (or a shape that does not give its cap), so the "
                    "walls do not close it; stop on to_Ez or to_Sz_sy instead"]
        if key == "to_density" and self.pore and target >= FULL_DENSITY:
            return [f"{where}: must be below {FULL_DENSITY:g}, where the pores count as closed "
                    f"(got {target!r})"]
        if key == "to_density" and target <= self.density:
            bound = "" if self.exact else "at least "
            return [f"{where}: must exceed the density where the stage starts "
                    f"({bound}{self.density:.4g}) (got {target!r})"]
        if key in ("to_Ez", "to_Er") and start is not None and target >= start:
            return [f"{where}: must be below the {key[3:]} where the stage starts "
                    f"({start:.4g}) (got {target!r}); compression is negative"]
        path = stage.load_path()
        if (key == "to_Sz_sy" and path.walls == ("top",) and self.perfectly_plastic
                and self.kinematic):  # the homogeneous field needs the flat wall
            limit = UNIAXIAL_LIMIT[self.section]
            if -target >= limit * FULL_DENSITY:
                return [f"{where}: impossible target {target!r}: a perfectly plastic particle "
                        f"between frictionless walls carries at most Sz/sigma_y = {limit:.4g} x "
                        f"density in uniaxial compression (limit analysis); the target must be "
                        f"above {-limit * FULL_DENSITY:.4g}"]
        if path.psi is not None:
            return self._along(where, path, key, target)
        self._free(key, target)
        return []

    def _delta(self, where: str, stage: Stage, delta: float) -> list[str]:
        """A to_delta_R0 target: the to_Ez checks of Ez = ln(1 - delta/R0) (:meth:`_ez_end`),
        said in delta/R0 = 1 - e^Ez."""
        start = self.Ez
        problem = self._ez_end(stage, ez_of_delta(delta))
        if problem is None:
            return []
        what, Ez = problem
        if what == "below":
            return [f"{where}: must exceed the delta_R0 where the stage starts "
                    f"({delta_of_ez(start):.4g}) (got {delta!r})"]
        if what == "held":
            return [f"{where}: H is held fixed on a {stage.kind} stage with psi_pi = "
                    f"{stage.load_path().psi_pi:g}; use another stop key"]
        return [f"{where}: impossible target {delta!r}: this {stage.kind} stage closes the "
                f"pores (density {FULL_DENSITY:g}) at delta_R0 = {delta_of_ez(Ez):.4g}; the "
                "target must be below that"]

    def _ez_end(self, stage: Stage, Ez: float) -> tuple[str, float] | None:
        """Move to the end of a stage stopping at ``Ez``, or say why it cannot: ("below",
        the start's Ez), ("held", Ez: the path holds it), ("closes", the Ez where the pores
        close first); the checks of a to_Ez target in :meth:`check` and :meth:`_along`."""
        if self.Ez is not None and Ez >= self.Ez:
            return "below", self.Ez
        path = stage.load_path()
        if path.psi is None:
            self._free("to_Ez", Ez)
            return None
        c, s = path.direction()
        if s == 0:
            return "held", Ez
        if self.Er is None or self.Ez is None:
            self._free("to_Ez", Ez)
            return None
        start = (self.Er, self.Ez)
        full = path.length_to("density", FULL_DENSITY, start, self.density, self.section)
        length = path.length_to("Ez", Ez, start, self.density, self.section)
        if self.kinematic and self.pore and length >= full:
            return "closes", self.Ez + full * s
        self.Er, self.Ez = self.Er + length * c, self.Ez + length * s
        if self.kinematic:
            self.density = density_at(self.Er, self.Ez, self.section, self.fill)
        self.exact = self.kinematic  # a curved wall's cell: the start's density stays a bound
        return None

    def _along(self, where: str, path, key: str, target: float) -> list[str]:
        """A fixed strain ratio: (Er, Ez) moves by s (cos psi, sin psi), s >= 0."""
        c, s = path.direction()
        if (key == "to_Ez" and s == 0) or (key == "to_Er" and c == 0):
            held = key[3:]
            return [f"{where}: {held} is held fixed on a {path.name} stage with psi_pi = "
                    f"{path.psi_pi:g}; use another stop key"]
        if key == "to_Sz_sy" or self.Er is None or self.Ez is None:
            self._free(key, target)
            return []
        start = (self.Er, self.Ez)
        full = path.length_to("density", FULL_DENSITY, start, self.density, self.section)
        length = path.length_to(key[3:], target, start, self.density, self.section)
        if key != "to_density" and self.pore and self.kinematic and length >= full:
            limit = (self.Ez + full * s) if key == "to_Ez" else (self.Er + full * c)
            return [f"{where}: impossible target {target!r}: this {path.name} stage closes the "
                    f"pores (density {FULL_DENSITY:g}) at {key[3:]} = {limit:.4g}; the target "
                    "must be above that"]
        self.Er, self.Ez = self.Er + length * c, self.Ez + length * s
        if self.kinematic:
            self.density = density_at(self.Er, self.Ez, self.section, self.fill)
        self.exact = self.kinematic  # a curved wall's cell: the start's density stays a bound
        return []

    def _free(self, key: str, target: float) -> None:
        """A stage whose end is known only through its target (or not at all)."""
        ends = {"to_Ez": "Ez", "to_Er": "Er"}
        for name in ("Er", "Ez"):
            setattr(self, name, target if ends.get(key) == name else None)
        if key == "to_density":
            self.density = target
        self.exact = key == "to_density"


def target_problems(stages, section: str = "axisymmetric", initial: float | None = None,
                    perfectly_plastic: bool = False, kinematic: bool = True) -> list[str]:
    """Order of stages and reachability of their targets (one line per problem), from the
    density of the undeformed cell ``initial`` (None: the exact sphere's or cylinder's; nan:
    not reported, the walls do not close the cell). ``kinematic``: the density follows from the
    strains by eq. 1 (plane walls); else no pore-closing or limit-analysis bound is drawn."""
    path, problems, loaded = _Path(section, initial, perfectly_plastic, kinematic), [], False
    for n, stage in enumerate(stages, 1):
        if stage.path_class.force_controlled:
            if not loaded:
                problems.append(f"[load.stage {n}] kind: {stage.kind} needs a compaction stage "
                                "before it")
            loaded = False
            continue
        loaded = True
        problems += path.check(n, stage)
    return problems

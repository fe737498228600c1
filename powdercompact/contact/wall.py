"""ContactWall: a rigid surface given by its signed gap g(x) and normal n(x), and its friction.

A wall is a fixed shape translated by ``position`` s along its unit ``direction`` d (the
direction in which it retreats from the body): every wall has exactly one degree of freedom,
driven by a load path or found by force control (solver.wall_control). Contact is enforced
exactly (solver.active_set): an active node is held on the wall by a condition on its normal
displacement, in a nodal frame rotated to n where n is not along an axis (docs/theory.md
section 8, "The contact protocol"). Every wall has a tangential law ``friction``
(contact.friction: "none" by default, the paper's frictionless wall; "sticking"; Coulomb),
declared here so that a plugin's wall takes it as a built-in does, plane or curved (in the
sections; a curved wall's tangential law acts along its tangent at each held node).
"""

from __future__ import annotations

import math
from abc import ABC, abstractmethod
from typing import ClassVar

import numpy as np
from pydantic import Field

from powdercompact.contact.friction import NONE, Friction
from powdercompact.errors import plain, vector
from powdercompact.registry import Declares, NoParameters, Parameters, Registry

AXIS_TOL = 1e-14  # a normal within this of an axis is that axis (no rotated frame needed)


def _unit(v, what: str, label: str) -> np.ndarray:
    """v / |v| for a non-zero vector of 2 components (r, z) or 3 (x, y, z)."""
    v = np.asarray(v, dtype=np.float64).ravel()
    norm = float(np.linalg.norm(v)) if v.size in (2, 3) else 0.0
    if not np.isfinite(norm) or norm == 0.0:
        raise ValueError(f"wall {label!r}: {what} must be a non-zero vector (r, z) or (x, y, z), "
                         f"got {v}")
    return v / norm


def _dot_rows(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Row-wise a . b of (n, d) arrays, summed component by component in order (in 2D the
    same operations, so the same bits, as a[:, 0] b[:, 0] + a[:, 1] b[:, 1])."""
    out = a[:, 0] * b[:, 0]
    for k in range(1, a.shape[1]):
        out = out + a[:, k] * b[:, k]
    return out


class ContactWall(Declares, ABC):
    """A rigid surface acting on candidate surface nodes (the body lies on the side g > 0).

    gap(x): signed distance of the points x (n, dim) from the wall, >= 0 open (dim = 2 for the
    sections (r, z), 3 for section "3d" (x, y, z): the length of ``direction``);
    normal(x): unit normal (n, dim) of the wall at the points' projections, pointing into the
    body, so the wall pushes an active node with a force lambda n, lambda >= 0;
    dgap_dposition(x): dg/ds at fixed x, how a unit move of the wall opens the gap;
    curved: whether n depends on x (the hold is then re-linearised in every Newton iteration).
    ``Parameters`` declares the keys of a scene's [walls.top] table besides ``shape`` (a
    sphere's radius), passed to :meth:`facing`; ``sections`` the sections the shape exists in.
    """

    name: ClassVar[str]
    curved: ClassVar[bool] = False
    # how a flat wall's normal changes as it moves ("" : it does not), for friction's refusal
    turns: ClassVar[str] = ""
    Parameters: ClassVar[type[Parameters]] = NoParameters
    sections: ClassVar[tuple[str, ...]] = ("axisymmetric", "plane_strain")

    def __init__(self, label: str, candidates: np.ndarray, position: float,
                 direction=(0.0, 1.0)):
        self.label = label
        self.candidates = np.asarray(candidates, dtype=np.int64)
        self.position = float(position)
        self.direction = _unit(direction, "direction", label)

    @property
    def dim(self) -> int:
        """Components of a point: 2 (r, z) or 3 (x, y, z)."""
        return len(self.direction)

    @abstractmethod
    def gap(self, x: np.ndarray, position: float | None = None) -> np.ndarray:
        """Signed gap (>= 0 open) of the points x (n, 2), with the wall at ``position``
        (default: where it is)."""

    @abstractmethod
    def normal(self, x: np.ndarray) -> np.ndarray:
        """Unit normal (n, 2) into the body at the points x (n, 2)."""

    @abstractmethod
    def dgap_dposition(self, x: np.ndarray) -> np.ndarray:
        """(n,) dg/ds at fixed x."""

    @abstractmethod
    def touching_position(self, x: np.ndarray) -> float:
        """The position at which the wall just touches the nearest of the points x (n, 2)."""

    @property
    def friction(self) -> Friction:
        """The wall's tangential law (contact.friction; "none" unless set)."""
        return getattr(self, "_friction", NONE)

    @friction.setter
    def friction(self, value) -> None:
        law = Friction.parse(value)
        if law.active and self.curved and self.dim != 2:
            raise ValueError(f"wall {self.label!r}: friction {law.to_scene()!r} on a curved wall "
                             "is for the sections (axisymmetric, plane strain); in 3D friction "
                             'is for plane walls, allowed here: friction = "none"')
        if law.active and self.turns:
            raise ValueError(f"wall {self.label!r}: friction {law.to_scene()!r} is for walls "
                             f"whose normal is fixed; a {self.name} wall {self.turns}, "
                             'allowed: friction = "none"')
        self._friction = law

    def normal_forces(self, f_int: np.ndarray, nodes: np.ndarray, x: np.ndarray) -> np.ndarray:
        """Force each node pushes onto the wall (> 0 compressive), lambda = n . f_int, from the
        internal forces (equal to the wall's reaction at a held node); x: current positions of
        every node (n_nodes, dim)."""
        nodes = np.asarray(nodes, dtype=np.int64)
        f = f_int.reshape(-1, self.dim)[nodes]
        return _dot_rows(self.normal(x[nodes]), f)

    def tangent(self, x: np.ndarray) -> np.ndarray:
        """Unit tangent (n, 2) of the wall at x: the normal turned by +90 degrees (a section's
        wall; a surface in 3D has no one tangent)."""
        if self.dim != 2:
            raise ValueError(f"{self.describe()}: a 3D wall has a tangent plane, not a tangent")
        n = self.normal(x)
        return np.stack([-n[:, 1], n[:, 0]], axis=1)

    @property
    def axis(self) -> str | None:
        """"r" or "z" for a plane normal to that axis (drawn as r or z = position), else None."""
        return None

    @classmethod
    def facing(cls, label, candidates, position, normal, **params) -> ContactWall:
        """The wall whose leading point lies at ``position`` along -normal, approaching the body
        along ``normal`` (into the body): how a model places a wall of any shape where its
        plane would be (the unit cell's top: normal (0, -1), position H)."""
        raise NotImplementedError(f"{cls.__name__} cannot be placed by a model "
                                  "(it defines no facing())")

    def check_section(self, section: str) -> None:
        """Refuse a section the shape does not exist in (a sphere needs axisymmetry)."""
        if section not in self.sections:
            raise ValueError(f"wall {self.label!r}: a {self.name} needs section = "
                             f"{' or '.join(map(repr, self.sections))}, the scene's is "
                             f"{section!r}")

    def outline(self, extent: float, n: int = 65) -> np.ndarray | None:
        """(k, 2) points along the wall's trace in the section, over a length of about
        ``extent`` from its leading point, at r >= 0 (for drawing); None if it has none."""
        return None

    @property
    def curvature_radius(self) -> float | None:
        """The radius of curvature of the wall at its leading point, length (inf for a plane;
        None when the shape does not say): a wall more sharply curved than the surface's node
        spacing is not resolved by the contact (runner/cell_warnings.py)."""
        return None

    def cell_gap(self, extent: float, section: str) -> float | None:
        """The volume between the plane through the wall's leading point and the wall itself,
        over the unit cell's cross-section out to ``extent`` from the axis (the cell's radius R
        for the top wall): what the cell holds beyond the plane (docs/theory.md, "The cell
        under a curved wall"). Axisymmetric: per full revolution; plane strain: per unit
        thickness over the quadrant's half width. None: the wall does not close the cell over
        that extent (an indenter narrower than the cell), or the shape does not say."""
        return None

    def describe(self) -> str:
        return f"{self.name} wall {self.label!r} at {self.position:.6g}"


class PlaneWall(ContactWall):
    """The plane n . (x - origin - s d) = 0, body on the side n . (...) > 0.

    ``normal`` (into the body) may point anywhere; ``direction`` defaults to -normal (the wall
    moves along its normal). The unit cell's flat walls are instances: top n = (0, -1), s = H;
    lateral n = (-1, 0), s = R. A normal of three components (x, y, z) makes a plane of
    section "3d" (the cubic cell's walls n = -e_x, -e_y, -e_z); origin defaults to 0.
    """

    name = "plane"
    sections = ("axisymmetric", "plane_strain", "3d")

    def __init__(self, label, candidates, position, normal=(0.0, -1.0), origin=None,
                 direction=None):
        n = _unit(normal, "normal", label)
        super().__init__(label, candidates, position, -n if direction is None else direction)
        if len(self.direction) != len(n):
            raise ValueError(f"wall {label!r}: direction {vector(self.direction)} and normal "
                             f"{vector(n)} must have the same number of components")
        if float(n @ self.direction) >= 0.0:
            raise ValueError(f"wall {label!r}: direction {vector(self.direction)} must point "
                             f"away from the body (against the normal {vector(n)})")
        # an axis normal is kept exact so that the held dof is the global one
        self.n = np.where(np.abs(n) < AXIS_TOL, 0.0, n)
        self.origin = (np.zeros(len(n)) if origin is None
                       else np.asarray(origin, dtype=np.float64).reshape(len(n)))

    def check_section(self, section: str) -> None:
        """A plane of (r, z) exists in the two sections, one of (x, y, z) in "3d"."""
        super().check_section(section)
        if (section == "3d") != (self.dim == 3):
            raise ValueError(f"wall {self.label!r}: a normal of {self.dim} components does not "
                             f"fit section {section!r} (3 components for \"3d\", else 2)")

    @classmethod
    def facing(cls, label, candidates, position, normal, **params):
        return cls(label, candidates, position, normal=normal, **params)

    @property
    def curvature_radius(self) -> float:
        return math.inf

    def cell_gap(self, extent, section):
        """0: a plane normal to an axis closes the cell at its position (eqs. 1, 4, 5)."""
        return 0.0 if self.dim == 3 or self.axis is not None else None

    @property
    def axis(self):
        if self.dim != 2:
            return None
        if self.n[1] == 0.0 and self.origin[0] == 0.0:
            return "r"
        if self.n[0] == 0.0 and self.origin[1] == 0.0:
            return "z"
        return None

    def _ref(self, position=None) -> np.ndarray:
        s = self.position if position is None else float(position)
        return self.origin + s * self.direction

    def gap(self, x, position=None):
        x = np.asarray(x, dtype=np.float64).reshape(-1, self.dim)
        n = np.broadcast_to(self.n, x.shape)
        return _dot_rows(n, x - self._ref(position))

    def normal(self, x):
        return np.broadcast_to(self.n, (len(np.atleast_2d(x)), self.dim)).copy()

    def dgap_dposition(self, x):
        return np.full(len(np.atleast_2d(x)), -float(self.n @ self.direction))

    def touching_position(self, x):
        """n . (x - o) / (n . d), largest over the points (the plane comes from outside)."""
        x = np.asarray(x, dtype=np.float64).reshape(-1, self.dim)
        a = _dot_rows(np.broadcast_to(self.n, x.shape), x - self.origin)
        return float((a / float(self.n @ self.direction)).max())


class LatticePlaneWall(ContactWall):
    """The contact with one neighbour of a cubic array: the rigid plane bisecting the line of
    centres, its pose set by the cell's stretch (docs/theory.md section 11, "BCC and FCC").

    ``position`` is the cell's three half-sides L = (Lx, Ly, Lz) (a vector: the wall has the
    three degrees of freedom of the macroscopic stretch U = diag(L / L0)); the neighbour's
    centre is c = m * L (componentwise; ``multiple`` m, e.g. (1, 1, 1) for BCC, (1, 1, 0) for
    FCC, (2, 0, 0) for the neighbour along x), so it moves affinely, c = U c0. The wall is the
    plane c . x = |c|^2 / 2 (normal c / |c|, distance |c| / 2 from the particle's centre at the
    origin), the body on the side nearer the centre.

    ``mirrors``: the planes x_k = 0 are mirror planes of the array (the octant's rollers). A
    point on one meets this wall and its mirror image together, so there the wall acts through
    its trace in the mirror plane: the normal with its k component removed (renormalised) and
    the gap measured within the plane (the mirrored wall is implied elsewhere in the octant,
    since c_k x_k >= 0 there).
    """

    name = "lattice_plane"
    sections = ("3d",)
    turns = ("turns with the cell's stretch (the bisector of a line of centres that "
             "rotates), so the slip relative to it is not the solver's translation")

    def __init__(self, label, candidates, position, multiple, mirrors=True):
        self.label = label
        self.candidates = np.asarray(candidates, dtype=np.int64)
        self.multiple = np.asarray(multiple, dtype=np.float64).reshape(3)
        if not (np.all(self.multiple >= 0) and self.multiple.any()):
            raise ValueError(f"wall {label!r}: multiple must be a non-zero vector of "
                             f"non-negative components (x, y, z), got {vector(self.multiple)}")
        self.mirrors = bool(mirrors)
        self.position = position
        self.direction = self.multiple / np.linalg.norm(self.multiple)  # retreat at the start

    @property
    def position(self) -> np.ndarray:
        return self._position

    @position.setter
    def position(self, value):
        L = np.array(value, dtype=np.float64).reshape(-1)
        if L.shape != (3,) or not np.all(np.isfinite(L) & (L > 0)):
            raise ValueError(f"wall {self.label!r}: position is the cell's half-sides "
                             f"(Lx, Ly, Lz) > 0, got {plain(value)!r}")
        self._position = L

    @property
    def dim(self) -> int:
        return 3

    def centre(self, position=None) -> np.ndarray:
        """The neighbour's centre c = m * L."""
        return self.multiple * (self.position if position is None else np.asarray(position))

    def _plane(self, x, position=None, scale=False):
        """(n, d) per point: the plane's unit normal away from the centre and its distance,
        reduced to the trace in a mirror plane for points on one (``scale``: also the length
        s of the normal's part in that plane, 1 elsewhere)."""
        x = np.asarray(x, dtype=np.float64).reshape(-1, 3)
        c = self.centre(position)
        norm = float(np.sqrt(c @ c))
        n = np.broadcast_to(c / norm, x.shape).copy()
        d = np.full(len(x), 0.5 * norm)
        part = np.ones(len(x))
        if self.mirrors:
            on = (np.abs(x) <= 1e-12 * norm) & (n != 0.0)
            rows = on.any(axis=1)
            if rows.any():
                m = np.where(on[rows], 0.0, n[rows])
                s = np.linalg.norm(m, axis=1)
                # a mirror plane parallel to the wall (s = 0) never meets it: gap infinite
                safe = np.where(s > 0.0, s, 1.0)
                n[rows] = np.where((s > 0.0)[:, None], m / safe[:, None], n[rows])
                d[rows] = np.where(s > 0.0, d[rows] / safe, np.inf)
                part[rows] = safe
        n = np.where(np.abs(n) < AXIS_TOL, 0.0, n)
        return (n, d, part) if scale else (n, d)

    def gap(self, x, position=None):
        n, d = self._plane(x, position)
        return d - _dot_rows(n, np.asarray(x, dtype=np.float64).reshape(-1, 3))

    def normal(self, x):
        return -self._plane(x)[0]

    def normal_forces(self, f_int, nodes, x):
        """The wall's force on each held node: n_eff . f_int, over s on a mirror plane (there
        the node is held along the trace's normal n_eff = n_in-plane / s and the roller takes
        the wall force's normal part, so n_eff . f_int is s times the wall's force)."""
        nodes = np.asarray(nodes, dtype=np.int64)
        n, _, part = self._plane(x[nodes], scale=True)
        return _dot_rows(-n, f_int.reshape(-1, 3)[nodes]) / part

    def dgap_dposition(self, x):
        """(n, 3) dg/dL_k at fixed x (the stretch's three components), away from the mirror
        planes: g = |c| / 2 - c . x / |c| with c = m * L."""
        x = np.asarray(x, dtype=np.float64).reshape(-1, 3)
        c = self.centre()
        norm = float(np.sqrt(c @ c))
        dg_dc = c / (2.0 * norm) - x / norm + np.outer(x @ c, c) / norm**3
        return dg_dc * self.multiple

    def touching_position(self, x):
        raise NotImplementedError(f"{self.describe()}: a lattice wall is placed by the cell's "
                                  "stretch, not by the points it touches")

    def describe(self) -> str:
        L = ", ".join(f"{v:.6g}" for v in self.position)
        return (f"{self.name} wall {self.label!r} (neighbour at m = {vector(self.multiple)} x L, "
                f"L = ({L}))")


# Series of (t - t sqrt(1 - t^2) / 2 - asin(t) / 2) / t^3 in t^2 (exact coefficients; the
# closed form loses about 1e-16 / t^2 of its value to cancellation, the series' truncation is
# below 1e-3 t^12 of it: below SERIES_T both are under 1e-15).
_SEGMENT_SERIES = (1 / 6, 1 / 40, 1 / 112, 5 / 1152, 7 / 2816, 21 / 13312, 11 / 10240)
SERIES_T = 0.05


def circle_cell_gap(radius: float, extent: float, section: str) -> float | None:
    """The volume between a circle's (sphere's) tangent plane at its leading point and the
    circle itself, over 0 <= r <= extent (docs/theory.md, "The cell under a curved wall").

    With rho the radius, R the extent and s = sqrt(rho^2 - R^2): axisymmetric (per full
    revolution) 2 pi int_0^R r (rho - sqrt(rho^2 - r^2)) dr = pi R^4 (rho + 2 s) / (3 (rho +
    s)^2), a form without cancellation (pi R^4 / (4 rho) for rho >> R); plane strain (per unit
    thickness) int_0^R (rho - sqrt(rho^2 - x^2)) dx = rho^2 (t - t sqrt(1 - t^2) / 2 - asin(t)
    / 2), t = R / rho (its series below t = 0.05). None for R > rho: the circle does not span
    the cell.
    """
    rho, R = float(radius), float(extent)
    if not R <= rho:
        return None
    if section == "axisymmetric":
        s = math.sqrt((rho - R) * (rho + R))
        return math.pi * R**4 * (rho + 2.0 * s) / (3.0 * (rho + s) ** 2)
    if section != "plane_strain":
        return None
    t = R / rho
    if t < SERIES_T:
        return rho**2 * t**3 * sum(c * t ** (2 * k) for k, c in enumerate(_SEGMENT_SERIES))
    return rho**2 * (t - 0.5 * t * math.sqrt((1.0 - t) * (1.0 + t)) - 0.5 * math.asin(t))


def flat_wall(label, candidates, position, normal="z") -> PlaneWall:
    """The unit cell's flat wall x_r = position (``normal='r'``) or x_z = position, with the
    body below it: a PlaneWall with the normal -e_r or -e_z."""
    if normal not in ("r", "z"):
        raise ValueError(f"wall {label!r}: normal must be 'r' or 'z', got {normal!r}")
    return PlaneWall(label, candidates, position, (-1.0, 0.0) if normal == "r" else (0.0, -1.0))


class CircleParameters(Parameters):
    """The keys of a sphere or cylinder wall in a scene."""

    radius: float = Field(gt=0, le=1e6, description="radius of the sphere or cylinder, length")


class CircleWall(ContactWall):
    """A rigid disk of ``radius`` centred at origin + s d, the body outside it:
    g = |x - c| - radius, n = (x - c) / |x - c| (a curved wall, re-linearised per iteration)."""

    curved = True
    section: ClassVar[str]
    Parameters = CircleParameters

    def __init__(self, label, candidates, position, radius, origin=(0.0, 0.0),
                 direction=(0.0, 1.0)):
        super().__init__(label, candidates, position, direction)
        self.radius = float(radius)
        if not (np.isfinite(self.radius) and self.radius > 0):
            raise ValueError(f"wall {label!r}: radius must be a positive length, got {radius!r}")
        self.origin = np.asarray(origin, dtype=np.float64).reshape(2)

    @classmethod
    def facing(cls, label, candidates, position, normal, radius, **params):
        """The disk's nearest point at ``position`` along -normal: centre (position + radius)
        (-normal), moving along -normal."""
        back = -_unit(normal, "normal", label)
        return cls(label, candidates, position, radius=radius, origin=back * float(radius),
                   direction=back, **params)

    def centre(self, position=None) -> np.ndarray:
        s = self.position if position is None else float(position)
        return self.origin + s * self.direction

    def _offset(self, x, position=None):
        return np.asarray(x, dtype=np.float64).reshape(-1, 2) - self.centre(position)

    def gap(self, x, position=None):
        return np.linalg.norm(self._offset(x, position), axis=1) - self.radius

    def normal(self, x):
        d = self._offset(x)
        n = d / np.linalg.norm(d, axis=1)[:, None]
        return np.where(np.abs(n) < AXIS_TOL, 0.0, n)

    def dgap_dposition(self, x):
        return -self.normal(x) @ self.direction

    def outline(self, extent, n=65):
        """The arc of the circle about its leading point (the centre - radius d), at most a
        half circle, through the angles within extent / radius of it; points at r < 0 dropped."""
        half = min(np.pi / 2, float(extent) / self.radius)
        phi = np.linspace(-half, half, n)
        lead = -self.direction
        c, s = np.cos(phi), np.sin(phi)
        points = self.centre() + self.radius * np.stack(
            [c * lead[0] - s * lead[1], s * lead[0] + c * lead[1]], axis=1)
        return points[points[:, 0] >= -1e-12 * self.radius]

    @property
    def curvature_radius(self) -> float:
        return self.radius

    def cell_gap(self, extent, section):
        """The cap between the tangent plane at the leading point and the circle out to
        ``extent`` (<= radius; None beyond: the circle turns back and leaves the cell open):
        see :func:`circle_cell_gap`."""
        return circle_cell_gap(self.radius, float(extent), section)

    def touching_position(self, x):
        """The position s at which the disk, coming from the side it retreats to (large s),
        first reaches one of the points: |x - o - s d| = radius, i.e.
        s = b + sqrt(b^2 - |q|^2 + radius^2) with q = x - o, b = q . d (the larger root; the
        smaller one puts the disk past the point), largest over the points."""
        q = np.asarray(x, dtype=np.float64).reshape(-1, 2) - self.origin
        b = q @ self.direction
        disc = b**2 - (np.einsum("ij,ij->i", q, q) - self.radius**2)
        ok = disc >= 0
        if not ok.any():
            raise ValueError(f"{self.describe()}: no candidate node lies in its path")
        return float((b[ok] + np.sqrt(disc[ok])).max())

    def check_section(self, section: str, axis_r: float = 0.0) -> None:
        """A sphere lives in axisymmetry, centred on the axis and moving along it; a cylinder
        in plane strain."""
        super().check_section(section)
        if section == "axisymmetric" and (abs(self.origin[0] - axis_r) > 0
                                          or abs(self.direction[0]) > 0):
            raise ValueError(f"wall {self.label!r}: an axisymmetric sphere must be centred on "
                             f"the axis r = 0 and move along it (origin {tuple(self.origin)}, "
                             f"direction {tuple(self.direction)})")


class SphereWall(CircleWall):
    """A rigid sphere (a punch or indenter) in axisymmetry, centred on the axis."""

    name = "sphere"
    section = "axisymmetric"
    sections = (section,)


class CylinderWall(CircleWall):
    """A rigid cylinder (a line-contact punch) in plane strain, per unit thickness."""

    name = "cylinder"
    section = "plane_strain"
    sections = (section,)


WALLS = Registry("powdercompact.walls", ContactWall)
for _cls in (PlaneWall, SphereWall, CylinderWall):
    WALLS.register(_cls)

"""The quarter annulus a <= r <= b, 0 <= angle <= 90 degrees, mapped in polar coordinates.

Serves the thick-walled cylinder in plane strain (Lame's solution) and, read as (r, z), the
axisymmetric section of a hollow sphere.
"""

from __future__ import annotations

import numpy as np

from powdercompact.mesh.base import Mesh
from powdercompact.mesh.rectangle import (
    beta_for_ratio,
    chain_edges,
    grid_mesh,
    grid_params,
    stretch,
)


def polar(radius, phi) -> np.ndarray:
    """Points radius (cos phi, sin phi), 0 <= phi <= pi/2, exact on both axes.

    Above 45 degrees the complementary angle is used, so phi = pi/2 gives x = 0 exactly.
    """
    radius, phi = np.broadcast_arrays(np.asarray(radius, float), np.asarray(phi, float))
    low = phi <= np.pi / 4
    psi = np.where(low, phi, np.pi / 2 - phi)
    c, s = np.cos(psi), np.sin(psi)
    return radius[..., None] * np.stack([np.where(low, c, s), np.where(low, s, c)], axis=-1)


class QuarterAnnulus(Mesh):
    """Quarter annulus with n_radial by n_theta cells, nodes on exact circles.

    ``radial_ratio``: radial size of the outermost cell ring over the innermost (geometric);
    values below 1 refine towards the outer radius. Midside and centre nodes are placed by the
    same polar map, so every node of a circular edge lies on its circle. Node sets "inner",
    "outer", "axis" (x = 0), "symmetry" (y = 0); edge sets of the same names run
    counter-clockwise around the region: "symmetry" a -> b, "outer" 0 -> 90 degrees, "axis"
    b -> a, "inner" 90 -> 0 degrees (outward normal = (t_y, -t_x) on every edge).
    """

    def __init__(self, a=1.0, b=2.0, n_radial=4, n_theta=8, element="Q4", radial_ratio=1.0):
        if not 0.0 < a < b:
            raise ValueError(f"need 0 < a < b, got a={a}, b={b}")
        self.a, self.b = float(a), float(b)
        self.n_radial, self.n_theta = int(n_radial), int(n_theta)
        self.radial_ratio = float(radial_ratio)
        super().__init__(element)

    def _build(self):
        beta = beta_for_ratio(self.radial_ratio, self.n_radial)
        r = self.a + (self.b - self.a) * stretch(grid_params(self.n_radial, self.element), beta)
        r[-1] = self.b  # exact outer radius whatever the rounding of the map
        phi = 0.5 * np.pi * grid_params(self.n_theta, self.element)
        nodes, cells, ids = grid_mesh(polar(r[:, None], phi[None, :]), self.element)
        seqs = {"symmetry": ids[:, 0], "outer": ids[-1, :], "axis": ids[::-1, -1],
                "inner": ids[0, ::-1]}
        edge_sets = {k: chain_edges(v, self.element) for k, v in seqs.items()}
        return nodes, cells, dict(seqs), edge_sets

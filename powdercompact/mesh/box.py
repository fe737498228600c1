"""The Box: a structured hexahedral mesh of a rectangular block, optionally distorted."""

from __future__ import annotations

import numpy as np

from powdercompact.elements import get_family
from powdercompact.mesh.solid import SolidMesh, hex_grid_mesh

_SIDES = ("x0", "x1", "y0", "y1", "z0", "z1")


def mid_nodes_from_corners(X: np.ndarray) -> None:
    """Place the odd-index nodes of a (2n+1)^3 grid at the trilinear midpoints of its even-index
    corner grid (in place): edge midpoints, face and cell centres of straight-sided cells."""
    X[1::2, ::2, ::2] = 0.5 * (X[:-1:2, ::2, ::2] + X[2::2, ::2, ::2])
    X[:, 1::2, ::2] = 0.5 * (X[:, :-1:2, ::2] + X[:, 2::2, ::2])
    X[:, :, 1::2] = 0.5 * (X[:, :, :-1:2] + X[:, :, 2::2])


class Box(SolidMesh):
    """[x0, x0 + lx] x [y0, y0 + ly] x [z0, z0 + lz] with nx by ny by nz cells.

    ``distortion``: interior corner nodes move by up to that fraction of the spacing in each
    direction (uniform random, ``seed``); boundary nodes stay, so the faces stay flat; H27
    midside, face and centre nodes sit at the trilinear midpoints of the moved corners. Node and
    face sets "x0", "x1", "y0", "y1", "z0", "z1" (the six sides).
    """

    def __init__(self, lengths=(1.0, 1.0, 1.0), divisions=(2, 2, 2), element="H8",
                 origin=(0.0, 0.0, 0.0), distortion=0.0, seed=0):
        self.lengths = tuple(float(v) for v in lengths)
        self.divisions = tuple(int(n) for n in divisions)
        self.origin = tuple(float(v) for v in origin)
        if min(self.lengths) <= 0 or min(self.divisions) < 1 or not 0 <= distortion < 0.5:
            raise ValueError(f"need lengths > 0, divisions >= 1, 0 <= distortion < 0.5; got "
                             f"{lengths}, {divisions}, {distortion}")
        self.distortion, self.seed = float(distortion), seed
        super().__init__(element)

    def _build(self):
        s = get_family(self.element).degree
        axes = [o + length * np.linspace(0.0, 1.0, s * n + 1)
                for o, length, n in zip(self.origin, self.lengths, self.divisions, strict=True)]
        X = np.stack(np.meshgrid(*axes, indexing="ij"), axis=-1)
        if self.distortion:
            C = X[::s, ::s, ::s]
            h = np.array(self.lengths) / np.array(self.divisions)
            rng = np.random.default_rng(self.seed)
            inner = C[1:-1, 1:-1, 1:-1]
            inner += self.distortion * h * rng.uniform(-1.0, 1.0, inner.shape)
            if s == 2:
                mid_nodes_from_corners(X)
        nodes, cells, ids = hex_grid_mesh(X, self.element)
        sides = [ids[0], ids[-1], ids[:, 0], ids[:, -1], ids[:, :, 0], ids[:, :, -1]]
        return nodes, cells, {k: v.ravel() for k, v in zip(_SIDES, sides, strict=True)}, None

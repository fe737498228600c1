"""Prescribed displacement components, in nodal frames where a condition is not along an axis.

A node's frame R (d x d orthogonal, d = 2 in the sections, 3 in "3d") gives its local
components v = R u_node; a constraint fixes one local component (dof d node + k). Nodes
without a frame keep the global axes, so the symmetry conditions and the unit cell's flat
walls constrain global dofs exactly as they did before frames existed; a tilted plane or a
curved wall holds its node's normal component in a frame whose first axis is the wall normal
(docs/theory.md section 8, "Rotated nodal frames").
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np
import scipy.sparse as sp


@dataclass
class Constraints:
    """Constrained components ``dofs`` (d node + local k) and their targets ``values``.

    frames: node -> R (d, d), v_node = R u_node (absent: the global axes);
    relinearise: for a nonlinear condition (a curved wall), u -> (frames, corrections): the
    frames at u and how far each constrained component must still move (zero once met);
    slip: (rows, cols, coefficients) of the slipping nodes of walls with friction, free
    components whose equation is their residual row plus coefficient x another row, in the
    nodal frames (solver.friction; None: every equation is its own row, the symmetric case);
    tangential: the solver.friction.Tangential of each wall with friction (its held nodes).
    """

    dofs: np.ndarray
    values: np.ndarray
    frames: dict = field(default_factory=dict)
    relinearise: Callable | None = None
    slip: tuple | None = None
    tangential: list = field(default_factory=list)

    def combine(self, v, u=None):
        """The slip equations applied to a residual v or a matrix (rows) in the nodal frames:
        v[rows] + coefficient x v[cols]; v itself without slipping nodes. In 3D ``slip`` is the
        equations' own object (solver.friction_3d.SlipEquations), whose residual also reads
        the displacements u (global axes)."""
        if self.slip is None:
            return v
        if hasattr(self.slip, "combine"):
            return self.slip.combine(v, None if u is None else self._local(u))
        rows, cols, coef = self.slip
        n = v.shape[0]
        P = sp.identity(n, format="csr") + sp.csr_matrix((coef, (rows, cols)), shape=(n, n))
        return (P @ v).tocsr() if sp.issparse(v) else P @ v

    def linearise(self, u, r, K) -> None:
        """Linearise slip equations that have their own object (3D) at the displacements u
        (global axes), the residual r and the tangent K (nodal frames); the sections' rows are
        linear, nothing to do."""
        if self.slip is not None and hasattr(self.slip, "linearise"):
            self.slip.linearise(self._local(u), r, K)

    def _local(self, u):
        rot = self.rotation(len(u))
        return u if rot is None else rot @ u

    def rotation(self, n_dofs: int):
        """The sparse R of every node (v = R u), or None when no node is rotated."""
        return self.rotation_of(n_dofs, self.frames)

    @staticmethod
    def rotation_of(n_dofs: int, frames: dict):
        if not frames:
            return None
        nodes = np.fromiter(frames, dtype=np.int64, count=len(frames))
        R = np.stack([frames[k] for k in nodes.tolist()])  # (m, d, d)
        d = R.shape[1]
        rows = (d * nodes[:, None, None] + np.arange(d)[None, :, None]).repeat(d, axis=2)
        cols = (d * nodes[:, None, None] + np.arange(d)[None, None, :]).repeat(d, axis=1)
        keep = np.ones(n_dofs, dtype=bool)
        for k in range(d):
            keep[d * nodes + k] = False
        eye = np.nonzero(keep)[0]
        data = np.concatenate([R.ravel(), np.ones(len(eye))])
        r = np.concatenate([rows.ravel(), eye])
        c = np.concatenate([cols.ravel(), eye])
        return sp.csr_matrix((data, (r, c)), shape=(n_dofs, n_dofs))


def normal_frame(n: np.ndarray) -> np.ndarray:
    """The frame whose first axis is the unit normal n: in 2D the second is its tangent
    (-n_z, n_r); in 3D the rows (n, t1, n x t1), t1 the unit part of the axis least aligned
    with n normal to n (a right-handed orthonormal frame, det = +1)."""
    if len(n) == 2:
        return np.array([[n[0], n[1]], [-n[1], n[0]]])
    n = np.asarray(n, dtype=np.float64)
    e = np.zeros(3)
    e[int(np.argmin(np.abs(n)))] = 1.0
    t1 = e - (e @ n) * n
    t1 /= np.linalg.norm(t1)
    return np.stack([n, t1, np.cross(n, t1)])

"""Prescribed displacement components, in nodal frames where a condition is not along an axis.

A node's frame R (2 x 2, orthogonal) gives its local components v = R u_node; a constraint
fixes one local component (dof 2 node + k). Nodes without a frame keep the global axes, so the
symmetry conditions and the unit cell's flat walls constrain global dofs exactly as they did
before frames existed; a tilted plane or a curved wall holds its node's normal component in a
frame whose first axis is the wall normal (docs/theory.md section 8, "Rotated nodal frames").
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np
import scipy.sparse as sp


@dataclass
class Constraints:
    """Constrained components ``dofs`` (2 node + local k) and their targets ``values``.

    frames: node -> R (2, 2), v_node = R u_node (absent: the global axes);
    relinearise: for a nonlinear condition (a curved wall), u -> (frames, corrections): the
    frames at u and how far each constrained component must still move (zero once met).
    """

    dofs: np.ndarray
    values: np.ndarray
    frames: dict = field(default_factory=dict)
    relinearise: Callable | None = None

    def rotation(self, n_dofs: int):
        """The sparse R of every node (v = R u), or None when no node is rotated."""
        return self.rotation_of(n_dofs, self.frames)

    @staticmethod
    def rotation_of(n_dofs: int, frames: dict):
        if not frames:
            return None
        nodes = np.fromiter(frames, dtype=np.int64, count=len(frames))
        R = np.stack([frames[k] for k in nodes.tolist()])  # (m, 2, 2)
        rows = (2 * nodes[:, None, None] + np.arange(2)[None, :, None]).repeat(2, axis=2)
        cols = (2 * nodes[:, None, None] + np.arange(2)[None, None, :]).repeat(2, axis=1)
        keep = np.ones(n_dofs, dtype=bool)
        keep[2 * nodes], keep[2 * nodes + 1] = False, False
        eye = np.nonzero(keep)[0]
        data = np.concatenate([R.ravel(), np.ones(len(eye))])
        r = np.concatenate([rows.ravel(), eye])
        c = np.concatenate([cols.ravel(), eye])
        return sp.csr_matrix((data, (r, c)), shape=(n_dofs, n_dofs))


def normal_frame(n: np.ndarray) -> np.ndarray:
    """The frame whose first axis is the unit normal n and second its tangent (-n_z, n_r)."""
    return np.array([[n[0], n[1]], [-n[1], n[0]]])

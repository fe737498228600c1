"""Friction on the plane walls of the 3D cell: the tangential reaction and the slip as 2-vectors.

In 3D a held node's tangential reaction t_T and its slip increment w_T lie in the wall's plane,
two components each, in the frame of the node's constraints (solver.friction for the sections,
where they have one; docs/theory.md section 8, "Friction at the walls"). Coulomb's law is
|t_T| <= mu t_N: a node sticks inside the disc and slips on its rim with the force against the
slip. Which, is decided at every Newton correction as in the sections, by the complementarity
function of Hueber, Stadler and Wohlmuth (2008, SIAM J. Sci. Comput. 30, 572, eq. 2.6, written
there for 3D) in its limit c -> 0+ with the vector norm: stick inside the disc, slip outside,
and on its rim slip while the node moves against its force (t_T . w_T < 0).

A slipping node's direction is not constant: its two equations are HSW's slip condition
divided by |xi|,

    G = t_T - mu t_N xi / |xi| = 0,   xi = t_T - c w_T,

with c > 0 the node's tangential stiffness (every c > 0 has the same solutions: t_T = mu t_N
xi / |xi| makes xi, hence w_T, parallel to t_T, the slip against the force). Its consistent
linearisation (HSW 2008, section 3, on the slip set; the return map's projector of Wriggers
2006, Computational Contact Mechanics, 2nd ed., chapter 10) is

    dG = (I - beta P) dt_T - mu xi^ dt_N + c beta P dw_T,   P = I - xi^ xi^T,  beta = mu t_N / |xi|,

the rows of the tangential components times K plus a kinematic block on the node's own
tangential components: Newton on a fixed set of states is Newton's method, and at w_T = 0 (a
node that starts to slip) the direction is the force's, with no singularity. G is HSW's
function divided by max(mu t_N, |xi|): where an iterate moves a slipping node with its force
so far that |xi| < mu t_N, G is its other branch t_T - xi = c w_T, the node held, so that xi
never comes near 0, where the direction has none (there Newton on a fixed set wandered for 25
iterations: a level-1 octant in closed die took 1096 factorisations, against 428 with the
branch and 426 frictionless); the state is decided again on the converged state. A node whose
other tangential component is held by another condition (a symmetry plane) slips along the one
it has: P = 0 there and G is the sections' t_T - mu q t_N, q = sign(xi).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.sparse as sp

from powdercompact.solver.friction import EDGE, STICK, candidate_index

SLIP = 1  # the state of a slipping node in 3D (its direction is the iterate's, not a state)
# the two tangential axes of a node held along axis k (0, 1, 2)
_OTHERS = np.array([[1, 2], [0, 2], [0, 1]])


@dataclass
class Tangential:
    """The tangential components of one wall's held nodes in 3D: local dofs ``tdof`` (n, 2)
    along the global unit vectors ``t`` (n, 2, 3) (the frame's other two axes), the normal
    local dof ``ndof`` and its share ``cn`` (+-1) of the wall normal; ``own`` (n, 2): the
    component is not held by another condition (a symmetry plane, another wall's normal)."""

    wall: object
    nodes: np.ndarray
    tdof: np.ndarray
    t: np.ndarray
    ndof: np.ndarray
    cn: np.ndarray
    own: np.ndarray | None = None

    def owned(self) -> Tangential:
        """The nodes with a tangential component that is the friction's."""
        own = self.own if self.own is not None else np.ones(self.tdof.shape, dtype=bool)
        keep = own.any(axis=1)
        return Tangential(self.wall, self.nodes[keep], self.tdof[keep], self.t[keep],
                          self.ndof[keep], self.cn[keep], own[keep])

    @property
    def mask(self) -> np.ndarray:
        """(n, 2) float: 1 for the friction's components, 0 for the others."""
        own = self.own if self.own is not None else np.ones(self.tdof.shape, dtype=bool)
        return own.astype(np.float64)


def tangential(hold, frames, dim=3) -> Tangential:
    """The tangential components of a hold (solver.active_set._Hold) in 3D: the two axes of the
    node's frame other than the held one (its rows, or the global axes e_j)."""
    nodes = hold.nodes
    k = hold.dofs - 3 * nodes
    others = _OTHERS[k]
    t = np.zeros((len(nodes), 2, 3))
    cn = np.ones(len(nodes))
    n = hold.wall.normal(np.zeros((len(nodes), 3)))  # a plane: the same normal everywhere
    for row, i in enumerate(nodes.tolist()):
        if i in frames:
            t[row] = frames[i][others[row]]
            cn[row] = float(frames[i][k[row]] @ n[row])
        else:
            t[row, 0, others[row, 0]] = t[row, 1, others[row, 1]] = 1.0
            cn[row] = float(n[row, k[row]])
    return Tangential(hold.wall, nodes, 3 * nodes[:, None] + others, t, hold.dofs, np.sign(cn))


def _anchored(tan, start):
    """((n, 3) stick-point displacements, (n,) how far the wall moved since)."""
    w = tan.wall
    u_a, s_a = start.anchors(w, tan.nodes, 3)
    return u_a, float(np.asarray(w.position)) - s_a


def slip_increment(tan, X, u, start, dim=3) -> np.ndarray:
    """(n, 2) w_T = t_k . ((x - s d) - (x0 - s0 d)) for both tangential axes: each node's motion
    relative to its wall since its stick point (zero for a node that sticks)."""
    u_a, moved = _anchored(tan, start)
    rel = u.reshape(-1, 3)[tan.nodes] - u_a - moved[:, None] * np.asarray(tan.wall.direction)
    return np.einsum("nkd,nd->nk", tan.t, rel)


def stick_values(tan, start, dim=3) -> np.ndarray:
    """(n, 2) the targets of the stuck tangential components, t_k . u0 + (s - s0) t_k . d: the
    node moves with its wall from its stick point."""
    u_a, moved = _anchored(tan, start)
    return (np.einsum("nkd,nd->nk", tan.t, u_a)
            + moved[:, None] * (tan.t @ np.asarray(tan.wall.direction)))


def _reactions(tan, f) -> tuple[np.ndarray, np.ndarray]:
    """((n, 2) t_T of the friction's components, (n,) t_N) from the nodal forces f (global)."""
    fn = f.reshape(-1, 3)[tan.nodes]
    t_T = np.einsum("nkd,nd->nk", tan.t, fn) * tan.mask
    n = tan.wall.normal(np.zeros((len(tan.nodes), 3)))
    return t_T, np.einsum("ij,ij->i", n, fn)


def decide(tan, X, u_lin, r_lin, start, dim=3) -> np.ndarray:
    """The stick/slip state (STICK, SLIP) of each node of ``tan`` at the linearised iterate:
    HSW 2008 with c -> 0+ and the vector norm. Off the disc's rim by more than EDGE (relative)
    a node sticks inside and slips outside; on the rim it slips while it moves against its
    force (t_T . w_T < 0) and sticks otherwise (solver.friction.decide, in the plane)."""
    law = tan.wall.friction
    if law.sticking:
        return np.zeros(len(tan.nodes), dtype=np.int8)
    if law.mu == 0.0:
        return np.full(len(tan.nodes), SLIP, dtype=np.int8)  # every node slips, with no force
    t_T, t_N = _reactions(tan, r_lin)
    size = np.sqrt(np.einsum("nk,nk->n", t_T, t_T))
    cone = law.mu * np.maximum(t_N, 0.0)
    excess = size - cone
    f = r_lin.reshape(-1, 3)[tan.nodes]
    floor = 1e-12 * max(float(np.abs(f).max(initial=0.0)), 1e-300)
    edge = np.abs(excess) <= EDGE * (cone + size) + floor
    w_T = slip_increment(tan, X, u_lin, start) * tan.mask
    slip = np.where(edge, np.einsum("nk,nk->n", t_T, w_T) < 0.0, excess > 0.0)
    return np.where(slip, SLIP, STICK).astype(np.int8)


def decided(tangents, X, u_lin, r_lin, start, states, dim=3) -> tuple[dict, bool]:
    """(states, changed): ``states`` with the held nodes of every wall with friction set by
    :func:`decide` at the linearised iterate, and whether any of them changed."""
    out = {k: v.copy() for k, v in states.items()}
    changed = False
    for tan in tangents:
        at = candidate_index(tan.wall, tan.nodes)
        new = decide(tan, X, u_lin, r_lin, start)
        changed |= not np.array_equal(out[tan.wall.label][at], new)
        out[tan.wall.label][at] = new
    return out, changed


def slip_rows(tan, states):
    """What the slip equations of ``tan`` are built from (:func:`slip_equations`): the wall's
    tangential components and which of its nodes slip."""
    return tan, states != STICK


def slip_equations(slips, held, start) -> SlipEquations | None:
    """The slip equations of the slipping nodes of every wall (``slips``: :func:`slip_rows`),
    their components held by no other condition (``held``: every constrained local dof);
    None when no component slips."""
    parts = []
    for tan, on in slips:
        if not on.any():
            continue
        b = tan.tdof[on]
        free = ~np.isin(b, held)
        keep = free.any(axis=1)
        if not keep.any():
            continue
        sub = Tangential(tan.wall, tan.nodes[on][keep], b[keep], tan.t[on][keep],
                         tan.ndof[on][keep], tan.cn[on][keep], free[keep])
        parts.append((sub, stick_values(sub, start), tan.wall.friction.mu))
    if not parts:
        return None
    return SlipEquations(
        np.concatenate([p[0].ndof for p in parts]), np.concatenate([p[0].tdof for p in parts]),
        np.concatenate([p[0].mask for p in parts]), np.concatenate([p[0].cn for p in parts]),
        np.concatenate([np.full(len(p[0].nodes), p[2]) for p in parts]),
        np.concatenate([p[1] for p in parts]))


class SlipEquations:
    """The slip equations of the slipping nodes in the nodal frames (Constraints.slip in 3D):
    the tangential rows of the residual replaced by G = t_T - mu t_N xi / |xi| (c w_T inside
    the disc |xi| < mu t_N; module docstring), the tangent by its linearisation at the last
    :meth:`linearise`.

    a: (k,) the normal local dof of each node; b: (k, 2) its tangential ones, ``mask`` (k, 2)
    1 where the component slips (0: held by another condition); cn: the normal's share (+-1);
    mu: (k,) the coefficients; w0: (k, 2) the stick-point values of the tangential components
    (w_T = v_b - w0). c, the nodes' tangential stiffness (the mean diagonal of K over their
    slipping components), is taken at the first linearisation and kept, so that the residual
    the line search compares is one function."""

    def __init__(self, a, b, mask, cn, mu, w0):
        self.a, self.b, self.mask, self.cn, self.mu, self.w0 = a, b, mask, cn, mu, w0
        self.c = None
        self._P = self._B = None

    def _direction(self, v, r):
        """(t_T, t_N, xi, xi^, |xi|, rim) at local displacements v and residual r (xi^ = 0 where
        xi = 0); rim: |xi| >= mu t_N with xi != 0, the slip branch of HSW's function."""
        b = np.where(self.mask > 0, self.b, self.a[:, None])  # a held component reads nothing
        t_T = r[b] * self.mask
        w = (v[b] - self.w0) * self.mask
        xi = t_T - self.c[:, None] * w
        size = np.sqrt(np.einsum("nk,nk->n", xi, xi))
        safe = np.where(size > 0.0, size, 1.0)
        t_N = self.cn * r[self.a]
        rim = (size > 0.0) & (size >= self.mu * t_N)
        return t_T, t_N, xi, xi / safe[:, None], size, rim

    def residual(self, r, v):
        """The residual r (local) with the slipping components' rows replaced by G: HSW's
        function over max(mu t_N, |xi|), t_T - mu t_N xi / |xi| on the slip branch and t_T -
        xi = c w_T (the node held) inside it, where an iterate moves a slipping node with its
        force (the branches meet at |xi| = mu t_N; the node's state is decided again on the
        converged state)."""
        t_T, t_N, xi, unit, size, rim = self._direction(v, r)
        G = np.where(rim[:, None], t_T - (self.mu * t_N)[:, None] * unit, t_T - xi)
        G = np.where((size == 0.0)[:, None], t_T, G)
        out = np.array(r, dtype=np.float64)
        on = self.mask > 0
        out[self.b[on]] = G[on]
        return out

    def linearise(self, v, r, K) -> None:
        """The tangent's row operation and kinematic block at local displacements v, residual r
        and tangent K (all in the nodal frames)."""
        on = self.mask > 0
        if self.c is None:
            d = np.abs(K.diagonal())[np.where(on, self.b, 0)] * self.mask
            c = d.sum(axis=1) / self.mask.sum(axis=1)
            self.c = np.where(c > 0.0, c, 1.0)
        _, t_N, _, unit, size, rim = self._direction(v, r)
        eye = self.mask[:, :, None] * np.eye(2)[None]
        # the slip branch: beta = mu t_N / |xi| on P = I - xi^ xi^T; inside it G = c w_T:
        # beta = 1 on I (no force rows, c on the slip); xi = 0 with t_N <= 0: G = t_T
        beta = np.where(rim, self.mu * t_N / np.where(size > 0.0, size, 1.0),
                        np.where(size > 0.0, 1.0, 0.0))
        proj = np.where(rim[:, None, None], eye - unit[:, :, None] * unit[:, None, :], eye)
        unit = np.where(rim[:, None], unit, 0.0)
        pair = on[:, :, None] & on[:, None, :]
        rows = np.broadcast_to(self.b[:, :, None], pair.shape)[pair]
        cols = np.broadcast_to(self.b[:, None, :], pair.shape)[pair]
        n = K.shape[0]
        # P = I + E: E = -beta proj on the tangential columns and -mu cn xi^ on the normal one
        e_rows = np.concatenate([rows, self.b[on]])
        e_cols = np.concatenate([cols, np.broadcast_to(self.a[:, None], on.shape)[on]])
        e_vals = np.concatenate([(-beta[:, None, None] * proj)[pair],
                                 (-(self.mu * self.cn)[:, None] * unit)[on]])
        self._P = sp.identity(n, format="csr") + sp.csr_matrix((e_vals, (e_rows, e_cols)),
                                                               shape=(n, n))
        self._B = sp.csr_matrix((((self.c * beta)[:, None, None] * proj)[pair], (rows, cols)),
                                shape=(n, n))

    def combine(self, x, v=None):
        """A matrix (local K): P K + B at the last linearisation; a vector (local residual, with
        the local displacements v): :meth:`residual`."""
        if sp.issparse(x):
            return (self._P @ x + self._B).tocsr()
        return self.residual(x, v)


def wall_measures(tan, X, u, f_int, start, dim=3) -> dict:
    """At a converged state: the slip increment w_T (n, 2), the tangential reaction t_T (n, 2)
    (the friction's components) and the normal one t_N (n,) of each node of ``tan``."""
    t_T, t_N = _reactions(tan, f_int)
    return {"w_T": slip_increment(tan, X, u, start) * tan.mask, "t_T": t_T, "t_N": t_N}

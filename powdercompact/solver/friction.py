"""Friction at the walls: the tangential hold of a sticking node, the slip force of a slipping one.

A held node of a wall with friction is, per increment, either sticking (its tangential
displacement relative to the wall held where it was at the start of the increment, eliminated
like the normal one) or slipping: its tangential component is free and its equation is the
Coulomb slip condition t_T = mu t_N q, q = +-1 (docs/theory.md section 8, "Friction at the
walls"). Which, is decided at every Newton correction at the linearised iterate, with the slip
increment w_T and the tangential reaction t_T, by the complementarity function of Hueber,
Stadler and Wohlmuth (2008, SIAM J. Sci. Comput. 30, 572, eq. 2.6),

    xi = t_T - c w_T:   stick where |xi| <= mu t_N, else slip with q = sign(xi),

in its limit c -> 0+ (every c > 0 has the same solutions): stick inside the cone |t_T| < mu t_N,
slip with q = sign(t_T) outside it, and on its edge slip while the node moves against its force
(t_T w_T < 0). A finite c (the nodal stiffness) made the whole face of an elastic disk flip
between slipping outwards and inwards from one correction to the next (a slip set solved with a
force too large for it moves the nodes backwards, where c w_T outweighs mu t_N); the limit keeps
the direction of a slipping node from its force and lets only its motion end the slip. The slip
equation, a row of the residual combined with its node's normal row (t_T - mu q t_N = 0), makes
the tangent unsymmetric; the linear solver is told so (solver.linear). In the sections the
tangent has one component, so q is constant on a slip set and Newton on a fixed set is exact
(the semi-smooth Newton of HSW 2008, section 3, in primal form). A sticking wall holds every
node it touches; mu = 0 lets every node slip, with slip rows of coefficient 0.

A curved wall (a sphere, a cylinder, a plugin's) acts the same way along its tangent at each
held node, the second axis of the node's frame rotated to the wall normal there: the stick
point is the point of the rigid wall where the node touched, which moves with the wall's
translation, and w_T is the node's motion relative to the wall projected on the tangent at the
iterate (backward Euler). Its stick condition is nonlinear like its normal one and is
re-linearised with it at every Newton iteration (:func:`stick_corrections`).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

STICK = 0  # the state of a held node: 0 stick, +1 / -1 slip with t_T = mu t_N (+-1)
# |t_T| within this (relative) of mu t_N is on the cone's edge: above Newton's tolerance, so
# that a converged slipping node (its slip equation met to tol = 1e-8) is seen on the edge
EDGE = 1e-6


@dataclass
class Tangential:
    """The tangential components of one wall's held nodes, in the frames of the constraints:
    local dof ``tdof`` along the global unit vector ``t`` (the frame's other axis), the node's
    normal local dof ``ndof`` and its share ``cn`` (+-1) of the wall normal (t_N = cn v_ndof);
    ``own``: the tangential component is not held by another condition (a symmetry plane or
    another wall's normal hold: the axis node of the top wall, a corner node), so that it is
    the friction's (the others are left out of the states and measures); ``n`` the wall's unit
    normal (n, dim) at each node (None: the fixed normal of a plane)."""

    wall: object
    nodes: np.ndarray
    tdof: np.ndarray
    t: np.ndarray
    ndof: np.ndarray
    cn: np.ndarray
    own: np.ndarray | None = None
    n: np.ndarray | None = None

    def owned(self) -> Tangential:
        """The nodes whose tangential component is the friction's."""
        keep = self.own if self.own is not None else np.ones(len(self.nodes), dtype=bool)
        return Tangential(self.wall, self.nodes[keep], self.tdof[keep], self.t[keep],
                          self.ndof[keep], self.cn[keep], np.ones(int(keep.sum()), dtype=bool),
                          None if self.n is None else self.n[keep])

    def normals(self, dim) -> np.ndarray:
        """(n, dim) the wall's unit normal at each node (a plane's is the same everywhere)."""
        if self.n is not None:
            return self.n
        return self.wall.normal(np.zeros((len(self.nodes), dim)))


@dataclass
class FrictionStart:
    """What a friction increment starts from: the committed displacements ``u0`` and wall
    positions ``positions0`` (the stick points: a node sticks where it was relative to its
    wall), and ``states`` {label: (n_candidates,) int8} the stick/slip state each candidate
    had at the last committed increment (the first guess of the set; absent for walls
    without friction)."""

    u0: np.ndarray
    positions0: dict
    states: dict = field(default_factory=dict)
    # (label, node) -> (its displacement, the wall's position) where a node that entered
    # contact within the increment touched: its stick point instead of the committed one
    entered: dict = field(default_factory=dict)

    def anchors(self, wall, nodes, dim) -> tuple[np.ndarray, np.ndarray]:
        """((n, dim) displacements, (n,) wall positions) of the stick points of ``nodes``."""
        u = np.array(self.u0.reshape(-1, dim)[nodes])
        s = np.full(len(nodes), float(np.asarray(self.positions0[wall.label])))
        for k, i in enumerate(np.asarray(nodes).tolist()):
            if (wall.label, i) in self.entered:
                u[k], s[k] = self.entered[wall.label, i]
        return u, s

    def enter(self, walls, before, after, u, dim) -> None:
        """Record where the nodes of ``after`` not in ``before`` (per wall with friction)
        entered: at the displacements u, the walls where they are."""
        nodes = u.reshape(-1, dim)
        for w in walls:
            if w.friction.active:
                for i in np.setdiff1d(after[w.label], before[w.label]).tolist():
                    self.entered[w.label, i] = (nodes[i].copy(), float(np.asarray(w.position)))

    def initial(self, walls) -> dict:
        """{label: (n_candidates,) int8} the states to start from, a copy (all stick where the
        state has none: the first increment)."""
        return {w.label: (np.array(self.states[w.label], dtype=np.int8)
                          if w.label in self.states else
                          np.zeros(len(w.candidates), dtype=np.int8))
                for w in walls if w.friction.active}


def candidate_index(wall, nodes) -> np.ndarray:
    """Where ``nodes`` are in ``wall.candidates`` (every node a candidate of the wall)."""
    where = {int(i): k for k, i in enumerate(np.asarray(wall.candidates).tolist())}
    return np.array([where[int(i)] for i in np.asarray(nodes).tolist()], dtype=np.int64)


def tangential(hold, frames, dim, x=None) -> Tangential:
    """The tangential components of a hold (solver.active_set._Hold) in the sections: the
    frame's axis other than the held one (its global vector: the frame's row, or e_j). x: the
    positions (n, dim) of the hold's nodes where a curved wall was linearised (None: a plane,
    the same normal everywhere)."""
    nodes = hold.nodes
    k = hold.dofs - dim * nodes
    j = 1 - k
    t = np.zeros((len(nodes), dim))
    cn = np.ones(len(nodes))
    n = hold.wall.normal(np.zeros((len(nodes), dim)) if x is None else x)
    for row, i in enumerate(nodes.tolist()):
        if i in frames:
            t[row] = frames[i][j[row]]
            cn[row] = float(frames[i][k[row]] @ n[row])
        else:
            t[row, j[row]] = 1.0
            cn[row] = float(n[row, k[row]])
    return Tangential(hold.wall, nodes, dim * nodes + j, t, hold.dofs, np.sign(cn),
                      n=None if x is None else n)


def slip_increment(tan, X, u, start, dim) -> np.ndarray:
    """w_T = t . ((x - s d) - (x0 - s0 d)): the tangential motion of each node relative to its
    wall since its stick point (the start of the increment, or where it entered contact within
    it: zero for a node that sticks)."""
    w = tan.wall
    u_a, s_a = start.anchors(w, tan.nodes, dim)
    du = u.reshape(-1, dim)[tan.nodes] - u_a
    moved = float(np.asarray(w.position)) - s_a
    rel = du - moved[:, None] * np.asarray(w.direction)[None, :]
    return np.einsum("ij,ij->i", tan.t, rel)


def stick_values(tan, start, dim) -> np.ndarray:
    """The targets of the stuck tangential components: t . u = t . u0 + (s - s0) t . d, the
    node moved with its wall since its stick point (u0, s0: the start of the increment, or
    where it entered contact within it; values of v = R u)."""
    w = tan.wall
    u_a, s_a = start.anchors(w, tan.nodes, dim)
    moved = float(np.asarray(w.position)) - s_a
    base = np.einsum("ij,ij->i", tan.t, u_a)
    return base + moved * (tan.t @ np.asarray(w.direction))


def stick_corrections(tan, keep, frames, u, start, dim) -> np.ndarray:
    """-w_T at u of the nodes ``keep`` of a curved wall's ``tan``, each with its tangent in the
    re-linearised ``frames``: how far the stuck tangential components must still move, so
    that Newton converges on t(x) . ((x - s d) - (x0 - s0 d)) = 0 with t at the converged x
    (the node at its stick point on the wall), not on the tangent it was first held along."""
    sub = Tangential(tan.wall, tan.nodes[keep], tan.tdof[keep], np.array(tan.t[keep]),
                     tan.ndof[keep], tan.cn[keep])
    for row, (i, d) in enumerate(zip(sub.nodes.tolist(), sub.tdof.tolist(), strict=True)):
        if i in frames:
            sub.t[row] = frames[i][d - dim * i]
    return -slip_increment(sub, None, u, start, dim)


def decide(tan, X, u_lin, r_lin, start, dim) -> np.ndarray:
    """The stick/slip state (STICK, +1, -1) of each node of ``tan`` at the linearised iterate
    u_lin with internal forces r_lin: the complementarity function of HSW 2008 with c -> 0+
    (module docstring). Off the cone's edge by more than ``EDGE`` (relative), a node sticks
    inside it and slips with q = sign(t_T) outside; on the edge (where a slipping node's
    linearised force always is), it slips only while it moves against its force (t_T w_T < 0,
    q = sign(t_T)) and sticks otherwise."""
    law = tan.wall.friction
    if law.sticking:
        return np.zeros(len(tan.nodes), dtype=np.int8)
    if law.mu == 0.0:
        return np.ones(len(tan.nodes), dtype=np.int8)  # every node slips, with no force
    f = r_lin.reshape(-1, dim)[tan.nodes]
    t_T = np.einsum("ij,ij->i", tan.t, f)
    n = tan.normals(dim)
    cone = law.mu * np.maximum(np.einsum("ij,ij->i", n, f), 0.0)
    excess = np.abs(t_T) - cone
    # the edge's width: relative, and at least round-off of the wall's largest reaction (a node
    # that has just arrived carries t_T ~ 1e-17 and t_N ~ 0: on the edge, so it sticks where
    # it touched unless it moves against its force, as on a sticking wall)
    floor = 1e-12 * max(float(np.abs(f).max(initial=0.0)), 1e-300)
    edge = np.abs(excess) <= EDGE * (cone + np.abs(t_T)) + floor
    w_T = slip_increment(tan, X, u_lin, start, dim)
    slip = np.where(edge, t_T * w_T < 0.0, excess > 0.0)
    return np.where(slip, np.where(t_T >= 0.0, 1, -1), STICK).astype(np.int8)


def slip_rows(tan, states) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(rows, cols, coefficients) of the slip equations: local residual row tdof plus
    coefficient x row ndof, t_T - mu q t_N = v_tdof - mu q cn v_ndof."""
    on = states != STICK
    mu = tan.wall.friction.mu
    return tan.tdof[on], tan.ndof[on], -mu * states[on].astype(np.float64) * tan.cn[on]


def wall_measures(tan, X, u, f_int, start, dim) -> dict:
    """At a converged state: the slip increment w_T, the tangential reaction t_T (along t) and
    the normal one t_N of each node of ``tan``. On a curved wall w_T and t_T are told along
    +-t, the sign of t . e_j with e_j the axis across the wall's direction of motion (the
    frame's t, the normal turned by +90 degrees, is +r under a top punch but -z on a curved
    lateral wall): +r on the top wall and +z on the lateral, as a plane's."""
    f = f_int.reshape(-1, dim)[tan.nodes]
    n = tan.normals(dim)
    out = {"w_T": slip_increment(tan, X, u, start, dim),
           "t_T": np.einsum("ij,ij->i", tan.t, f),
           "t_N": np.einsum("ij,ij->i", n, f)}
    if tan.n is not None:
        j = 1 - int(np.argmax(np.abs(np.asarray(tan.wall.direction))))
        sign = np.where(tan.t[:, j] < 0.0, -1.0, 1.0)
        out["w_T"], out["t_T"] = sign * out["w_T"], sign * out["t_T"]
    return out


def decided(tangents, X, u_lin, r_lin, start, states, dim) -> tuple[dict, bool]:
    """(states, changed): ``states`` with the held nodes of every wall with friction set by
    :func:`decide` at the linearised iterate, and whether any of them changed."""
    out = {k: v.copy() for k, v in states.items()}
    changed = False
    for tan in tangents:
        at = candidate_index(tan.wall, tan.nodes)
        new = decide(tan, X, u_lin, r_lin, start, dim)
        changed |= not np.array_equal(out[tan.wall.label][at], new)
        out[tan.wall.label][at] = new
    return out, changed


def arrived(states, walls, before, after) -> dict:
    """``states`` with every node of ``after`` not in ``before`` (per wall with friction) set
    to STICK: a node the linearised iterate puts into a wall was free there, so its t_T and
    t_N at that iterate are round-off, not a contact's (off the cone's edge when the whole
    face arrives at once and no reaction sets the edge's width); it sticks where it touched,
    on a Coulomb wall as on a sticking one, until a correction solved with it held decides
    (mu = 0 excepted: its nodes slip with no force, as on a frictionless wall)."""
    out = dict(states)
    for w in walls:  # mu = 0 slips at every iterate, with no force: nothing to hold
        if w.friction.active and w.label in out and (w.friction.sticking or w.friction.mu > 0):
            new = np.setdiff1d(after[w.label], before[w.label])
            if len(new):
                out[w.label] = out[w.label].copy()
                out[w.label][candidate_index(w, new)] = STICK
    return out


def initial_history(walls) -> dict:
    """The slip history (driver.CellState.friction) before any increment: nothing slipped."""
    out = {}
    for k, w in walls.items():
        if w.friction.active:
            n = len(w.candidates)
            out.update({f"{k}.state": np.zeros(n, dtype=np.int8),
                        f"{k}.slip": np.zeros(n), f"{k}.dissipation": np.array(0.0)})
    return out


def updated_history(history, results, walls) -> dict:
    """The slip history (driver.CellState.friction) after a converged increment whose
    ``result.friction`` is ``results``: the states of the held nodes (every other candidate
    0), their slip increments added to the accumulated slip and mu t_N |w_T| = -t_T . w_T to
    the dissipation (slipping nodes only: a sticking node has not moved, to round-off). w_T and
    t_T are (n,) in the sections and (n, 2) in 3D (solver.friction_3d): |w_T| is the slip
    vector's length, t_T . w_T its dot product there."""
    out = dict(history)
    for label, (nodes, states, w_T, t_T, _) in (results or {}).items():
        at = candidate_index(walls[label], nodes)
        slipping = states != STICK
        state = np.zeros_like(history[f"{label}.state"])
        state[at] = states
        slip = np.array(history[f"{label}.slip"], dtype=np.float64)
        if w_T.ndim == 1:
            length, power = np.abs(w_T), t_T * w_T
        else:
            length, power = np.sqrt(np.einsum("nk,nk->n", w_T, w_T)), np.einsum(
                "nk,nk->n", t_T, w_T)
        slip[at[slipping]] += length[slipping]
        work = float(history[f"{label}.dissipation"]) - float(power[slipping].sum())
        out.update({f"{label}.state": state, f"{label}.slip": slip,
                    f"{label}.dissipation": np.array(work)})
    for label, w in walls.items():  # a wall with friction that holds no node now
        if w.friction.active and label not in (results or {}) and f"{label}.state" in out:
            out[f"{label}.state"] = np.zeros_like(history[f"{label}.state"])
    return out

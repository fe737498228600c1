"""The active-set strategy for rigid frictionless walls: which nodes are held, around Newton.

A node joins the active set when it penetrates a wall (gap < -gap_tol) and leaves it when the
wall would have to pull it (tensile reaction > force_tol); Newton is re-run, continuing from
its last iterate, until the set no longer changes. With contact events held implicitly the
set is also updated inside the Newton iteration (:class:`ActiveSet`, the semi-smooth Newton),
so that re-running is left to the releases a converged state shows. A wall with no active
node adds nothing to the system, so an open contact never makes the tangent singular. The
walls are seen only through the ContactWall protocol (gap, normal, dgap_dposition:
docs/architecture.md).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from powdercompact.errors import vector
from powdercompact.solver import friction as fr
from powdercompact.solver import friction_3d as fr3
from powdercompact.solver.constraints import Constraints, normal_frame
from powdercompact.solver.counters import Counts
from powdercompact.solver.newton import newton

FRAME_TOL = 1e-9  # a wall normal this close to an axis of a node's existing frame uses it
# Corrections of a Newton run in which the friction states may change: past them the states
# are kept, Newton converges on them as on any fixed set, and the converged state's check
# (a change repeats the run) decides. Stick and slip flipping from one correction to the next
# kept a closed-die unload (mu = 0.3, level 2) from converging in 25 iterations.
FRICTION_CORRECTIONS = 8


def _friction(dim):
    """The friction of a node of ``dim`` components: the sections' (solver.friction: one
    tangential component) or the 3D cell's (solver.friction_3d: two)."""
    return fr3 if dim == 3 else fr


class FrameConflict(ValueError):
    """A wall would hold a node along a direction its frame (from another wall) has no axis
    for: a node at a corner between a curved wall and another."""


@dataclass
class ActiveSetOptions:
    gap_tol: float = 1e-10  # length
    force_tol: float = 1e-10  # relative to the largest nodal contact force
    max_changes: int = 30


@dataclass
class _Hold:
    """How the held nodes of one wall are constrained: dof per node and its mode
    (0: a global dof, coefficient n_k; 1: the node's own normal frame; 2: a given frame);
    dofs are dim node + k, dim the number of components a node has (2 or 3)."""

    wall: object
    nodes: np.ndarray
    dofs: np.ndarray
    mode: np.ndarray


def _hold(wall, nodes, X, u_lin, frames):
    """(hold, values) of ``wall`` on ``nodes``: n . u brought to -g (linearised at u_lin for a
    curved wall; a plane is linear in u, so its targets come from the reference positions).
    New normal frames are added to ``frames``."""
    x = X[nodes] + u_lin
    dim = X.shape[1]
    g, n = wall.gap(x), wall.normal(x)
    lin = np.broadcast_to(u_lin, x.shape)
    framed = np.fromiter((i in frames for i in nodes.tolist()), dtype=bool, count=len(nodes))
    # along an axis: a unit normal with a single non-zero component (in 2D: either is zero)
    aligned = ~framed & ((n != 0.0).sum(axis=1) == 1)
    own = ~framed & ~aligned
    k = np.argmax(n != 0.0, axis=1) if dim == 3 else np.where(n[:, 1] == 0.0, 0, 1)
    rows = np.arange(len(nodes))
    dofs = dim * nodes + np.where(aligned, k, 0)
    mode = np.where(aligned, 0, 1)
    vals = np.where(aligned, lin[rows, k] - g / np.where(aligned, n[rows, k], 1.0),
                    np.einsum("ij,ij->i", n, lin) - g)
    frames.update({i: normal_frame(ni) for i, ni in zip(nodes[own].tolist(), n[own],
                                                       strict=True)})
    for j in np.nonzero(framed)[0]:  # a node another condition already holds in its frame
        i = int(nodes[j])
        proj = frames[i] @ n[j]
        kj = int(np.argmax(np.abs(proj)))
        if abs(abs(proj[kj]) - 1.0) > FRAME_TOL:
            raise FrameConflict(f"{wall.describe()}: its normal {vector(n[j])} at node {i} is not "
                               "an axis of the node's frame (another condition holds it)")
        dofs[j], mode[j], vals[j] = dim * i + kj, 2, (frames[i] @ lin[j])[kj] - g[j] / proj[kj]
    return _Hold(wall, nodes, dofs, mode), vals


def _corrections(hold, X, u, frames):
    """(n,) how far each held component of a curved wall must still move at u (-g / n_k in
    the component's direction); refreshes the node's own normal frames in ``frames``."""
    dim = X.shape[1]
    x = X[hold.nodes] + u.reshape(-1, dim)[hold.nodes]
    g, n = hold.wall.gap(x), hold.wall.normal(x)
    out = np.empty(len(hold.nodes))
    for j, i in enumerate(hold.nodes.tolist()):
        k = int(hold.dofs[j] - dim * i)
        if hold.mode[j] == 1:
            frames[i] = normal_frame(n[j])
            out[j] = -g[j]
        else:
            c = n[j][k] if hold.mode[j] == 0 else (frames[i] @ n[j])[k]
            out[j] = -g[j] / c
    return out


def _base_in_frames(base, frames, dim):
    """(dofs, values) of the base conditions with each component of a node that a wall put
    into a rotated frame expressed in that frame: a roller u_k = v on a symmetry plane is the
    frame's axis along e_k (a tilted wall touching a node on a mirror plane acts in the plane,
    so its frame has e_k as an axis: contact.LatticePlaneWall)."""
    new = [i for i in frames if i not in base.frames]
    if not new:
        return base.dofs, base.values
    dofs, values = base.dofs.copy(), np.array(base.values, dtype=np.float64)
    for j in np.nonzero(np.isin(dofs // dim, new))[0]:
        i, k = divmod(int(dofs[j]), dim)
        col = frames[i][:, k]  # the local components of e_k
        a = int(np.argmax(np.abs(col)))
        if abs(abs(col[a]) - 1.0) > FRAME_TOL:
            raise ValueError(f"node {i}: the condition on its component {k} is not along an "
                             "axis of the frame a wall put it in")
        dofs[j], values[j] = dim * i + a, col[a] * values[j]
    return dofs, values


def contact_constraints(base, walls, active, X, u0, friction=None) -> Constraints:
    """The base conditions plus every active node held on its wall (curved walls linearised at
    u0 and re-linearised by Newton through ``relinearise``). friction: (FrictionStart, {label:
    stick/slip state of each candidate node}) for walls with friction (solver.friction): a
    sticking node's tangential component held too, a slipping node's slip equation in
    ``slip``; a component another condition already holds keeps that condition."""
    frames = dict(base.frames)
    dim = X.shape[1]
    dofs, vals, holds, tangents = [base.dofs], [base.values], [], []
    u_nodes = u0.reshape(-1, dim)
    for w in walls:
        nodes = np.asarray(active[w.label], dtype=np.int64)
        if not len(nodes):
            continue
        hold, v = _hold(w, nodes, X, u_nodes[nodes] if w.curved else 0.0, frames)
        dofs.append(hold.dofs)
        vals.append(v)
        if w.curved:
            holds.append(hold)
        if friction is not None and w.friction.active:
            if w.curved:  # the sections only (ContactWall.friction): its normal at each node
                tangents.append(fr.tangential(hold, frames, dim, X[nodes] + u_nodes[nodes]))
            else:
                tangents.append(_friction(dim).tangential(hold, frames, dim))
    slips = []
    for tan in tangents:
        states = friction[1][tan.wall.label][fr.candidate_index(tan.wall, tan.nodes)]
        stuck = states == fr.STICK
        dofs.append(tan.tdof[stuck].ravel())  # in 3D both tangential components
        vals.append(_friction(dim).stick_values(tan, friction[0], dim)[stuck].ravel())
        slips.append(_friction(dim).slip_rows(tan, states))
    dofs[0], vals[0] = _base_in_frames(base, frames, dim)
    if tangents:
        others = np.concatenate(dofs[:len(dofs) - len(tangents)])  # base and normal holds
        for tan in tangents:
            tan.own = ~np.isin(tan.tdof, others)
    dofs = np.concatenate(dofs)
    vals = np.concatenate(vals)
    dofs, first = np.unique(dofs, return_index=True)
    slip = None
    if slips and dim == 3:
        slip = fr3.slip_equations(slips, dofs, friction[0])
    elif slips:
        rows, cols, coef = (np.concatenate(a) for a in zip(*slips, strict=True))
        free = ~np.isin(rows, dofs)  # a component held by another condition does not slip
        slip = (rows[free], cols[free], coef[free]) if free.any() else None
    if not holds:
        return Constraints(dofs, vals[first], frames, slip=slip, tangential=tangents)
    where = [np.searchsorted(dofs, h.dofs) for h in holds]
    # the stuck tangential components of curved walls (their own, not another condition's):
    # re-linearised with the normal ones, along the tangent of the frame at each iterate
    sticks = []
    for tan in tangents:
        if tan.wall.curved:
            states = friction[1][tan.wall.label][fr.candidate_index(tan.wall, tan.nodes)]
            keep = (states == fr.STICK) & tan.own
            if keep.any():
                sticks.append((tan, keep, np.searchsorted(dofs, tan.tdof[keep])))

    def relinearise(u):
        now = dict(frames)
        dv = np.zeros(len(dofs))
        for h, at in zip(holds, where, strict=True):
            dv[at] = _corrections(h, X, u, now)
        for tan, keep, at in sticks:
            dv[at] = fr.stick_corrections(tan, keep, now, u, friction[0], dim)
        return now, dv

    return Constraints(dofs, vals[first], frames, relinearise, slip=slip, tangential=tangents)


def _entering(wall, act, x, opt, penetration):
    """The candidates of ``wall`` outside ``act`` that x puts into it; records their depth."""
    inactive = np.setdiff1d(wall.candidates, act)
    gaps = wall.gap(x[inactive])
    inside = gaps < -opt.gap_tol
    for node, g in zip(inactive[inside], gaps[inside], strict=True):
        key = (wall.label, int(node))
        penetration[key] = max(-g, penetration.get(key, 0))
    return inactive[inside]


def _update(walls, active, X, u, f_int, opt, penetration, keep=None):
    """New active sets, and whether anything changed; records how deep entering nodes were.
    keep: nodes per wall held whatever their reaction."""
    x = X + u.reshape(-1, X.shape[1])
    changed = False
    new = {}
    forces = {w.label: w.normal_forces(f_int, active[w.label], x) for w in walls}
    scale = max((np.abs(f).max(initial=0.0) for f in forces.values()), default=0.0)
    for w in walls:
        act = active[w.label]
        pushed = forces[w.label] >= -opt.force_tol * max(scale, 1e-300)
        if keep is not None:
            pushed |= np.isin(act, keep[w.label])
        nxt = np.union1d(act[pushed], _entering(w, act, x, opt, penetration))
        changed |= not np.array_equal(nxt, act)
        new[w.label] = nxt
    return new, changed


class ActiveSet:
    """The semi-smooth Newton of frictionless contact (a primal-dual active-set method: Alart &
    Curnier 1991; Hueber & Wohlmuth 2005): every Newton correction du is checked against the
    complementarity conditions at its linearised iterate, the gaps at u + du and the reactions
    r + K du of the held nodes, by the rule of :func:`_update` (a penetrating node is held, a
    node the wall would pull is released); the correction is solved again until the set
    agrees with it, so an arrival costs a linear solve, not a Newton run. Only the nodes a
    correction itself added can be released while it is solved again; the others are released
    on the converged state, as a reaction at an iterate far from equilibrium (plastic flow) is
    no sign that the wall pulls them (releasing them there made the x8 uniaxial scene 1.7x
    dearer in factorisations, releasing a previous correction's additions 1.1x). A set the
    run has held before is not taken again (the iterates cycling near a touch): the run goes
    on with the one it has and the loop of runs decides (docs/theory.md section 8).

    With walls with friction (``friction``: a solver.friction.FrictionStart) the stick/slip
    state of their held nodes is decided at the same linearised iterates (HSW 2008's
    semi-smooth Newton, solver.friction), with or without the normal set's updates
    (``normal``: contact events held implicitly).
    """

    def __init__(self, base, walls, active, X, opt, penetration, normal=True, friction=None,
                 states=None):
        self.base, self.walls, self.active, self.X = base, walls, active, X
        self.opt, self.penetration = opt, penetration
        self.normal, self.friction, self.states = normal, friction, states or {}
        self.held = active
        self.seen = {self._key(active, self.states)}
        self.tried = set()  # the friction states tried within the current correction
        self.corrections = 0

    @staticmethod
    def _key(active, states=None):
        return (tuple((k, v.tobytes()) for k, v in sorted(active.items()))
                + tuple((k, v.tobytes()) for k, v in sorted((states or {}).items())))

    def begin(self):
        """A new correction: the nodes held now stay held until the run has converged."""
        self.held = self.active
        self.tried = {self._key(self.active, self.states)}
        self.corrections += 1

    def constraints(self, active, u, states=None):
        """The constraints of ``active`` (and the friction states) linearised at u."""
        fric = None if self.friction is None else (self.friction, states or self.states)
        return contact_constraints(self.base, self.walls, active, self.X, u, friction=fric)

    def hold(self, u, du, r_lin):
        """The constraints (linearised at u) of the set that the linearised iterate u + du
        with internal forces r_lin calls for, or None when it keeps its set."""
        if self.normal:
            new, changed = _update(self.walls, self.active, self.X, u + du, r_lin, self.opt,
                                   self.penetration, keep=self.held)
        else:
            new, changed = self.active, False
        states = self.states
        if self.friction is not None and self.corrections <= FRICTION_CORRECTIONS:
            if changed:  # an arrival sticks where the iterate put it (its slip is from there)
                self.friction.enter(self.walls, self.active, new, u + du, self.X.shape[1])
            try:
                tangents = [t.owned() for t in self.constraints(new, u).tangential]
            except FrameConflict:  # as below: the set is left to the converged state
                return None
            states, moved = _friction(self.X.shape[1]).decided(
                tangents, self.X, u + du, r_lin, self.friction, self.states, self.X.shape[1])
            if changed:  # the forces of this iterate are not an arrival's: it sticks first
                states = fr.arrived(states, self.walls, self.active, new)
            if moved and not changed:
                # Only stick/slip states changed: a state may come back in a later correction
                # (an iterate that overshot), so the guard against cycling is per correction.
                key = self._key(new, states)
                if key in self.tried:
                    return None
                self.tried.add(key)
                self.states = states
                return self.constraints(self.active, u)
            changed |= moved
        if not changed or self._key(new, states) in self.seen:
            return None
        self.seen.add(self._key(new, states))
        try:
            held = self.constraints(new, u, states)
        except FrameConflict:
            # an iterate that put a held node into a second wall at a corner: the set is left
            # to the converged state (a passing overshoot of the correction, not a contact)
            return None
        self.active, self.states = new, states
        return held


def solve_with_contact(system, u0, state0, base, walls, active, newton_options=None,
                       solver=None, options=None, start=None, event_depth=None,
                       semismooth=False, friction=None):
    """Converge one increment with contact; returns the NewtonResult with ``active`` (held
    nodes per wall) and ``penetration`` ((wall, node) of each node that entered contact ->
    how deep it had gone before being held: the driver uses it to locate contact events).

    ``result.counts`` sums the Newton runs, factorisations and evaluations of every run.
    event_depth: stop as soon as a converged run has a node that entered deeper than this (the
    caller rejects such a step and shortens it to land on the contact event, so the runs that
    would settle the active set first are wasted work).
    semismooth: the active set is updated at every Newton correction (:class:`ActiveSet`;
    contact events held implicitly): arrivals are held within the run, and the loop of runs is
    left to the releases of nodes held before the run and to a set that cycles.
    friction: the solver.friction.FrictionStart of the increment when a wall has friction: the
    stick/slip states are decided at every correction and checked again on the converged
    state; ``result.friction`` is then {label: (nodes, states, w_T, t_T, t_N)} of the held
    nodes and ``result.states`` every candidate's state.
    """
    opt = options or ActiveSetOptions()
    X = system.mesh.nodes
    u = u0
    iterations = []
    penetration = {}
    counts = Counts()
    retried, active0 = False, active
    states = friction.initial(walls) if friction is not None else None
    for _ in range(opt.max_changes):
        aset = (ActiveSet(base, walls, active, X, opt, penetration, normal=semismooth,
                          friction=friction, states=states)
                if semismooth or friction is not None else None)
        cons = contact_constraints(base, walls, active, X, u) if friction is None else \
            aset.constraints(active, u)
        res = newton(system, u, state0, cons,
                     options=newton_options, solver=solver, start=start, contact=aset)
        if aset is not None:
            active, states = aset.active, aset.states
        iterations.extend(res.residuals)
        counts += res.counts
        res.counts, res.penetration, res.active = counts, penetration, active
        if not res.converged and not retried and any(len(a) for a in active0.values()):
            # A wall that retreated would have to pull its nodes: start again with every
            # contact open and let the penetration test close the ones that are needed.
            retried, u, start = True, u0, None
            active = {k: v[:0] for k, v in active.items()}
            continue
        if not res.converged:
            res.residuals = iterations
            return res
        held = active
        active, changed = _update(walls, active, X, res.u, res.f_int, opt, penetration)
        res.active = active
        if friction is not None:
            changed |= _friction_moved(aset, held, res)
            states = aset.states
            friction.enter(walls, held, active, res.u, X.shape[1])  # where they touched
        if event_depth is not None and max(penetration.values(), default=0.0) > event_depth:
            res.residuals = iterations
            return res
        if not changed:
            res.residuals = iterations
            return res
        u, start = res.u, (res.f_int, res.K)
    res.converged = False
    res.message = f"contact active set did not settle in {opt.max_changes} changes"
    return res


def _friction_moved(aset, held, res) -> bool:
    """Check the stick/slip states on the converged state of the set ``held`` it was solved
    with (True: a state changed, the run is repeated); store the friction of the result."""
    dim = aset.X.shape[1]
    tangents = [t.owned() for t in aset.constraints(held, res.u).tangential]
    states, moved = _friction(dim).decided(tangents, aset.X, res.u, res.f_int, aset.friction,
                                           aset.states, dim)
    res.friction = {}
    for tan in tangents:
        at = fr.candidate_index(tan.wall, tan.nodes)
        m = _friction(dim).wall_measures(tan, aset.X, res.u, res.f_int, aset.friction, dim)
        res.friction[tan.wall.label] = (tan.nodes, aset.states[tan.wall.label][at].copy(),
                                        m["w_T"], m["t_T"], m["t_N"])
    res.states = {k: v.copy() for k, v in aset.states.items()}
    aset.states = states
    return moved

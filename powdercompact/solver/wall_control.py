"""Force control of the walls, solved by displacement: find the wall positions at given loads.

A force-driven wall that loses contact has no stiffness, so the walls are always driven by
displacement and the positions are found by Newton's method on the wall loads, with the wall
stiffness S = dL/dpos condensed exactly from the tangent (docs/theory.md section 8, "Force
control"). Everything is passed in: the system, its base conditions, the walls, the committed
cell state, a ``step(positions)`` that solves and (when converged) commits an increment, and a
``count(Counts)`` that books work; nothing here knows the driver.
"""

from __future__ import annotations

import numpy as np

from powdercompact.errors import SolverFailure
from powdercompact.solver.active_set import contact_constraints
from powdercompact.solver.counters import Counts
from powdercompact.solver.linear import SuperLU


def wall_stiffness(system, base, walls, cell, count):
    """S[w', w] = d(load on w') / d(position of w) at the committed state (elastic unloading).

    A unit move of wall w moves each held component by -dg/ds / c (c: the component's share
    of the normal, +-1), and the load on w' is the sum of n . f over its held nodes.
    """
    _, K, _ = system.evaluate(cell.u, cell.material)
    labels = [k for k in walls if len(cell.active[k])]
    X = system.mesh.nodes
    x = X + cell.u.reshape(-1, X.shape[1])
    cons = contact_constraints(base, [walls[k] for k in labels], cell.active, X, cell.u)
    rot = cons.rotation(system.n_dofs)
    if rot is not None:
        K = rot @ K @ rot.T
    held = [_held(walls[k], cell.active[k], x, cons.frames) for k in labels]
    p = cons.dofs
    free = np.setdiff1d(np.arange(system.n_dofs), p)
    E = np.zeros((system.n_dofs, len(labels)))
    for j, (dofs, c, dg) in enumerate(held):
        E[dofs, j] = -dg / c
    Kc = K.tocsc()
    count(Counts(factorisations=1, evaluations=1))
    Xf = SuperLU().solve(Kc[free][:, free], -(Kc[free][:, p] @ E[p]))
    dR = Kc[p][:, p] @ E[p] + Kc[p][:, free] @ Xf  # change of reactions on the held dofs
    dRfull = np.zeros_like(E)
    dRfull[p] = dR
    S = np.array([[(c * dRfull[dofs, j]).sum() for j in range(len(labels))]
                  for dofs, c, _ in held])
    return labels, S


def _held(wall, nodes, x, frames):
    """(held components, their share c of the normal, dg/ds) of a wall's held nodes."""
    n = wall.normal(x[nodes])
    dofs, c = np.empty(len(nodes), dtype=np.int64), np.empty(len(nodes))
    for j, i in enumerate(np.asarray(nodes).tolist()):
        proj = frames[i] @ n[j] if i in frames else n[j]
        k = int(np.argmax(np.abs(proj)))
        dofs[j], c[j] = x.shape[1] * i + k, proj[k]
    return dofs, c, wall.dgap_dposition(x[nodes])


def unload(system, base, walls, cell, f_int, step, count, cutback, describe, tol=1e-6,
           max_corrections=20, substeps=4):
    """Move the walls to zero load; every sub-step is a converged, committed increment.

    Newton on the wall positions with the condensed stiffness S of the committed state, then
    secant (Broyden) updates of S from the loads each move produced: the tangent of a
    plastically loaded state overestimates the elastic unloading stiffness, and with it alone
    the loads fell only by a factor 0.68 per correction (closed die, level 0). Raises
    SolverFailure if the loads are not below ``tol`` x their peak after ``max_corrections``.
    cutback() is called for every halved move; describe(positions) names wall positions in
    the user's terms for the failure message. Returns the final loads and their peak.
    """
    X = system.mesh.nodes
    state = {"f_int": f_int}

    def loads_now():
        x = X + cell.u.reshape(-1, X.shape[1])
        return {k: float(w.normal_forces(state["f_int"], cell.active[k], x).sum())
                for k, w in walls.items()}

    def move(labels, target):
        state["f_int"] = _move(cell, labels, target, step, cutback, describe)

    peak = max(abs(v) for v in loads_now().values()) or 1.0
    S = labels = last = None
    for k in range(max_corrections):
        loads = loads_now()
        held = [w for w in walls if len(cell.active[w])]
        if all(abs(loads[w]) <= tol * peak for w in held):
            break
        pos = np.array([cell.positions[w] for w in held])
        now = np.array([loads[w] for w in held])
        if last is not None and held == labels:
            dp, dl = pos - last[0], now - last[1]
            if dp @ dp > 0:
                S = S + np.outer(dl - S @ dp, dp) / (dp @ dp)  # Broyden's update
        else:
            labels, S = wall_stiffness(system, base, walls, cell, count)
        last = (pos, now)
        target = pos - np.linalg.solve(S, now)
        n_sub = substeps if k == 0 else 1
        for s in range(1, n_sub + 1):
            move(labels, pos + s / n_sub * (target - pos))
    else:
        loads = loads_now()
        if any(abs(v) > tol * peak for v in loads.values()):
            shown = ", ".join(f"{w} {v:.3g}" for w, v in loads.items())
            raise SolverFailure(f"unloading did not bring the wall loads below {tol:g} of their "
                                f"peak {peak:.3g} in {max_corrections} corrections ({shown}); "
                                "the last converged increment is kept")
    _touch_open_walls(X, walls, cell)
    return loads_now(), peak


def _move(cell, labels, target, step, cutback, describe, max_cutbacks=6):
    """Commit the walls at ``target``, halving the move (and counting cut-backs) if needed;
    returns the internal forces of the last committed increment."""
    start = np.array([cell.positions[w] for w in labels])
    fraction = 1.0
    while True:
        positions = dict(cell.positions)
        positions.update(zip(labels, start + fraction * (target - start), strict=True))
        res = step(positions)
        if res.converged:
            f_int = res.f_int
            if fraction == 1.0:
                return f_int
            start, fraction = np.array([positions[w] for w in labels]), 1.0
            continue
        cutback()
        fraction *= 0.5
        if fraction < 0.5**max_cutbacks:
            shown = describe({w: positions[w] for w in labels})
            raise SolverFailure(f"unloading failed at {shown}: {res.message}; "
                                "the last converged increment is kept")


def _touch_open_walls(X, walls, cell):
    """A wall left with no node in contact is moved back onto the particle and holds the node
    it touches, with zero force: the unloaded sphere keeps touching its walls (docs/theory.md
    section 8, "Force control"), so that re-loading starts from a closed contact."""
    x = X + cell.u.reshape(-1, X.shape[1])
    for k, w in walls.items():
        if len(cell.active[k]) == 0:
            i = int(np.argmin(w.gap(x[w.candidates])))
            w.position = cell.positions[k] = w.touching_position(x[w.candidates[i:i + 1]])
            cell.active[k] = w.candidates[i:i + 1]

"""Friction on the plane walls of the 3D cell (docs/theory.md section 8, "Friction at the walls";
solver/friction_3d.py).

- A block (1 x 1 x 0.5, 4 x 4 x 2 H8, linear elastic, small strain) on a plane wall under a
  normal load N and a tangential load T in an in-plane direction at 30 degrees to the mesh's
  axes (and the same problem turned so that the wall's normal is oblique): for mu > T / N it
  sticks, the wall's tangential force is -T along the load and no node moved along the wall
  (statics, 1e-9); for mu < T / N no equilibrium exists; let along the load by its top face (a
  pusher), every contact node slips, sum |t_T| = mu N and the pusher takes T - mu N (statics,
  1e-9), the slip of the sliding increment is along the load (angle 1e-9) and friction
  dissipates mu N times the slip (1e-9).
- mu = 0 repeats the frictionless history of the simple cubic octant (1e-9); "none" is the
  frictionless run bit for bit.
- The octant (level 0) in closed die between sticking and mu = 0.3 walls, its friction
  columns, T / F <= mu; the scene refuses friction on the BCC and FCC cells by name; a restart
  keeps the slip history byte for byte.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from powdercompact.assembly.system import MechanicalSystem
from powdercompact.contact import PlaneWall
from powdercompact.materials import LinearElastic
from powdercompact.mesh.box import Box
from powdercompact.solver.active_set import solve_with_contact
from powdercompact.solver.constraints import Constraints, normal_frame
from powdercompact.solver.friction import FrictionStart
from powdercompact.solver.newton import NewtonOptions

N, T = 1.0, 0.4  # the block's normal and tangential loads (force); E = 1000 N / length^2
PHI = math.radians(30.0)  # the load's direction in the wall's plane, from the mesh's x axis


def _turn(oblique):
    """The rotation that carries the problem: identity, or one that makes the wall's normal
    oblique to every axis (about (1, 2, 3) by 40 degrees)."""
    if not oblique:
        return np.eye(3)
    a = np.array([1.0, 2.0, 3.0]) / math.sqrt(14.0)
    c, s = math.cos(math.radians(40.0)), math.sin(math.radians(40.0))
    A = np.array([[0.0, -a[2], a[1]], [a[2], 0.0, -a[0]], [-a[1], a[0], 0.0]])
    return c * np.eye(3) + s * A + (1.0 - c) * np.outer(a, a)


class _Loaded:
    """The elastic block with the loads -N e_z + T e_phi (turned by Q) shared equally by its
    nodes: the residual f_int - f_ext of the system protocol, so that a held node's residual
    is the wall's reaction."""

    def __init__(self, mesh, Q, tangential=T):
        self.inner = MechanicalSystem(mesh, LinearElastic(1000.0, 0.3), section="3d",
                                      strain="small")
        self.mesh, self.n_dofs = mesh, self.inner.n_dofs
        load = Q @ np.array([tangential * math.cos(PHI), tangential * math.sin(PHI), -N])
        self.f_ext = np.tile(load / len(mesh.nodes), len(mesh.nodes))

    def initial_state(self):
        return self.inner.initial_state()

    def evaluate(self, u, state, tangent=True):
        f, K, resp = self.inner.evaluate(u, state, tangent)
        return f - self.f_ext, K, resp


def _block(mu, slides=None, oblique=False, tangential=T):
    """The block on the wall z = 0 (turned by Q), every bottom node held, the wall's friction
    Coulomb with ``mu`` (or the law ``mu`` names: "sticking"), the tangential load
    ``tangential``; ``slides``: the top face's in-plane displacements along the load, one
    increment each (None: no pusher).
    Returns (last result, Q, the top nodes, the load's direction, dissipation of the last
    increment, its slip increments (k, 3) in global axes)."""
    Q = _turn(oblique)
    mesh = Box((1.0, 1.0, 0.5), (4, 4, 2))
    mesh.nodes = np.ascontiguousarray(mesh.nodes @ Q.T)
    system = _Loaded(mesh, Q, tangential)
    bottom, top = np.sort(mesh.node_sets["z0"]), np.sort(mesh.node_sets["z1"])
    n, along = Q @ np.array([0.0, 0.0, 1.0]), Q @ np.array([math.cos(PHI), math.sin(PHI), 0.0])
    wall = PlaneWall("floor", bottom, 0.0, normal=n)
    wall.friction = mu if isinstance(mu, str) else {"coulomb": mu}
    u0, states, active, res = np.zeros(system.n_dofs), {}, {"floor": bottom}, None
    frame = normal_frame(n)
    for slide in slides or [None]:
        if slide is None:
            base = Constraints(np.zeros(0, dtype=np.int64), np.zeros(0))
        else:  # the top face's two in-plane components of its frame (n, t1, t2)
            dofs = np.concatenate([3 * top + 1, 3 * top + 2])
            vals = np.concatenate([np.full(len(top), slide * (frame[1] @ along)),
                                   np.full(len(top), slide * (frame[2] @ along))])
            order = np.argsort(dofs)
            base = Constraints(dofs[order], vals[order], {int(j): frame for j in top})
        res = solve_with_contact(system, u0, system.initial_state(), base, [wall], active,
                                 newton_options=NewtonOptions(tol=1e-10, force_floor=1e-12,
                                                              length_floor=1e-12),
                                 friction=FrictionStart(u0, {"floor": 0.0}, states))
        if not res.converged:
            return res, Q, top, along, None, None
        u0, states, active = res.u, res.states, res.active
    _, st, w_T, t_T, _ = res.friction["floor"]
    tan = np.stack([frame[1], frame[2]])  # the wall's tangent axes (the nodes' frames')
    work = float(-np.einsum("nk,nk->n", t_T, w_T)[st != 0].sum())
    return res, Q, top, along, work, w_T @ tan


def _wall_force(res, Q):
    """(the wall's tangential force as a 3-vector, its normal force) summed over the face."""
    nodes, _, _, t_T, t_N = res.friction["floor"]
    frame = normal_frame(Q @ np.array([0.0, 0.0, 1.0]))
    return t_T.sum(axis=0) @ np.stack([frame[1], frame[2]]), float(t_N.sum())


def _angle(a, b):
    """The angles between the rows of a and the vector b (atan2 of the cross and dot products:
    accurate near 0, where arccos of the cosine is not)."""
    return np.arctan2(np.linalg.norm(np.cross(a, b), axis=1), a @ b)


@pytest.mark.parametrize("oblique", [False, True])
@pytest.mark.parametrize("mu", [0.6, 1.0])
def test_a_block_sticks_when_mu_exceeds_T_over_N(mu, oblique):
    """mu >= 0.6 > T / N = 0.4: every node sticks, none moved along the wall (1e-12), the
    wall's normal force is N and its tangential force -T along the load (statics, 1e-9)."""
    res, Q, _, along, _, _ = _block(mu, oblique=oblique)
    assert res.converged
    nodes, states, w_T, _, _ = res.friction["floor"]
    assert not states.any() and np.abs(w_T).max() < 1e-12
    force, normal = _wall_force(res, Q)
    assert normal == pytest.approx(N, rel=1e-9)
    np.testing.assert_allclose(force, -T * along, rtol=0, atol=1e-9 * T)


@pytest.mark.parametrize("oblique", [False, True])
def test_a_block_in_partial_slip_stays_and_newton_converges_quadratically(oblique):
    """mu = 0.45, just above T / N: the block stays (statics, 1e-9) while the nodes where the
    load's moment unloads the face slip a little (measured 11 of 25, slips up to 5e-5), each
    on the rim, |t_T| = mu t_N (1e-9), and against its force: w_T antiparallel to t_T, the
    slip direction found by the slip equations (angle below 1e-9, measured 8e-16, on slips of
    1e-5 to 5e-5 whose directions spread over 0.56 rad).
    The slip directions differ from node to node and Newton converges quadratically on them:
    each residual below 10 times the square of the one before (measured 4.2e-2, 8.8e-3,
    5.1e-5, 1.7e-9, then round-off 2e-16: ratios 5.0, 0.66, 0.65)."""
    res, Q, _, along, _, _ = _block(0.45, oblique=oblique)
    assert res.converged
    force, normal = _wall_force(res, Q)
    assert normal == pytest.approx(N, rel=1e-9)
    np.testing.assert_allclose(force, -T * along, rtol=0, atol=1e-9 * T)
    nodes, states, w_T, t_T, t_N = res.friction["floor"]
    on = states != 0
    assert 0 < on.sum() < len(nodes)
    size = np.linalg.norm(t_T[on], axis=1)
    np.testing.assert_allclose(size, 0.45 * t_N[on], rtol=1e-9)
    flat = np.hstack([w_T, np.zeros((len(w_T), 1))])
    force_dirs = np.hstack([-t_T, np.zeros((len(t_T), 1))])
    angles = [_angle(flat[i:i + 1], force_dirs[i])[0] for i in np.nonzero(on)[0]]
    assert max(angles) < 1e-9 and np.ptp(np.arctan2(w_T[on, 1], w_T[on, 0])) > 0.1
    r = res.residuals
    # the last residual is round-off (2e-16), below the square of the one before
    assert r[-1] < 1e-12 and all(r[k + 1] <= 10.0 * r[k] ** 2 for k in range(len(r) - 2))


@pytest.mark.parametrize("oblique", [False, True])
def test_a_sticking_wall_holds_the_block_under_any_tangential_load(oblique):
    """"sticking" holds both tangential components where the nodes touched: under T = 1.5 N
    (the load's moment lifts the trailing edge off: 15 of the 25 nodes stay held, measured, and
    no Coulomb coefficient below 1.5 would hold the block) no held node moves along the wall
    (1e-12) and the wall takes -T along the load and N (statics, 1e-9)."""
    res, Q, _, along, _, _ = _block("sticking", oblique=oblique, tangential=1.5 * N)
    assert res.converged
    nodes, states, w_T, _, _ = res.friction["floor"]
    assert not states.any() and np.abs(w_T).max() < 1e-12
    force, normal = _wall_force(res, Q)
    assert normal == pytest.approx(N, rel=1e-9)
    np.testing.assert_allclose(force, -1.5 * N * along, rtol=0, atol=1e-9 * N)


def test_a_block_cannot_stay_when_mu_is_below_T_over_N():
    """mu = 0.2 < T / N: no static equilibrium (T > mu N), so the increment does not converge."""
    res, *_ = _block(0.2)
    assert not res.converged


@pytest.mark.parametrize("oblique", [False, True])
@pytest.mark.parametrize("mu", [0.1, 0.3, 0.6])
def test_a_block_let_along_its_load_slips_with_mu_N_along_the_load(mu, oblique):
    """Its top face moved along the load by 1e-4, 1, 10 then 100 (lengths): every contact node
    slips, sum |t_T| = mu N (1e-9: Newton's tolerance 1e-10), the pusher takes (T - mu N) back
    along the load (statics, 1e-9); in the last increment (a rigid translation, the elastic
    state kept) every node slips along the load (the angle of each slip to the load below
    1e-9) and friction dissipates mu N times the slip (1e-9)."""
    res, Q, top, along, work, w = _block(mu, [1e-4, 1.0, 10.0, 100.0], oblique=oblique)
    assert res.converged
    nodes, states, _, t_T, t_N = res.friction["floor"]
    assert np.all(states != 0)
    assert t_N.sum() == pytest.approx(N, rel=1e-9)
    assert np.sqrt(np.einsum("nk,nk->n", t_T, t_T)).sum() == pytest.approx(mu * N, rel=1e-9)
    pusher = res.f_int.reshape(-1, 3)[top].sum(axis=0)
    np.testing.assert_allclose(pusher, -(T - mu * N) * along, rtol=0, atol=1e-9 * T)
    size = np.linalg.norm(w, axis=1)
    assert np.all(size > 89.0) and _angle(w, along).max() < 1e-9
    assert work == pytest.approx(mu * N * size.mean(), rel=1e-9)


# -- the simple cubic octant --------------------------------------------------------------------
MATERIAL = {"model": "j2", "E": 1000.0, "nu": 0.3, "sigma_y": 1.0}


def _scene(friction=None, array="simple_cubic", to_density=0.56):
    """A level-0 octant in closed die to ``to_density``, both wall families with ``friction``
    (None: no [walls] table at all)."""
    from powdercompact.scene import Scene

    walls = {} if friction is None else {"walls": {"top": {"friction": friction},
                                                   "lateral": {"friction": friction}}}
    return Scene.model_validate({
        "geometry": {"kind": "sphere3d", "array": array}, "mesh": {"level": 0},
        "material": MATERIAL, **walls,
        "load": {"stage": [{"kind": "closed_die", "to_density": to_density}]}})


def _octant(friction=None, to_density=0.56):
    """(measures of every increment, the model, the driver) of :func:`_scene` run."""
    from powdercompact.driver import Driver
    from powdercompact.loadpaths import ClosedDie, stop_rule
    from powdercompact.runner.build import build_model

    model = build_model(_scene(friction, to_density=to_density))
    rows = []
    driver = Driver(model, observers=[lambda inc: rows.append(dict(inc.measures))])
    driver.run(ClosedDie(), stop_rule(to_density=to_density))
    return rows, model, driver


def _bits(rows):
    return [[(k, np.float64(v).tobytes()) for k, v in sorted(r.items())] for r in rows]


def test_none_is_the_frictionless_octant_bit_for_bit_and_mu_zero_its_history(monkeypatch):
    """friction = "none" on both families is the run without the key, bit for bit (measures,
    displacements; no slip history, no friction columns, never the unsymmetric solve: the
    Cholesky as before); mu = 0 repeats its history, every wall force to 1e-9 relative (slip
    equations G = t_T, solved by LU)."""
    from powdercompact.observers.history import history_columns
    from powdercompact.solver import linear

    calls = []
    real = linear.SymmetricLDL.solve_unsymmetric

    def counted(self, K, b):
        calls.append(K.shape[0])
        return real(self, K, b)

    monkeypatch.setattr(linear.SymmetricLDL, "solve_unsymmetric", counted)
    plain, _, dp = _octant()
    none, _, dn = _octant("none")
    assert calls == [] and dp.solver.stats["fallback"] == 0
    zero, model, _ = _octant({"coulomb": 0.0})
    assert calls
    assert _bits(plain) == _bits(none)
    assert dp.cell.u.tobytes() == dn.cell.u.tobytes() and dn.cell.friction == {}
    assert len(zero) == len(plain)
    for a, b in zip(zero, plain, strict=True):
        for k in ("Lx", "Ly", "Lz"):
            assert a[k] == pytest.approx(b[k], rel=1e-9, abs=1e-12)
    walls = ("top", "lateral")
    assert history_columns(walls, "3d", "simple_cubic") == history_columns(
        walls, "3d", "simple_cubic", friction=())
    assert set(history_columns(walls, "3d", "simple_cubic", friction=walls)) - set(
        history_columns(walls, "3d", "simple_cubic")) == {
        "Tz_Fz", "Tr_Fr", "slipz_R0", "slipr_R0", "Wf_syV0"}
    assert {w.friction.mu for w in model.walls.values()} == {0.0}


@pytest.mark.parametrize("friction", ["sticking", {"coulomb": 0.3}])
def test_the_octant_in_closed_die_with_friction(friction):
    """The level-0 octant to density 0.56 in closed die: the run converges, the contacts
    mobilise T / F <= mu on the Coulomb walls (T = sum |t_T|, each node's |t_T| <= mu t_N to
    the rim's width 1e-6; measured: the top patch slips at first contact, T / F = 0.3, and
    sticks as it grows), slip and dissipation only grow, and a sticking wall lets no node slip
    (slip 0, dissipation 0); the frames' slip field is the slip history's, node by node. (The
    axial stress at 0.56 is not raised: measured Sz / sigma_y 0.347 sticking, 0.360
    frictionless; a stuck patch does not spread, as in the sections.)"""
    rows, model, driver = _octant(friction)
    assert rows[-1]["density"] == pytest.approx(0.56, abs=1e-9)
    for key in ("Tz_Fz", "Tr_Fr", "slipz_R0", "slipr_R0", "Wf_syV0"):
        assert key in rows[-1]
    ratios = [r["Tz_Fz"] for r in rows if not math.isnan(r["Tz_Fz"])]
    assert ratios
    slips = [r["slipz_R0"] for r in rows]
    work = [r["Wf_syV0"] for r in rows]
    assert np.all(np.diff(slips) >= 0) and np.all(np.diff(work) >= -1e-15)
    if friction == "sticking":
        assert max(slips) == 0.0 and max(work) == 0.0
    else:
        assert max(ratios) <= 0.3 * (1 + 1e-6) and max(ratios) > 0.29
        assert slips[-1] > 0 and work[-1] > 0
    # the frames' slip field is the slip history's, per node (summed over the walls exactly)
    from powdercompact.observers.fields import solid_fields

    point, _ = solid_fields(driver.last, ("contact_status", "slip"))
    expected = np.zeros(len(model.mesh.nodes))
    for k, w in model.walls.items():
        np.add.at(expected, w.candidates, driver.cell.friction[f"{k}.slip"])
    assert np.array_equal(point["slip"], expected)


def test_a_coulomb_octant_costs_what_the_frictionless_one_does_and_unloads():
    """Closed die to density 0.7 and unloaded (level 0, mu = 0.3 on both families): the run
    costs at most 1.1 times the frictionless run's factorisations (measured 240 against 237;
    before a slipping node that an iterate moved with its force was held by HSW's stick
    branch, the slip equations' direction came near xi = 0 there and it took 361), with no
    cut-back, and the unload brings every wall load below 1e-6 of its peak (slipping back:
    friction dissipates more while it unloads)."""
    from powdercompact.loadpaths import Unload

    costs = {}
    for friction in ("none", {"coulomb": 0.3}):
        rows, model, driver = _octant(friction, to_density=0.7)
        costs[str(friction)] = driver.counts.factorisations
        peak, loaded = rows[-1]["Sz_sy"], rows[-1].get("Wf_syV0")
        driver.run(Unload(), None)
        assert driver.cutbacks == 0
        assert abs(rows[-1]["Sz_sy"]) <= 1e-6 * peak and abs(rows[-1]["Sx_sy"]) <= 1e-6 * peak
    assert rows[-1]["Wf_syV0"] > loaded > 0
    assert costs[str({"coulomb": 0.3})] <= 1.1 * costs["none"]


def test_the_lattice_cells_refuse_friction_by_name():
    """BCC and FCC contacts are lattice planes that turn with the stretch: friction there is
    refused by the scene, by key, and by the model; "none" is taken."""
    from powdercompact.cells.measures_3d import LATTICE_FRICTION
    from powdercompact.scene import SceneError

    for array in ("bcc", "fcc"):
        with pytest.raises(SceneError) as err:
            _scene("sticking", array=array, to_density=0.8)
        assert err.value.problems == [
            f'[walls.{w}] friction: array = "{array}": {LATTICE_FRICTION}'
            for w in ("top", "lateral")]
        assert _scene("none", array=array, to_density=0.8).wall_friction() == {}
    from powdercompact.cells.model_3d import LatticeCellModel
    from powdercompact.contact import LatticePlaneWall

    with pytest.raises(ValueError, match="turn with the cell's stretch"):
        LatticeCellModel(None, None, friction={"top": "sticking"})  # before any mesh is read
    wall = LatticePlaneWall("n111", np.zeros(0, dtype=np.int64), (1.0, 1.0, 1.0), (1, 1, 1))
    with pytest.raises(ValueError, match="turns with the cell's stretch"):
        wall.friction = {"coulomb": 0.3}
    wall.friction = "none"


OCTANT_SCENE = """[geometry]
kind = "sphere3d"
[mesh]
level = 0
[material]
model = "j2"
E = 1000.0
nu = 0.3
sigma_y = 1.0
[walls.top]
friction = {coulomb = 0.3}
[walls.lateral]
friction = "sticking"
[output]
checkpoint_every = 3
[[load.stage]]
kind = "closed_die"
to_density = 0.55
"""


def test_a_restart_of_the_octant_keeps_the_slip_history_byte_for_byte(tmp_path):
    """Killed after 13 increments (restart checkpoint at step 12) and resumed: the history,
    its friction columns included, and the last checkpoint's slip history are the straight
    run's, byte for byte."""
    from test_resume import interrupted_copy

    from powdercompact.cli import main
    from powdercompact.observers.checkpoint import RESTART_NAME, load_checkpoint

    scene = tmp_path / "scene.toml"
    scene.write_text(OCTANT_SCENE)
    out = tmp_path / "straight"
    assert main(["run", str(scene), "--out", str(out), "--quiet"]) == 0
    history = (out / "history.csv").read_bytes()
    header = history.splitlines()[0].split(b",")
    assert {b"Tz_Fz", b"Tr_Fr", b"slipz_R0", b"slipr_R0", b"Wf_syV0"} <= set(header)
    killed = interrupted_copy((scene, out, history), tmp_path / "k", 13)
    ck = load_checkpoint(killed / RESTART_NAME)
    assert ck.cell.step == 12 and set(ck.cell.friction) == {
        f"{k}.{q}" for k in "xyz" for q in ("state", "slip", "dissipation")}
    assert ck.cell.friction["z.slip"].max() > 0
    assert main(["run", str(scene), "--out", str(killed), "--quiet", "--resume"]) == 0
    assert (killed / "history.csv").read_bytes() == history
    a, b = (load_checkpoint(d / RESTART_NAME).cell.friction for d in (out, killed))
    assert a.keys() == b.keys()
    for k in a:
        assert a[k].dtype == b[k].dtype and a[k].tobytes() == b[k].tobytes(), k

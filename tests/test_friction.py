"""Friction at the walls (docs/theory.md section 8, "Friction at the walls"; issue 30).

- A block on a plane tilted by theta = 20 degrees under its weight W (an elastic block, plane
  strain, small strain): free, it sticks for mu > tan(theta) with T / N = tan(theta) and no
  node moved along the plane, and has no equilibrium for mu < tan(theta); let down the slope by
  a pusher holding one corner (a tangential condition, no normal force), every contact node
  slips with |T| = mu N, N = W cos(theta), and the pusher takes W (sin(theta) - mu
  cos(theta)) (statics of the block: exact), to 1e-9; the energy dissipated over the sliding
  increment is mu N times the slip, to 1e-9 (the block translates rigidly there).
- Upsetting a disk (axisymmetric, perfectly plastic J2): between sticking walls the top face
  keeps its radius (1e-9) and the mean pressure lies between the frictionless one and the slab
  method's / upper bound's 1 + d / (3 sqrt(3) h); with Coulomb friction mu = 0.1, T / F = mu
  while the whole face slips; mu = 0 repeats the frictionless history (1e-9) and a very large
  mu the sticking one (1e-6).
- "none" leaves a run bitwise as it was; the key's mistakes are told by key and allowed values;
  a restart keeps the slip history byte for byte.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from powdercompact.assembly.system import MechanicalSystem
from powdercompact.cells.model_2d import UnitCellModel
from powdercompact.cli import main
from powdercompact.contact import Friction, PlaneWall, SphereWall
from powdercompact.driver import Driver
from powdercompact.loadpaths import Uniaxial, stop_rule
from powdercompact.materials import J2, LinearElastic
from powdercompact.mesh.rectangle import Rectangle
from powdercompact.observers.checkpoint import RESTART_NAME, load_checkpoint
from powdercompact.observers.history import history_columns
from powdercompact.scene import Scene
from powdercompact.scene.errors import SceneError
from powdercompact.solver import linear
from powdercompact.solver.active_set import solve_with_contact
from powdercompact.solver.constraints import Constraints, normal_frame
from powdercompact.solver.friction import STICK, FrictionStart
from powdercompact.solver.newton import NewtonOptions

E, NU, SY = 1000.0, 0.3, 1.0
THETA = math.radians(20.0)
W = 1.0  # the block's weight (force per unit thickness); its E is 1000 W / length


# -- the block on the incline -------------------------------------------------------------------
class _Weighed:
    """An elastic block with its weight W shared equally by its nodes, vertical (-y): the
    residual f_int - f_weight of the system protocol (evaluate, n_dofs, mesh), so that a held
    node's residual is the wall's reaction."""

    def __init__(self, mesh):
        self.inner = MechanicalSystem(mesh, LinearElastic(1000.0, 0.3), section="plane_strain",
                                      strain="small")
        self.mesh, self.n_dofs = mesh, self.inner.n_dofs
        self.weight = np.zeros(self.n_dofs)
        self.weight[1::2] = -W / len(mesh.nodes)

    def initial_state(self):
        return self.inner.initial_state()

    def evaluate(self, u, state, tangent=True):
        f, K, resp = self.inner.evaluate(u, state, tangent)
        return f - self.weight, K, resp


def _incline(mu, slides=None):
    """The block (1 x 0.5, 8 x 4 Q4) on the plane through the origin tilted by THETA, every
    bottom node held; ``slides``: the pusher's positions down the slope, one increment each
    (None: no pusher). Returns (result of the last increment, its system, the pusher's node,
    the slope's unit vector t (uphill), the energy dissipated in the last increment)."""
    c, s = math.cos(THETA), math.sin(THETA)
    mesh = Rectangle(1.0, 0.5, 8, 4)
    mesh.nodes = np.ascontiguousarray(mesh.nodes @ np.array([[c, -s], [s, c]]).T)
    bottom = np.sort(mesh.node_sets["bottom"])
    system = _Weighed(mesh)
    n, t = np.array([-s, c]), np.array([c, s])
    wall = PlaneWall("floor", bottom, 0.0, normal=n)
    wall.friction = {"coulomb": mu}
    j = int(mesh.node_sets["top"][-1])  # the upper corner up the slope
    u0, states, active, res = np.zeros(system.n_dofs), {}, {"floor": bottom}, None
    for slide in slides or [None]:
        # the pusher: the local component 1 of the frame (n, -t) of node j, -t . u_j = slide
        base = (Constraints(np.zeros(0, dtype=np.int64), np.zeros(0)) if slide is None else
                Constraints(np.array([2 * j + 1]), np.array([slide]), {j: normal_frame(n)}))
        res = solve_with_contact(system, u0, system.initial_state(), base, [wall], active,
                                 newton_options=NewtonOptions(force_floor=1e-12,
                                                              length_floor=1e-12),
                                 friction=FrictionStart(u0, {"floor": 0.0}, states))
        if not res.converged:
            return res, system, j, t, None
        u0, states, active = res.u, res.states, res.active
    _, st, w_T, t_T, _ = res.friction["floor"]
    return res, system, j, t, float(-(t_T * w_T)[st != 0].sum())


@pytest.mark.parametrize("mu", [0.5, 1.0])
def test_a_block_on_an_incline_sticks_when_mu_exceeds_tan_theta(mu):
    """mu > tan(20 deg) = 0.364: the block stays (every node sticks, none moved along the
    plane), the wall's tangential force over its normal force is tan(theta) and N = W cos
    (theta): the block's statics, to 1e-9."""
    res, _, _, t, _ = _incline(mu)
    assert res.converged
    nodes, states, w_T, t_T, t_N = res.friction["floor"]
    assert not states.any()
    assert np.abs(res.u.reshape(-1, 2)[nodes] @ t).max() < 1e-12  # held where they touched
    assert t_N.sum() == pytest.approx(W * math.cos(THETA), rel=1e-9)
    assert abs(t_T.sum()) / t_N.sum() == pytest.approx(math.tan(THETA), rel=1e-9)


def test_a_block_on_an_incline_cannot_stay_when_mu_is_below_tan_theta():
    """mu = 0.2 < tan(theta): no static equilibrium exists (W sin(theta) > mu W cos(theta)),
    so the increment cannot converge: the block slides."""
    res, *_ = _incline(0.2)
    assert not res.converged


@pytest.mark.parametrize("mu", [0.1, 0.2, 0.5])
def test_a_block_let_down_the_slope_slips_with_mu_N_and_dissipates_mu_N_times_its_slip(mu):
    """Let down by 1e-4, 1 then 10 (lengths) with the pusher: every contact node slips, the
    tangential force is mu N (1e-9), the pusher takes W (sin(theta) - mu cos(theta)) (> 0,
    holding back, for mu < tan(theta); < 0, pushing, above: 1e-9), and in the sliding
    increment (a rigid translation: the nodal slips agree to 1e-12) friction dissipates
    mu N w, w the slip, to 1e-9."""
    res, system, j, t, work = _incline(mu, [1e-4, 1.0, 10.0])
    assert res.converged
    nodes, states, w_T, t_T, t_N = res.friction["floor"]
    assert np.all(states != 0)
    N = t_N.sum()
    assert N == pytest.approx(W * math.cos(THETA), rel=1e-9)
    assert abs(t_T.sum()) == pytest.approx(mu * N, rel=1e-9)
    pusher = float(t @ res.f_int.reshape(-1, 2)[j])
    assert pusher == pytest.approx(W * (math.sin(THETA) - mu * math.cos(THETA)), rel=1e-9)
    assert np.ptp(w_T) < 1e-12 * abs(w_T).max()
    assert work == pytest.approx(mu * N * abs(w_T.mean()), rel=1e-9)


# -- upsetting a disk -------------------------------------------------------------------------
def _upset(friction, width=1.0, nx=8, ny=4, to=0.9, events="land", tol=None):
    """A disk of radius ``width`` and half-height 1 (R0 = 1) pressed to H = ``to`` between
    walls with ``friction`` (the top wall; the mid-plane is the symmetry plane); returns
    (history of the measures, the model, the driver). tol: Newton's (default 1e-8)."""
    from powdercompact.solver.stepping import StepOptions

    mesh = Rectangle(width, 1.0, nx, ny)
    model = UnitCellModel(mesh, J2(E, NU, SY), walls=("top",), surface="top", axis="left",
                          symmetry="bottom", friction={"top": friction})
    rows = []
    newton = None if tol is None else NewtonOptions(
        tol=tol, force_floor=model.force_floor, length_floor=model.length_floor)
    driver = Driver(model, observers=[lambda inc: rows.append(dict(inc.measures))],
                    stepping=StepOptions(contact_events=events), newton=newton)
    driver.run(Uniaxial(), stop_rule(to_Ez=math.log(to)))
    return rows, model, driver


def _bits(rows):
    """The measures of every row as bytes (nan equals nan, -0.0 differs from 0.0)."""
    return [[(k, np.float64(v).tobytes()) for k, v in sorted(r.items())] for r in rows]


def test_none_leaves_the_frictionless_run_bitwise_unchanged():
    """friction = "none" is the frictionless run, bit for bit (the same increments, forces and
    measures), and writes no friction columns."""
    a, _, da = _upset("none")
    b, model, db = _upset(Friction())
    plain = UnitCellModel(Rectangle(1.0, 1.0, 8, 4), J2(E, NU, SY), walls=("top",),
                          surface="top", axis="left", symmetry="bottom")
    rows = []
    Driver(plain, observers=[lambda inc: rows.append(dict(inc.measures))]).run(
        Uniaxial(), stop_rule(to_Ez=math.log(0.9)))
    assert _bits(a) == _bits(b) == _bits(rows)
    assert da.cell.u.tobytes() == db.cell.u.tobytes() and db.cell.friction == {}
    assert history_columns(("top",), "axisymmetric") == history_columns(
        ("top",), "axisymmetric", friction=())
    assert set(history_columns(("top",), "axisymmetric", friction=("top",))) - set(
        history_columns(("top",), "axisymmetric")) == {"Tz_Fz", "slipz_R0", "Wf_syV0"}


@pytest.mark.parametrize("events", ["land", "implicit"])
def test_mu_zero_is_frictionless_and_a_very_large_mu_is_sticking(events):
    """Coulomb with mu = 0 gives the frictionless history (the wall force of every increment
    to 1e-9 relative; slip rows of coefficient 0), mu = 1e4 the sticking one to 1e-6 (issue
    30; no node's |t_T| / t_N reaches 1e4; measured: identical, both treatments of the contact
    events). Held implicitly, the whole face arrives within the first increment: a node the
    iterate puts into the wall sticks first on the Coulomb wall as on the sticking one (its
    forces there, round-off, had it slip with mu t_N and the stick points differ by 1.3e-5
    R0: 2.7e-5 on the force)."""
    free, _, _ = _upset("none", events=events)
    zero, _, _ = _upset({"coulomb": 0.0}, events=events)
    stuck, _, _ = _upset("sticking", events=events)
    rough, _, _ = _upset({"coulomb": 1e4}, events=events)
    assert len(zero) == len(free) and len(rough) == len(stuck)
    for a, b in zip(zero, free, strict=True):
        assert a["Lz"] == pytest.approx(b["Lz"], rel=1e-9, abs=1e-9 * SY)
        assert a["R_R0"] == pytest.approx(b["R_R0"], rel=1e-9)
    for a, b in zip(rough, stuck, strict=True):
        assert a["Lz"] == pytest.approx(b["Lz"], rel=1e-6, abs=1e-6 * SY)
    assert stuck[-1]["Lz"] > 1.02 * free[-1]["Lz"]  # friction raises the load (measured 1.045x)


def test_a_slipping_face_carries_mu_times_the_normal_force():
    """mu = 0.1 on the disk's top face (every node but the axis one slips once plastic): the
    history's T / F is -mu (the wall holds the outward flow back), to 1e-9 (the slip equations'
    residual: Newton's tolerance, 1e-10 here; measured 4.7e-9 at the default 1e-8); slip
    grows and friction dissipates a positive energy."""
    rows, _, driver = _upset({"coulomb": 0.1}, tol=1e-10)
    late = [r for r in rows if r["H_R0"] < 0.95]
    assert late
    for r in late:
        assert r["Tz_Fz"] == pytest.approx(-0.1, rel=1e-9)
    slips = [r["slipz_R0"] for r in rows]
    assert np.all(np.diff(slips) >= 0) and slips[-1] > 0.01
    assert rows[-1]["Wf_syV0"] > 0


def test_upsetting_a_disk_between_sticking_walls():
    """d / h = 4 (radius 4, half-height 1; 32 x 8 Q4/P0) to 3 % strain. The top face's nodes
    keep their radius (1e-9 R0: each is held where it touched). The mean pressure p = F /
    (pi r^2) lies above the frictionless one and below the slab method's
    p / sigma_y = 1 + d / (3 sqrt(3) h) (Tresca sticking, shear k = sigma_y / sqrt(3) on both
    faces), which is also the upper bound of the homogeneous compression field u_r = r v / (2 h)
    with the interface shearing at k (internal power sigma_y v pi R^2, friction power 2 pi k v
    R^3 / (3 h): the upper-bound theorem; Avitzur 1968, Metal Forming, for the disk): a bound
    the true limit pressure cannot exceed. The slab method overestimates for ignoring the
    non-uniform flow near the faces; measured here p / p_slab = 0.921 (0.945 at 16 x 4, 0.908
    at 64 x 16: the mesh converges from above), bound 0.88."""
    rows, model, driver = _upset("sticking", width=4.0, nx=32, ny=8, to=0.97)
    free, _, _ = _upset("none", width=4.0, nx=32, ny=8, to=0.97)
    top = model.mesh.node_sets["top"]
    moved = driver.cell.u.reshape(-1, 2)[top, 0]
    assert np.abs(moved).max() <= 1e-9
    h, d = 2.0 * rows[-1]["H_R0"], 2.0 * 4.0
    p, p_free = rows[-1]["Lz"] / (math.pi * 16.0), free[-1]["Lz"] / (math.pi * 16.0)
    slab = SY * (1.0 + d / (3.0 * math.sqrt(3.0) * h))
    assert p_free < p <= slab
    assert p >= 0.88 * slab


# -- the scene key ------------------------------------------------------------------------------
def _problems(top, kind="uniaxial", **extra):
    try:
        Scene.model_validate({"load": {"stage": [{"kind": kind, "to_Ez": -0.1}]},
                              "walls": {"top": top}, **extra})
    except SceneError as exc:
        return exc.problems
    return []


ALLOWED = '"none", "sticking" or {coulomb = mu} with 0 <= mu <= 1e6'


def test_the_friction_key_tells_what_is_wrong_and_what_is_allowed():
    assert _problems({"friction": "stick"}) == [
        f"[walls.top] friction: unknown 'stick'; allowed: {ALLOWED}"]
    assert _problems({"friction": {"coulomb": -0.1}}) == [
        "[walls.top] friction: coulomb = -0.1: the coefficient mu must be a number with "
        "0 <= mu <= 1e6"]
    assert _problems({"friction": {"mu": 0.3}}) == [
        "[walls.top] friction: a friction table takes the one key coulomb (got mu); "
        f"allowed: {ALLOWED}"]
    assert _problems({"friction": "coulomb"}) == [
        '[walls.top] friction: "coulomb" needs its coefficient: write {coulomb = mu}; '
        f"allowed: {ALLOWED}"]
    assert _problems({"friction": {"coulomb": True}}) == [
        f"[walls.top] friction: coulomb must be a number (the coefficient mu), got True; "
        f"allowed: {ALLOWED}"]
    # curved walls take it in the sections (tests/test_curved_wall_friction.py)
    assert _problems({"shape": "sphere", "radius": 2.0, "friction": "sticking"}) == []
    assert _problems({"shape": "cylinder", "radius": 2.0, "friction": {"coulomb": 0.3}},
                     geometry={"kind": "cylinder", "section": "plane_strain"}) == []
    assert _problems({"friction": "none"}, output={"fields": ["slip"]}) == [
        "[output] fields: 'slip' is a field of walls with friction; no wall of this scene has "
        'one ([walls.<label>] friction = "sticking" or {coulomb = mu})']


def test_every_wall_shape_takes_friction_and_none_is_not_written():
    """The key is ContactWall's: a wall class that declares nothing of it (here a sphere and
    a plane) has it, "none" by default, curved or not, and a plane of the 3D cell too (its
    refusals, the lattice planes that turn: tests/test_friction_3d.py); a scene writes friction
    only when it is not "none" (its run.json as before the key)."""
    plane = PlaneWall("w", np.zeros(0, dtype=np.int64), 1.0)
    assert plane.friction == Friction() and not plane.friction.active
    plane.friction = {"coulomb": 0.25}
    assert plane.friction == Friction("coulomb", 0.25)
    sphere = SphereWall("s", np.zeros(0, dtype=np.int64), 1.0, radius=1.0)
    assert sphere.friction == Friction()
    sphere.friction = "sticking"
    assert sphere.friction == Friction("sticking")
    cube = PlaneWall("x", np.zeros(0, dtype=np.int64), 1.0, normal=(-1.0, 0.0, 0.0))
    cube.friction = "sticking"
    assert cube.friction == Friction("sticking")
    sc = Scene.model_validate({"load": {"stage": [{"kind": "uniaxial", "to_Ez": -0.1}]},
                               "walls": {"top": {"friction": "none"}}})
    assert sc.to_dict()["walls"]["top"] == {"shape": "plane"} and sc.wall_friction() == {}
    sc = Scene.model_validate({"load": {"stage": [{"kind": "uniaxial", "to_Ez": -0.1}]},
                               "walls": {"top": {"friction": {"coulomb": 0.3}}}})
    assert sc.to_dict()["walls"]["top"]["friction"] == {"coulomb": 0.3}
    assert sc.output.fields[-2:] == ["slip", "tangential_traction"]


# -- the linear solver --------------------------------------------------------------------------
def test_the_slip_equations_go_to_superlu_and_the_frictionless_path_never_does(monkeypatch):
    """A slipping wall's system is unsymmetric: solved by SuperLU at once (one factorisation
    each, no LDL^T attempt); a frictionless run never calls the unsymmetric solve."""
    calls = []
    real = linear.SymmetricLDL.solve_unsymmetric

    def counted(self, K, b):
        calls.append(abs(K - K.T).max())
        return real(self, K, b)

    monkeypatch.setattr(linear.SymmetricLDL, "solve_unsymmetric", counted)
    _upset("none", to=0.95)
    assert calls == []
    _, _, driver = _upset({"coulomb": 0.1}, to=0.95)
    assert calls and max(calls) > 0  # unsymmetric indeed
    assert driver.solver.stats["fallback"] >= len(calls)


# -- restart ------------------------------------------------------------------------------------
SCENE = """[geometry]
kind = "rectangle"
section = "axisymmetric"
width = 1.0
height = 1.0
[mesh]
nx = 4
ny = 4
[walls.top]
friction = {coulomb = 0.3}
[output]
checkpoint_every = 3
[[load.stage]]
kind = "uniaxial"
to_Ez = -0.1
"""


def test_a_restart_keeps_the_slip_history_byte_for_byte(tmp_path):
    """Killed after 10 increments (restart checkpoint at step 9) and resumed: the history (its
    friction columns included) and the last checkpoint's slip history are the straight run's,
    byte for byte."""
    from test_resume import interrupted_copy

    scene = tmp_path / "scene.toml"
    scene.write_text(SCENE)
    out = tmp_path / "straight"
    assert main(["run", str(scene), "--out", str(out), "--quiet"]) == 0
    history = (out / "history.csv").read_bytes()
    assert b"Tz_Fz" in history.splitlines()[0]
    killed = interrupted_copy((scene, out, history), tmp_path / "k", 10)
    ck = load_checkpoint(killed / RESTART_NAME)
    assert ck.cell.step == 9 and set(ck.cell.friction) == {
        "top.state", "top.slip", "top.dissipation"}
    assert ck.cell.friction["top.slip"].max() > 0
    assert main(["run", str(scene), "--out", str(killed), "--quiet", "--resume"]) == 0
    assert (killed / "history.csv").read_bytes() == history
    a, b = (load_checkpoint(d / RESTART_NAME).cell.friction for d in (out, killed))
    assert a.keys() == b.keys()
    for k in a:
        assert a[k].dtype == b[k].dtype and a[k].tobytes() == b[k].tobytes(), k


def test_a_node_stuck_to_a_wall_that_moves_obliquely_moves_with_it():
    """A plane tilted by 30 degrees retreating vertically (direction (0, -1), not its normal),
    moved from s0 = 0.2 to s = 0.5: a sticking node's tangential condition is t . u = t . u0 +
    (s - s0) t . d in its frame (n, t), so it moves with the wall; its normal one n . u = -g
    (exact: both conditions are linear)."""
    from powdercompact.solver.active_set import contact_constraints

    n = np.array([-math.sin(math.radians(30)), math.cos(math.radians(30))])
    d = np.array([0.0, -1.0])
    X = np.array([0.2 * d + 0.3 * np.array([n[1], -n[0]]), [2.0, 2.0]])  # node 0 on the plane
    wall = PlaneWall("w", np.array([0]), 0.2, normal=n, direction=d)
    assert abs(wall.gap(X[:1])[0]) < 1e-15
    wall.friction = "sticking"
    u0 = np.array([0.01, -0.02, 0.0, 0.0])
    start = FrictionStart(u0, {"w": 0.2})
    wall.position = 0.5
    base = Constraints(np.zeros(0, dtype=np.int64), np.zeros(0))
    cons = contact_constraints(base, [wall], {"w": np.array([0])}, X, u0,
                               friction=(start, {"w": np.zeros(1, dtype=np.int8)}))
    frame = cons.frames[0]
    assert np.allclose(frame, normal_frame(n), rtol=0, atol=0)
    assert cons.dofs.tolist() == [0, 1] and cons.slip is None
    assert cons.values[0] == pytest.approx(-wall.gap(X[:1])[0], abs=1e-15)
    assert cons.values[1] == pytest.approx(frame[1] @ u0[:2] + 0.3 * (frame[1] @ d), abs=1e-15)


def test_the_vtk_fields_of_friction():
    """With friction a frame carries ``slip`` (each node's accumulated slip: the history's
    per-candidate sums, exactly) and ``tangential_traction`` (the held nodes' t_T over their
    tributary areas; 0 off contact, < 0 on the top face: the wall holds the outward flow
    back); a frame's default fields are the frictionless seven."""
    from powdercompact.observers.fields import DEFAULT_FIELDS, FIELDS, frame_fields

    assert DEFAULT_FIELDS == ("displacement", "contact_status", "contact_pressure", "stress",
                              "von_mises", "pressure", "eff_plastic_strain")
    incs = []
    mesh = Rectangle(1.0, 1.0, 8, 4)
    model = UnitCellModel(mesh, J2(E, NU, SY), walls=("top",), surface="top", axis="left",
                          symmetry="bottom", friction={"top": {"coulomb": 0.1}})
    Driver(model, observers=[incs.append]).run(Uniaxial(), stop_rule(to_Ez=math.log(0.9)))
    point, _ = frame_fields(incs[-1], FIELDS)
    wall = model.walls["top"]
    assert np.array_equal(point["slip"][wall.candidates], incs[-1].cell.friction["top.slip"])
    held = incs[-1].cell.active["top"]
    off = np.setdiff1d(np.arange(len(mesh.nodes)), held)
    assert not point["tangential_traction"][off].any()
    inner = held[mesh.nodes[held, 0] > 0]
    assert np.all(point["tangential_traction"][inner] < 0)
    # a slipping node's traction is mu times its contact pressure, both over the same area, to
    # the Newton tolerance 1e-8 (the slip equation holds to the residual; measured 4.8e-9)
    nodes, states, _, _, _ = incs[-1].friction["top"]
    slipping = nodes[states != STICK]
    assert len(slipping) >= 4
    np.testing.assert_allclose(point["tangential_traction"][slipping],
                               -0.1 * frame_fields(incs[-1])[0]["contact_pressure"][slipping],
                               rtol=1e-8)


def test_an_isostatic_precompact_between_sticking_walls_unloads_and_yields_as_frictionless():
    """Level-2 sphere (Q4/P0, contact events held implicitly), isostatic to density 0.8 between
    sticking walls, unloaded to zero load (a node released at the contact edge touches again
    where it is, not at the stick point it had: the loop of runs settles; before, the node
    went in and out of contact 30 times) and re-loaded isostatically: the re-loading yield
    pressure (mean stress at 0.002 offset, the paper's section 4.4) against the frictionless
    precompact's. Fleck, Kuhn and McMeeking (1992, J. Mech. Phys. Solids 40, 1139) take the
    contacts to move affinely: under hydrostatic straining the relative motion of two
    particles is along their line of centres, no contact slips, and sticking and
    frictionless contacts give the same yield pressure (ratio 1). The unit cell adds the
    friction inside each contact patch (the wall holds the patch's outward flow): measured
    ratio 0.980 at level 2 (sticking / frictionless yield Sm 0.5870 / 0.5988); bound 5 %."""
    from powdercompact.loadpaths import Isostatic, Unload
    from powdercompact.mesh import QuarterDisk
    from powdercompact.solver.stepping import StepOptions
    from powdercompact.studies.yield_point import yield_point

    pressures = {}
    for friction in ("none", "sticking"):
        model = UnitCellModel(QuarterDisk(level=2), J2(E, NU, SY),
                              friction={"top": friction, "lateral": friction})
        rows = []
        driver = Driver(model, observers=[lambda inc, rows=rows: rows.append(dict(
            inc.measures))], stepping=StepOptions(contact_events="implicit", max=2e-3))
        driver.run(Isostatic(), stop_rule(to_density=0.8))
        driver.run(Unload(), None)
        unloaded, n0 = dict(rows[-1]), len(rows)
        assert abs(unloaded["Sm_sy"]) < 1e-6
        driver.run(Isostatic(), stop_rule(to_Ez=unloaded["Ez"] - 0.008))
        reload = {k: np.array([r[k] for r in rows[n0:]])
                  for k in ("Er", "Ez", "Sr_sy", "Sz_sy", "Sm_sy")}
        start = (unloaded["Er"], unloaded["Ez"], unloaded["Sr_sy"], unloaded["Sz_sy"])
        pressures[friction] = yield_point(reload, start=start, stress="Sm_sy").stress
    assert pressures["sticking"] / pressures["none"] == pytest.approx(1.0, abs=0.05)


def test_the_holds_are_met_at_convergence_when_a_new_set_comes_with_a_shortened_step(
        monkeypatch):
    """Level-2 sphere between sticking walls (contact events held implicitly), isostatic to
    density 0.8 and unloaded: every converged Newton run meets every held component (normal
    holds and stick points) to round-off, 1e-12 R0 (NewtonResult.held_error). A correction
    that changes the set moves the constrained components to their new targets; the line
    search shortened that part too and nothing imposed a linear condition again, so stuck
    nodes stayed up to 0.016 R0 off their stick points in this unload (measured before
    solver.newton._step took that part whole)."""
    from powdercompact.loadpaths import Isostatic, Unload
    from powdercompact.mesh import QuarterDisk
    from powdercompact.solver import active_set
    from powdercompact.solver.stepping import StepOptions

    errors, newton = [], active_set.newton

    def recorded(*args, **kwargs):
        res = newton(*args, **kwargs)
        if res.converged:
            errors.append(res.held_error)
        return res

    monkeypatch.setattr(active_set, "newton", recorded)
    model = UnitCellModel(QuarterDisk(level=2), J2(E, NU, SY),
                          friction={"top": "sticking", "lateral": "sticking"})
    driver = Driver(model, stepping=StepOptions(contact_events="implicit"))
    driver.run(Isostatic(), stop_rule(to_density=0.8))
    driver.run(Unload(), None)
    assert len(errors) > 20 and max(errors) <= 1e-12


@pytest.mark.parametrize("events", ["land", "implicit"])
def test_a_closed_die_precompact_with_coulomb_contacts_unloads_and_reloads(events):
    """Level-2 sphere, mu = 0.3 at both contacts: closed die to density 0.85, unloaded to zero
    load (every wall load below 1e-6 of its peak: solver/wall_control.py) and re-loaded to 0.86
    with no cut-back. The unload reverses the slip, so stick and slip flipped from one Newton
    correction to the next and the first unloading step did not converge in 25 iterations;
    past FRICTION_CORRECTIONS corrections the states are kept for the run (measured: 0
    cut-backs, both treatments of the contact events). The friction history only grows."""
    from powdercompact.loadpaths import ClosedDie, Unload
    from powdercompact.mesh import QuarterDisk
    from powdercompact.solver.stepping import StepOptions

    model = UnitCellModel(QuarterDisk(level=2), J2(E, NU, SY),
                          friction={"top": {"coulomb": 0.3}, "lateral": {"coulomb": 0.3}})
    rows = []
    driver = Driver(model, observers=[lambda inc: rows.append(dict(inc.measures))],
                    stepping=StepOptions(contact_events=events))
    driver.run(ClosedDie(), stop_rule(to_density=0.85))
    peak = rows[-1]["Sz_sy"]
    driver.run(Unload(), None)
    assert abs(rows[-1]["Sz_sy"]) <= 1e-6 * peak and abs(rows[-1]["Sr_sy"]) <= 1e-6 * peak
    driver.run(ClosedDie(), stop_rule(to_density=0.86))
    assert driver.cutbacks == 0 and rows[-1]["density"] == pytest.approx(0.86, abs=1e-9)
    work = [r["Wf_syV0"] for r in rows]
    assert np.all(np.diff(work) >= -1e-15) and work[-1] > 0

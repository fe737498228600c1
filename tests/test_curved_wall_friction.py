"""Friction on curved walls (docs/theory.md section 8, "Friction at the walls"; issue 30).

A rigid indenter of radius 2 (a sphere in axisymmetry, a cylinder in plane strain) pressed
into a block 1 x 1 (16 x 8 Q4/P0, E = 1000, nu = 0.3, finite strain; the unit cell's top wall,
its leading point at H, driven uniaxially; rollers on the axis and the mid-plane):

- sticking: every node held at two successive increments keeps its position relative to the
  indenter's centre to 1e-9 R (measured 4e-16); its t_T and t_N are the reaction along the
  wall's tangent and normal at the node (1e-12 of the largest); the tangential force is
  whatever equilibrium needs (no bound): a Coulomb wall with mu twice the largest |t_T| / t_N
  the sticking run mobilises (0.26, 0.27 measured) gives the sticking history identically;
- Coulomb mu = 0.1 (Newton's tolerance 1e-10): every slipping node carries |t_T| = mu t_N to
  1e-9 of the wall force (Newton's residual; measured 5e-11 sphere, 4e-11 cylinder), against
  its slip (t_T w_T < 0), and the dissipation is sum mu t_N |w_T| over the increments and
  slipping nodes to 1e-9 (measured 6e-12, 2e-10);
- a node stuck at a point inside a cylinder that has moved on since ends at the wall's point
  it touched (the point's radial projection onto the wall, moved with it) to 1e-12 rho;
- mu = 0 gives the frictionless history to 1e-9 (measured 1e-14), events landed or implicit;
- a restart keeps the slip history of a sphere with friction byte for byte;
- a top cylinder of radius 1e6 with friction gives the plane's friction history (1e-4), and a
  curved lateral wall tells its tangential force along +z, as the plane lateral does.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from powdercompact.assembly.system import MechanicalSystem
from powdercompact.cells.model_2d import UnitCellModel
from powdercompact.cli import main
from powdercompact.contact import CylinderWall, SphereWall
from powdercompact.driver import Driver
from powdercompact.loadpaths import Uniaxial, stop_rule
from powdercompact.materials import J2, LinearElastic
from powdercompact.mesh.rectangle import Rectangle
from powdercompact.observers.checkpoint import RESTART_NAME, load_checkpoint
from powdercompact.solver.active_set import solve_with_contact
from powdercompact.solver.constraints import Constraints
from powdercompact.solver.friction import STICK, FrictionStart
from powdercompact.solver.newton import NewtonOptions
from powdercompact.solver.stepping import StepOptions

RADIUS = 2.0  # the indenter's, R0 = 1
SHAPES = {"sphere": (SphereWall, "axisymmetric"), "cylinder": (CylinderWall, "plane_strain")}


def _indent(friction, shape="sphere", to=0.95, events="land", tol=None, plastic=False):
    """The block pressed to H = ``to`` by the indenter with ``friction``; returns (one record
    per increment: measures, u, held nodes, the indenter's centre, the increment's friction
    and the slip history; the model)."""
    cls, section = SHAPES[shape]
    material = J2(1000.0, 0.3, 1.0) if plastic else LinearElastic(1000.0, 0.3)
    model = UnitCellModel(Rectangle(1.0, 1.0, 16, 8), material, section=section,
                          walls=("top",), surface="top", axis="left", symmetry="bottom",
                          shapes={"top": (cls, {"radius": RADIUS})}, friction={"top": friction})
    wall, rows = model.walls["top"], []

    def record(inc):
        rows.append({"measures": dict(inc.measures), "u": inc.cell.u.copy(),
                     "held": inc.cell.active["top"].copy(), "centre": wall.centre().copy(),
                     "f_int": inc.f_int, "friction": inc.friction,
                     "history": {k: np.array(v) for k, v in inc.cell.friction.items()}})

    newton = None if tol is None else NewtonOptions(
        tol=tol, force_floor=model.force_floor, length_floor=model.length_floor)
    Driver(model, observers=[record], stepping=StepOptions(contact_events=events),
           newton=newton).run(Uniaxial(), stop_rule(to_Ez=math.log(to)))
    return rows, model


def _held(rows):
    """The rows whose increment held nodes on the wall, with (nodes, states, w_T, t_T, t_N)."""
    return [(r, r["friction"]["top"]) for r in rows
            if r["friction"] and len(r["friction"].get("top", ((),))[0])]


def _bits(rows):
    """The measures of every row as bytes (nan equals nan)."""
    return [[(k, np.float64(v).tobytes()) for k, v in sorted(r["measures"].items())]
            for r in rows]


@pytest.mark.parametrize("shape", list(SHAPES))
def test_a_sticking_indenter_holds_every_node_where_it_touched(shape):
    rows, model = _indent("sticking", shape)
    X = model.mesh.nodes
    drift, kept = [], 0
    for a, b in zip(rows, rows[1:], strict=False):
        both = np.intersect1d(a["held"], b["held"])
        rel = [X[both] + r["u"].reshape(-1, 2)[both] - r["centre"] for r in (a, b)]
        drift.append(np.abs(rel[1] - rel[0]).max(initial=0.0))
        kept += len(both)
    assert kept > 20  # node-increments held on from the one before (measured 44, 40)
    assert max(drift) <= 1e-9 * RADIUS
    ratios = []
    for r, (nodes, states, _, t_T, t_N) in _held(rows):
        assert not states.any()
        x = X[nodes] + r["u"].reshape(-1, 2)[nodes]
        n = (x - r["centre"]) / np.linalg.norm(x - r["centre"], axis=1)[:, None]
        f = r["f_int"].reshape(-1, 2)[nodes]
        scale = 1e-12 * np.abs(f).max()
        assert np.abs(t_T - (f[:, 1] * n[:, 0] - f[:, 0] * n[:, 1])).max() <= scale
        assert np.abs(t_N - np.einsum("ij,ij->i", n, f)).max() <= scale
        pushed = t_N > 1e-6 * t_N.sum()  # a node that has just touched carries round-off
        ratios.append(float((np.abs(t_T[pushed]) / t_N[pushed]).max(initial=0.0)))
    assert 0.1 < max(ratios) < 1.0  # friction mobilised: more than the Coulomb case's mu
    rough, _ = _indent({"coulomb": 2.0 * max(ratios)}, shape)
    assert _bits(rough) == _bits(rows)
    assert all(not r["history"]["top.slip"].any() for r in rough)


def test_a_stuck_node_goes_to_the_point_of_the_wall_it_touched_and_moves_with_it():
    """A block 1 x 0.5 (16 x 4 Q4, elastic, plane strain, its base fixed) whose top nodes
    within 0.2 of x = 0 stuck, inside the cylinder (radius 2, leading point at s0 = 0.49, 0.01
    below the top face), at the committed state u = 0; the cylinder then moved to s = 0.47.
    Each stays at the point of the rigid wall it touched: the radial projection of its stick
    point x0 onto the wall at s0, moved with the wall, c(s) + rho (x0 - c(s0)) / |x0 - c(s0)|
    (geometry: exact), to 1e-12 rho (measured 2e-16; without the re-linearisation of the stuck
    components along the frames' turning tangent, 1.3e-8)."""
    mesh = Rectangle(1.0, 0.5, 16, 4)
    system = MechanicalSystem(mesh, LinearElastic(1000.0, 0.3), section="plane_strain",
                              strain="finite")
    X, top, bottom = mesh.nodes, np.sort(mesh.node_sets["top"]), mesh.node_sets["bottom"]
    base = Constraints(np.sort(np.concatenate([2 * bottom, 2 * bottom + 1])),
                       np.zeros(2 * len(bottom)))
    s0, rho = 0.49, 2.0
    wall = CylinderWall.facing("w", top, 0.47, (0.0, -1.0), radius=rho)
    wall.friction = "sticking"
    stuck = top[wall.gap(X[top], s0) < 0]
    assert len(stuck) == 4
    u0 = np.zeros(system.n_dofs)
    res = solve_with_contact(system, u0, system.initial_state(), base, [wall], {"w": stuck},
                             newton_options=NewtonOptions(),
                             friction=FrictionStart(u0, {"w": s0}, {}))
    assert res.converged and np.isin(stuck, res.active["w"]).all()
    r0 = X[stuck] - wall.centre(s0)
    target = wall.centre() + rho * r0 / np.linalg.norm(r0, axis=1)[:, None]
    x = X[stuck] + res.u.reshape(-1, 2)[stuck]
    assert np.abs(x - target).max() <= 1e-12 * rho


@pytest.mark.parametrize("shape", list(SHAPES))
def test_a_slipping_node_on_a_curved_wall_carries_mu_t_N_and_dissipates_it(shape):
    mu = 0.1
    rows, _ = _indent({"coulomb": mu}, shape, tol=1e-10, plastic=True)
    slipped, work = 0, 0.0
    for _, (_, states, w_T, t_T, t_N) in _held(rows):
        s = states != STICK
        slipped += int(s.sum())
        assert np.abs(np.abs(t_T[s]) - mu * t_N[s]).max(initial=0.0) <= 1e-9 * t_N.sum()
        assert np.all(t_T[s] * w_T[s] < 0.0)  # the force opposes the slip
        work += float((mu * t_N[s] * np.abs(w_T[s])).sum())
    assert slipped >= 20  # measured 54 (sphere), 23 (cylinder) node-increments
    dissipated = float(rows[-1]["history"]["top.dissipation"])
    assert dissipated > 0 and dissipated == pytest.approx(work, rel=1e-9)
    assert rows[-1]["history"]["top.slip"].max() > 0


@pytest.mark.parametrize("events", ["land", "implicit"])
@pytest.mark.parametrize("shape", list(SHAPES))
def test_mu_zero_on_a_curved_wall_is_frictionless(shape, events):
    free, _ = _indent("none", shape, events=events)
    zero, _ = _indent({"coulomb": 0.0}, shape, events=events)
    assert len(zero) == len(free)
    for a, b in zip(zero, free, strict=True):
        assert a["measures"]["Lz"] == pytest.approx(b["measures"]["Lz"], rel=1e-9)
        assert a["measures"]["R_R0"] == pytest.approx(b["measures"]["R_R0"], rel=1e-9)


SCENE = """[geometry]
kind = "rectangle"
section = "axisymmetric"
width = 1.0
height = 1.0
[mesh]
nx = 8
ny = 4
[material]
model = "j2"
[walls.top]
shape = "sphere"
radius = 2.0
friction = {coulomb = 0.1}
[output]
checkpoint_every = 3
[[load.stage]]
kind = "uniaxial"
to_Ez = -0.1
"""


def test_a_restart_keeps_the_slip_history_on_a_sphere_byte_for_byte(tmp_path):
    """Killed after 10 increments (checkpoint at step 9) and resumed: the history and the last
    checkpoint's slip history are the straight run's, byte for byte."""
    from test_resume import interrupted_copy

    scene = tmp_path / "scene.toml"
    scene.write_text(SCENE)
    out = tmp_path / "straight"
    assert main(["run", str(scene), "--out", str(out), "--quiet"]) == 0
    history = (out / "history.csv").read_bytes()
    assert b"Tz_Fz" in history.splitlines()[0]
    killed = interrupted_copy((scene, out, history), tmp_path / "k", 10)
    ck = load_checkpoint(killed / RESTART_NAME)
    assert ck.cell.step == 9 and ck.cell.friction["top.slip"].max() > 0
    assert main(["run", str(scene), "--out", str(killed), "--quiet", "--resume"]) == 0
    assert (killed / "history.csv").read_bytes() == history
    a, b = (load_checkpoint(d / RESTART_NAME).cell.friction for d in (out, killed))
    assert a.keys() == b.keys() == {"top.state", "top.slip", "top.dissipation"}
    for k in a:
        assert a[k].dtype == b[k].dtype and a[k].tobytes() == b[k].tobytes(), k


# a J2 cylinder (level 1, plane strain) in a closed die with Coulomb mu = 0.3 at both walls
DIE = """\
[geometry]
kind = "cylinder"
section = "plane_strain"
[mesh]
level = 1
surface_refinement = 1
[stepping]
contact_events = "land"
[material]
model = "j2"
[walls.lateral]
friction = {coulomb = 0.3}
[walls.top]
friction = {coulomb = 0.3}
%s
[[load.stage]]
kind = "closed_die"
to_Ez = -0.15
"""
FRICTION_COLUMNS = ("Tz_Fz", "Tr_Fr", "Sz_sy", "slipz_R0", "slipr_R0", "Wf_syV0")


def test_a_cylinder_of_radius_1e6_with_friction_gives_the_plane_s_history():
    """A top cylinder of radius 1e6 R0 in place of the plane (friction at both walls): every
    row's friction measures and load are the plane's to 1e-4 of the column's largest value
    (its cap above the plane is R^2 / (2 rho) = 5e-7 R0 at the cell's edge; the loads of the
    frictionless walls agree to 1e-4, tests/test_curved_wall_cell.py; measured 3e-5, the slips)."""
    import tomllib

    from powdercompact.runner import run_scene
    from powdercompact.scene import Scene

    runs = [run_scene(Scene.model_validate(tomllib.loads(DIE % top)))
            for top in ("", 'shape = "cylinder"\nradius = 1e6')]
    assert all(h.status == "completed" for h in runs) and len(runs[0]) == len(runs[1])
    for key in FRICTION_COLUMNS:
        a, b = (np.asarray(h[key], dtype=float) for h in runs)
        ok = np.isfinite(a)
        assert np.array_equal(ok, np.isfinite(b)), key
        assert np.abs(a[ok] - b[ok]).max() <= 1e-4 * np.abs(a[ok]).max(), key


def test_a_curved_lateral_wall_tells_its_tangential_force_along_plus_z():
    """A lateral cylinder (radius 3, plane strain, sticking) in a closed die: its frame's
    tangent, the normal turned by +90 degrees, points along -z, but t_T is told along +z as on
    the plane lateral wall (docs/scene.md, Tr_Fr): the reaction along +-(-n_z, n_r) whose z
    component is positive, n the wall's normal at the node, to 1e-12 of the largest."""
    from powdercompact.loadpaths import ClosedDie
    from powdercompact.mesh import QuarterDisk

    model = UnitCellModel(QuarterDisk(level=1), J2(1000.0, 0.3, 1.0), section="plane_strain",
                          shapes={"lateral": (CylinderWall, {"radius": 3.0})},
                          friction={"lateral": "sticking"})
    wall, seen = model.walls["lateral"], []

    def check(inc):
        nodes, _, _, t_T, _ = inc.friction["lateral"]
        if not len(nodes):
            return
        x = model.mesh.nodes[nodes] + inc.cell.u.reshape(-1, 2)[nodes]
        n = (x - wall.centre()) / np.linalg.norm(x - wall.centre(), axis=1)[:, None]
        t = np.stack([-n[:, 1], n[:, 0]], axis=1)
        t *= np.where(t[:, 1] < 0.0, -1.0, 1.0)[:, None]
        f = inc.f_int.reshape(-1, 2)[nodes]
        assert np.abs(t_T - np.einsum("ij,ij->i", t, f)).max() <= 1e-12 * np.abs(f).max()
        seen.append(len(nodes))

    Driver(model, observers=[check]).run(ClosedDie(), stop_rule(to_Ez=-0.2))
    assert sum(seen) >= 10  # node-increments held (measured 25)

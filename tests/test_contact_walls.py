"""The ContactWall protocol on walls other than the unit cell's: a tilted plane and Hertz contact.

Every case runs through solver.active_set.solve_with_contact and solver.newton, the code path
of the unit cell's walls (only the wall object differs).

- A block compressed by a plane whose normal is turned by 30 degrees (its supports in the same
  rotated frames) gives the axis-aligned answer rotated, to 1e-9 of the largest displacement.
- A rigid sphere indenting a large elastic block (axisymmetric, small strain) and a rigid
  cylinder indenting one in plane strain: contact radius / half-width and the centre pressure
  against Hertz (Johnson 1985, Contact Mechanics, eqs. 4.22-4.23 for the point contact, 4.45 for
  the line contact; docs/theory.md section 8) within 2 % over a range of loads. The force is
  compared through a(F) and p0(F), which are local and closed-form; the indentation of a finite
  block is not (it depends on the block's size, logarithmically for the line contact). The
  VTK frames' contact_pressure field (observers/fields.py) follows Hertz's p0 sqrt(1 - r^2/a^2).
"""

from types import SimpleNamespace

import numpy as np
import pytest

from powdercompact.assembly.system import MechanicalSystem
from powdercompact.cells.measures_2d import contact_extent
from powdercompact.contact import CylinderWall, PlaneWall, SphereWall, flat_wall
from powdercompact.materials import J2, LinearElastic
from powdercompact.mesh import Rectangle
from powdercompact.mesh.meshio_io import MeshFile
from powdercompact.mesh.rectangle import grid_mesh
from powdercompact.observers.fields import contact_pressure, tributary_areas
from powdercompact.solver.active_set import solve_with_contact
from powdercompact.solver.constraints import Constraints
from powdercompact.solver.newton import NewtonOptions

# the floors of UnitCellModel (1e-5 E R0^2, 1e-6 R0) for E = 1000, R0 = 1
OPTIONS = NewtonOptions(tol=1e-10, force_floor=1e-2, length_floor=1e-6)


def _run(system, base, walls, positions):
    """Converge the walls at each set of positions in turn; returns the last result."""
    u = np.zeros(system.n_dofs)
    state = system.initial_state()
    active = {w.label: np.zeros(0, dtype=np.int64) for w in walls}
    start = None
    for pos in positions:
        for w, p in zip(walls, pos, strict=True):
            w.position = p
        res = solve_with_contact(system, u, state, base, walls, active, newton_options=OPTIONS,
                                 start=start)
        assert res.converged, res.message
        u, state, active, start = res.u, res.state, res.active, (res.f_int, res.K)
    return res


# -- a tilted plane ---------------------------------------------------------------------------
def _block(angle):
    """A distorted 4 x 3 plane-strain J2 block [0, 1] x [0, 1] turned by ``angle``, on rollers
    at its left and bottom sides (in frames turned with it), under a plane wall on its top."""
    rect = Rectangle(1.0, 1.0, 4, 3, "Q4", distortion=0.25, seed=3)
    c, s = np.cos(angle), np.sin(angle)
    Q = np.array([[c, -s], [s, c]])
    mesh = MeshFile(rect.nodes @ Q.T, rect.cells, "Q4", rect.node_sets)
    system = MechanicalSystem(mesh, J2(1000.0, 0.3, 1.0), section="plane_strain",
                              strain="finite", pressure="P0")
    left, bottom = rect.node_sets["left"], rect.node_sets["bottom"]
    dofs = np.unique(np.concatenate([2 * left, 2 * bottom + 1]))
    frames = {} if angle == 0 else {int(i): Q.T for i in np.union1d(left, bottom)}
    base = Constraints(dofs, np.zeros(len(dofs)), frames)
    top = rect.node_sets["top"]
    wall = (flat_wall("top", top, 1.0, "z") if angle == 0
            else PlaneWall("top", top, 1.0, normal=Q @ [0.0, -1.0]))
    return system, base, wall, Q


def test_a_tilted_plane_gives_the_aligned_answer_rotated():
    """Compressed plastically to 4 % in four steps; displacements agree with Q u_aligned to
    1e-9 of the largest, and the wall load to 1e-9 relative (measured: 5e-15 and 4e-14)."""
    steps = [(1.0 - e,) for e in (0.005, 0.01, 0.02, 0.04)]
    sys0, base0, wall0, _ = _block(0.0)
    ref = _run(sys0, base0, [wall0], steps)
    sys1, base1, wall1, Q = _block(np.radians(30.0))
    res = _run(sys1, base1, [wall1], steps)
    u0, u1 = ref.u.reshape(-1, 2), res.u.reshape(-1, 2)
    scale = np.abs(u0).max()
    assert np.abs(u1 - u0 @ Q.T).max() <= 1e-9 * scale
    x0, x1 = sys0.mesh.nodes + u0, sys1.mesh.nodes + u1
    L0 = wall0.normal_forces(ref.f_int, ref.active["top"], x0).sum()
    L1 = wall1.normal_forces(res.f_int, res.active["top"], x1).sum()
    assert L0 > 0 and abs(L1 / L0 - 1) <= 1e-9
    assert np.array_equal(ref.active["top"], res.active["top"])


# -- Hertz ------------------------------------------------------------------------------------
E, NU = 1000.0, 0.3
E_STAR = E / (1 - NU**2)  # a rigid indenter on an elastic body (Johnson 1985, eq. 4.3)
RHO = 1.0  # indenter radius; the block is [0, 1] x [0, 1]


def _grid(fine=0.08, cells=40, growth=1.25):
    """Coordinates in [0, 1]: ``cells`` equal cells over [0, fine] (every contact stays
    inside it), then cells growing by ``growth`` to 1."""
    h = fine / cells
    t = list(np.linspace(0.0, fine, cells + 1))
    while t[-1] < 1.0:
        h *= growth
        t.append(t[-1] + h)
    t = np.array(t)
    t[cells:] = fine + (t[cells:] - fine) * (1.0 - fine) / (t[-1] - fine)  # end on 1
    return t


def _graded_block(section, t=None):
    """The block [0, 1]^2 (Q4) on the grid t (default :func:`_grid`) in both directions, fine
    near the contact corner (0, 1); rollers on the axis / symmetry plane r = 0 and on the base
    z = 0. The candidate surface is the top, ordered from r = 0 outwards."""
    t = _grid() if t is None else t
    X = np.stack(np.meshgrid(t, 1.0 - t[::-1], indexing="ij"), axis=-1)  # (Ni, Nj, 2)
    nodes, cells, ids = grid_mesh(X, "Q4")
    sets = {"left": ids[0, :], "bottom": ids[:, 0], "top": ids[:, -1], "right": ids[-1, :]}
    mesh = MeshFile(nodes, cells, "Q4", sets)
    system = MechanicalSystem(mesh, LinearElastic(E, NU), section=section, strain="small",
                              pressure="none")
    dofs = np.unique(np.concatenate([2 * sets["left"], 2 * sets["bottom"] + 1]))
    return system, Constraints(dofs, np.zeros(len(dofs))), sets["top"]


def _indent(wall_cls, section, depths):
    """(force on the quadrant, contact extent, centre pressure) at each indentation depth, and
    the VTK frame's contact_pressure field on the top surface (rows: depths)."""
    system, base, top = _graded_block(section)
    wall = wall_cls("punch", top, 1.0 + RHO, radius=RHO, origin=(0.0, 0.0))
    wall.check_section(section)
    model = SimpleNamespace(mesh=system.mesh, surface=top, section=section,
                            walls={"punch": wall})
    fields = []
    u = np.zeros(system.n_dofs)
    state, start = system.initial_state(), None
    active = {"punch": np.zeros(0, dtype=np.int64)}
    out = []
    for d in depths:
        wall.position = 1.0 + RHO - d
        res = solve_with_contact(system, u, state, base, [wall], active,
                                 newton_options=OPTIONS, start=start)
        assert res.converged, res.message
        u, state, active, start = res.u, res.state, res.active, (res.f_int, res.K)
        x = system.mesh.nodes + u.reshape(-1, 2)
        held = active["punch"]
        force = wall.normal_forces(res.f_int, held, x)
        a = contact_extent(x[top, 0], wall.gap(x[top]), np.isin(top, held))
        p0 = force[held == top[0]].sum() / tributary_areas(model, x, wall)[top[0]]
        out.append((force.sum(), a, p0))
        inc = SimpleNamespace(model=model, cell=SimpleNamespace(u=u, active=active),
                              f_int=res.f_int)
        fields.append((contact_pressure(inc)[top], x[top, 0]))
    p, r = np.array(fields).transpose(1, 0, 2)
    return np.array(out), p, r


def _profile_error(p, r, a_h, p_h, inner=0.9):
    """Largest |p - p_h sqrt(1 - r^2 / a_h^2)| / p_h over r <= inner a_h, and over the whole
    surface (the field is 0 off contact, as Hertz's is), over the loads (rows of p and of the
    current radii r of the surface nodes)."""
    exact = p_h[:, None] * np.sqrt(np.clip(1.0 - (r / a_h[:, None]) ** 2, 0.0, None))
    err = np.abs(p - exact) / p_h[:, None]
    return np.where(r <= inner * a_h[:, None], err, 0.0).max(), err.max()


@pytest.mark.slow
def test_a_rigid_sphere_on_an_elastic_block_follows_hertz():
    """Point contact, a = (3 F R / 4 E*)^(1/3), p0 = 3 F / (2 pi a^2) with F the total force
    (the axisymmetric nodal forces are per full revolution), at depths giving a = 0.04-0.07 of
    the block (20-36 cells across the contact). Bound 2 %; measured: a within 0.64 %, p0
    within 1.6 % (largest at the largest load, a / R = 0.07). The VTK contact_pressure field
    against p0 sqrt(1 - r^2 / a^2) (Johnson section 4.2), in units of p0: within 2.26 % over
    r <= 0.9 a, 5.15 % anywhere (the last node in contact, where the profile's slope is
    infinite); bounds 3 % and 7 %. About 13 s."""
    rows, p, r = _indent(SphereWall, "axisymmetric", [1.6e-3, 2.5e-3, 3.6e-3, 4.9e-3])
    F, a, p0 = rows.T
    a_h = (3 * F * RHO / (4 * E_STAR)) ** (1 / 3)
    p_h = 3 * F / (2 * np.pi * a_h**2)
    err_a, err_p = np.abs(a / a_h - 1), np.abs(p0 / p_h - 1)
    inner, whole = _profile_error(p, r, a_h, p_h)
    assert inner <= 0.03, f"contact_pressure off Hertz by {inner:.2%} of p0 (was 2.26 %)"
    assert whole <= 0.07, f"contact_pressure near the edge off by {whole:.2%} (was 5.15 %)"
    assert err_a.max() <= 0.02, f"contact radius off Hertz by {err_a.max():.3%} (was 0.64 %)"
    assert err_p.max() <= 0.02, f"centre pressure off Hertz by {err_p.max():.3%} (was 1.6 %)"


@pytest.mark.slow
def test_a_rigid_cylinder_on_an_elastic_block_follows_hertz():
    """Line contact per unit length, b^2 = 4 P R / (pi E*), p0 = 2 P / (pi b), with P twice
    the quadrant's force (the symmetry plane halves the contact), b = 0.027-0.050 of the block
    (13-25 cells across the half-width). Bound 2 %; measured: b within 0.60 %, p0 within
    0.78 %. With b / h = 6 (h the cell size) the half-width was off by 3.1 %: the edge
    estimate between nodes (measures_2d.contact_extent) needs about ten cells. The VTK
    contact_pressure field against p0 sqrt(1 - x^2 / b^2) (Johnson section 4.3), in units of p0:
    within 1.02 % over x <= 0.9 b, 5.11 % anywhere; bounds 3 % and 7 %. About 14 s."""
    rows, p, r = _indent(CylinderWall, "plane_strain", [1.6e-3, 2.5e-3, 3.6e-3, 4.9e-3])
    F, b, p0 = rows.T
    P = 2 * F
    b_h = np.sqrt(4 * P * RHO / (np.pi * E_STAR))
    p_h = 2 * P / (np.pi * b_h)
    err_b, err_p = np.abs(b / b_h - 1), np.abs(p0 / p_h - 1)
    inner, whole = _profile_error(p, r, b_h, p_h)
    assert inner <= 0.03, f"contact_pressure off Hertz by {inner:.2%} of p0 (was 1.02 %)"
    assert whole <= 0.07, f"contact_pressure near the edge off by {whole:.2%} (was 5.11 %)"
    assert err_b.max() <= 0.02, f"half-width off Hertz by {err_b.max():.3%} (was 0.60 %)"
    assert err_p.max() <= 0.02, f"centre pressure off Hertz by {err_p.max():.3%} (was 0.78 %)"


def test_a_sphere_must_sit_on_the_axis_and_a_cylinder_in_plane_strain():
    with pytest.raises(ValueError, match="centred on the axis"):
        SphereWall("p", [0], 1.0, radius=1.0, origin=(0.5, 0.0)).check_section("axisymmetric")
    with pytest.raises(ValueError, match="plane_strain"):
        CylinderWall("p", [0], 1.0, radius=1.0).check_section("axisymmetric")


def test_a_curved_wall_holds_its_nodes_exactly_on_its_surface():
    """A cylinder pressed 3e-3 into a coarse plane-strain block: with the holds re-linearised
    every held node lies on the circle to 1e-12 (measured: 0.0; holds linearised only once, at
    the start, leave them 5e-10 off it), none pulls, no free node penetrates, and the held
    nodes slid along the surface (u_r up to 2.9e-4)."""
    system, base, top = _graded_block("plane_strain", _grid(0.08, 8, 1.6))
    wall = CylinderWall("punch", top, 2.0 - 3e-3, radius=RHO)
    res = _run(system, base, [wall], [(2.0 - 3e-3,)])
    x = system.mesh.nodes + res.u.reshape(-1, 2)
    held = res.active["punch"]
    free = np.setdiff1d(top, held)
    assert len(held) >= 3
    assert np.abs(wall.gap(x[held])).max() <= 1e-12
    assert wall.normal_forces(res.f_int, held, x).min() >= 0.0
    assert wall.gap(x[free]).min() >= -1e-10
    assert np.abs(res.u.reshape(-1, 2)[held[1:], 0]).min() > 0.0


def test_a_node_on_a_curved_wall_is_held_where_it_is():
    """active_set.contact_constraints linearises a curved wall at the current position X + u0:
    a node there on the wall (X = (0.6, 0.5), u0 = (0, 0.7), the cylinder of radius 1 centred
    at (0, 2): |x - c| = 1, gap 0) is held in its own normal frame, n = (x - c) / |x - c| =
    (0.6, -0.8), with the target n . u0 = -0.56: no correction asked of it."""
    from powdercompact.solver.active_set import contact_constraints

    wall = CylinderWall("w", np.arange(1), 2.0, radius=1.0)
    X = np.array([[0.6, 0.5]])
    u0 = np.array([0.0, 0.7])
    base = Constraints(np.array([], dtype=np.int64), np.array([]))
    c = contact_constraints(base, [wall], {"w": np.array([0])}, X, u0)
    assert c.dofs.tolist() == [0]
    np.testing.assert_allclose(c.frames[0][0], [0.6, -0.8], rtol=0, atol=1e-15)
    assert c.values[0] == pytest.approx(-0.56, abs=1e-15)
    np.testing.assert_allclose(c.relinearise(u0)[1], 0.0, atol=1e-15)

"""Unit-cell measures under a curved top wall (measures_2d.bounded_volume, ContactWall.cell_gap).

Checked:
- The cap a sphere (cylinder) holds above its tangent plane over 0 <= r <= R, the closed form
  of contact.wall.circle_cell_gap, against scipy's adaptive quadrature of the region, to 1e-9
  relative, for curvature radii from R to 1e6 R (the series branch included); None beyond the
  radius, where the circle does not span the cell.
- A closed-die run under a sphere wall of radius 1.5 R0 (spanning the cell): every row's
  density is the meshed particle's volume over the volume between the walls, the region
  0 <= z <= z_top(r), r <= R, with z_top found on the wall itself (its gap's zero, by
  bisection) and integrated by quadrature: to 1e-6. (The plane's formula, pi R^2 H, misses
  the cap: 16 % of the cell at the start.) A cylinder wall in plane strain likewise.
- A sphere wall of radius 1e6 R0 gives the plane's rows: density to 1e-6 (its cap is pi R^4 /
  (4 rho) = 7.9e-7 of pi R^2 H = 3.1 at most), the loads to 1e-4.
- A narrow indenter (radius below the cell's R): density not reported (nan) with a note in
  run.json; `check` accepts a closed-die target past where a plane wall would close the pores,
  and a run to a load target ends on it without a "pores closed" verdict; a density target is
  refused by name.
- A needle (sphere of radius 0.01 R0, below the surface spacing 0.108 R0 at the pole): a > 0 and
  a finite pz on every loaded row, and the warning in stderr and run.json.
- contact_extent where the g^(2/3) fit cannot place the edge: the midpoint of the last held
  node and the first open one; where it can, the fit's edge (a g = (r - 0.3)^(3/2) gap gives
  0.3 to 1e-12).
"""

from __future__ import annotations

import json
import math

import numpy as np
import pytest
from scipy import integrate, optimize

from powdercompact.cells.measures_2d import bounded_volume, contact_extent
from powdercompact.cli import main
from powdercompact.contact import CylinderWall, PlaneWall, SphereWall
from powdercompact.contact.wall import SERIES_T, circle_cell_gap
from powdercompact.runner import run_scene
from powdercompact.runner.build import build_model
from powdercompact.scene import Scene

# a J2 sphere (level 1, the unrefined surface and landed events its numbers were recorded on)
# under a curved top wall; closed die, finite strain: about 2 s a run
SCENE = """\
[geometry]
kind = "{kind}"

[mesh]
level = 1
surface_refinement = 1

[stepping]
contact_events = "land"

[material]
model = "j2"
E = 1000.0
nu = 0.3
sigma_y = 1.0
{extra}
[walls.top]
shape = "{shape}"
radius = {radius}

[[load.stage]]
kind = "closed_die"
{stop}
"""


def scene(kind="sphere", shape="sphere", radius=1.5, stop="to_Ez = -0.1", extra=""):
    text = SCENE.format(kind=kind, shape=shape, radius=radius, stop=stop, extra=extra)
    if shape == "plane":
        text = text.replace(f"radius = {radius}\n", "")
    return text


def _quad_cap(radius, R, section):
    """The cap between z = 0 and the circle z = rho - sqrt(rho^2 - r^2) over [0, R], by
    adaptive quadrature (weight 2 pi r in axisymmetry); the height written r^2 / (rho +
    sqrt(rho^2 - r^2)), the same number without the cancellation at rho >> r."""
    def height(r):
        return r**2 / (radius + math.sqrt(max(radius**2 - r**2, 0.0)))
    weight = (lambda r: 2.0 * math.pi * r) if section == "axisymmetric" else (lambda r: 1.0)
    value, _ = integrate.quad(lambda r: weight(r) * height(r), 0.0, R, epsabs=0.0,
                              epsrel=1e-13, limit=200)
    return value


@pytest.mark.parametrize("section", ["axisymmetric", "plane_strain"])
@pytest.mark.parametrize("radius", [1.0, 1.0000001, 1.2, 3.0, 1.0 / (0.9 * SERIES_T),
                                    1.0 / (1.1 * SERIES_T), 1e3, 1e6])
def test_the_cap_of_a_circle_against_quadrature(section, radius):
    R = 1.0
    exact = _quad_cap(radius, R, section)
    assert circle_cell_gap(radius, R, section) == pytest.approx(exact, rel=1e-9)


def test_a_circle_narrower_than_the_cell_does_not_bound_it():
    assert circle_cell_gap(0.5, 0.5000001, "axisymmetric") is None
    assert circle_cell_gap(0.5, 0.5, "plane_strain") is not None  # it spans, just
    wall = SphereWall.facing("top", [], 0.7, (0.0, -1.0), radius=0.5)
    assert wall.cell_gap(1.0, "axisymmetric") is None
    assert bounded_volume(1.0, 0.7, "axisymmetric", wall) is None
    plane = PlaneWall.facing("top", [], 0.7, (0.0, -1.0))
    assert bounded_volume(1.0, 0.7, "axisymmetric", plane) == pytest.approx(math.pi * 0.7)
    # a curved lateral wall leaves the corner r > R, z > H open
    side = CylinderWall.facing("lateral", [], 1.0, (-1.0, 0.0), radius=5.0)
    assert bounded_volume(1.0, 0.7, "plane_strain", None, side) is None


def _top_height(wall, r, H):
    """z of the wall's surface above radius r: the zero of its gap along the vertical line,
    bracketed between its leading point H and H + radius (bisection on the wall's own gap)."""
    f = lambda z: float(wall.gap(np.array([[r, z]]))[0])  # noqa: E731
    return optimize.brentq(f, H - 1e-12, H + wall.radius * (1 + 1e-12), xtol=1e-15,
                           rtol=1e-15)


def _volume_between_walls(wall, R, H, section):
    weight = (lambda r: 2.0 * math.pi * r) if section == "axisymmetric" else (lambda r: 1.0)
    value, _ = integrate.quad(lambda r: weight(r) * _top_height(wall, r, H), 0.0, R,
                              epsabs=0.0, epsrel=1e-12, limit=200)
    return value


@pytest.mark.parametrize(("kind", "shape", "section"),
                         [("sphere", "sphere", "axisymmetric"),
                          ("cylinder", "cylinder", "plane_strain")])
def test_a_spanning_wall_gives_the_density_of_the_volume_between_the_walls(kind, shape,
                                                                           section):
    s = Scene.model_validate(__import__("tomllib").loads(scene(kind, shape, 1.5)))
    model = build_model(s)
    history = run_scene(s)
    assert len(history) >= 5 and history.status == "completed"
    wall = model.walls["top"]
    for H, R, density in zip(history["H_R0"], history["R_R0"], history["density"],
                             strict=True):
        wall.position = float(H)
        cell = _volume_between_walls(wall, float(R), float(H), section)
        assert float(density) == pytest.approx(model.volume / cell, rel=1e-6)
    # not the plane's pi R^2 H: the cap is 16 % of the cell at the start
    H, R = float(history["H_R0"][-1]), float(history["R_R0"][-1])
    flat = model.volume / (math.pi * R**2 * H if section == "axisymmetric" else R * H)
    assert float(history["density"][-1]) < 0.9 * flat
    assert history.info["notes"] and "volume between the walls" in history.info["notes"][0]


def test_a_sphere_of_radius_1e6_gives_the_plane_rows():
    parse = __import__("tomllib").loads
    big = run_scene(Scene.model_validate(parse(scene(radius=1e6))))
    flat = run_scene(Scene.model_validate(parse(scene(shape="plane"))))
    assert len(big) == len(flat)
    np.testing.assert_allclose(big["density"], flat["density"], rtol=1e-6)
    # the same increments, the touch of a new node landed a few 1e-8 apart (the curvature)
    np.testing.assert_allclose(big["Ez"], flat["Ez"], rtol=0, atol=1e-7)
    np.testing.assert_allclose(big["Sz_sy"], flat["Sz_sy"], rtol=1e-4, atol=1e-9)
    np.testing.assert_allclose(big["a_R0"], flat["a_R0"], rtol=1e-4, atol=1e-9)
    assert "notes" not in flat.info


def test_check_accepts_a_narrow_indentation_past_where_a_plane_closes_the_pores(tmp_path):
    """Radius 0.4 R0 in closed die: the plane's density formula reaches 0.999 at Ez = -0.4045
    (eq. 1 with the level-1 fill), a bound that does not hold under the indenter."""
    path = tmp_path / "indenter.toml"
    path.write_text(scene(radius=0.4, stop="to_Ez = -0.45"))
    assert main(["check", str(path)]) == 0


def test_a_narrow_indenter_reaches_its_load_target_without_a_pores_closed_verdict(tmp_path):
    """Radius 0.4 R0, hardening 1.0 sigma_y (Sz still rising past Ez = -0.42, where the plane's
    formula gave density 1.003 and ended the stage), to Sz/sigma_y = -0.75: reached at
    Ez = -0.505 (recorded, level 1), the density column nan and the note in run.json."""
    path = tmp_path / "indenter.toml"
    path.write_text(scene(radius=0.4, stop="to_Sz_sy = -0.75", extra="hardening = 1.0\n"))
    out = tmp_path / "out"
    assert main(["run", str(path), "--out", str(out), "--quiet"]) == 0
    info = json.loads((out / "run.json").read_text())
    assert info["status"] == "completed"
    assert any(n.startswith("density not reported (nan)") for n in info["notes"])
    rows = (out / "history.csv").read_text().splitlines()
    header = rows[0].split(",")
    last = dict(zip(header, rows[-1].split(","), strict=True))
    assert float(last["Sz_sy"]) == pytest.approx(0.75, rel=1e-6)
    assert float(last["Ez"]) < -0.4045  # past where the plane would have closed the pores
    assert all(math.isnan(float(r.split(",")[header.index("density")])) for r in rows[1:])


def test_the_issue_s_indenter_reaches_sz_half_without_a_pores_closed_verdict(tmp_path):
    """The case as reported: a sphere wall of radius 0.5 R0, perfectly plastic, closed die to
    Sz/sigma_y = -0.5, which a plane's density formula once stopped with "the pores closed
    (density 1.0124)": it completes on the load target (reached at Ez = -0.335, level 1,
    recorded), the density column nan."""
    path = tmp_path / "indenter.toml"
    path.write_text(scene(radius=0.5, stop="to_Sz_sy = -0.5"))
    out = tmp_path / "out"
    assert main(["run", str(path), "--out", str(out), "--quiet"]) == 0
    info = json.loads((out / "run.json").read_text())
    assert info["status"] == "completed"
    rows = (out / "history.csv").read_text().splitlines()
    header = rows[0].split(",")
    last = dict(zip(header, rows[-1].split(","), strict=True))
    assert float(last["Sz_sy"]) == pytest.approx(0.5, rel=1e-6)
    assert float(last["Ez"]) == pytest.approx(-0.335, abs=5e-4)
    assert all(math.isnan(float(r.split(",")[header.index("density")])) for r in rows[1:])


def test_the_indenter_on_a_refined_surface_stops_cleanly_where_its_thin_cells_give_out(
        tmp_path, capsys):
    """The same indenter on the sphere's default surface x 8 with implicit events (docs/scene.md,
    the sphere's defaults): a Newton iterate once put the pole's node, held by the curved wall
    in its own frame, into the lateral wall, and the run ended in a traceback; it now stops as
    a solver failure, exit 1, one line, run.json "failed", the converged rows kept (recorded:
    no convergence beyond Ez = -0.3487, the unrefined mesh's -0.335; it stopped at -0.2809 while
    a shortened Newton step could leave a plane wall's new hold unmet, solver.newton._step)."""
    text = scene(radius=0.5, stop="to_Sz_sy = -0.5")
    text = text.replace("surface_refinement = 1", "surface_refinement = 8")
    path = tmp_path / "indenter.toml"
    path.write_text(text.replace('contact_events = "land"', 'contact_events = "implicit"'))
    out = tmp_path / "out"
    assert main(["run", str(path), "--out", str(out), "--quiet"]) == 1
    err = capsys.readouterr().err
    assert "Traceback" not in err and err.count("\n") == 1
    assert "no convergence beyond Ez = -0.348" in err
    info = json.loads((out / "run.json").read_text())
    assert info["status"] == "failed"
    rows = (out / "history.csv.part").read_text().splitlines()  # a failed run's rows
    last = dict(zip(rows[0].split(","), rows[-1].split(","), strict=True))
    assert -0.3487 <= float(last["Ez"]) < -0.34


def test_a_narrow_indenter_refuses_a_density_target(tmp_path, capsys):
    path = tmp_path / "indenter.toml"
    path.write_text(scene(radius=0.4, stop="to_density = 0.8"))
    assert main(["check", str(path)]) == 2
    err = capsys.readouterr().err
    assert "[load.stage 1] to_density: the density is not reported" in err
    assert "Traceback" not in err


def test_a_needle_wall_has_a_contact_on_every_loaded_row_and_is_warned(tmp_path, caplog):
    path = tmp_path / "needle.toml"
    path.write_text(scene(radius=0.01, stop="to_Ez = -0.02").replace("closed_die",
                                                                       "uniaxial"))
    out = tmp_path / "out"
    assert main(["run", str(path), "--out", str(out), "--quiet"]) == 0
    info = json.loads((out / "run.json").read_text())
    warned = [w for w in info["warnings"] if w.startswith("[walls.top] radius = 0.01")]
    assert len(warned) == 1 and "below the surface node spacing" in warned[0]
    assert f"warning: {warned[0]}" in caplog.messages  # the run's log, on stderr
    rows = (out / "history.csv").read_text().splitlines()
    header = rows[0].split(",")
    table = np.array([[float(v) for v in r.split(",")] for r in rows[1:]])
    col = {k: table[:, i] for i, k in enumerate(header)}
    loaded = col["Sz_sy"] > 0
    assert loaded.sum() >= 5
    assert np.all(col["a_R0"][loaded] > 0)
    assert np.all(np.isfinite(col["pz_sy"][loaded]))
    assert np.all(col["Az_A0"][loaded] > 0)


@pytest.mark.parametrize(("radius", "warned"), [(0.1, True), (0.12, False), (0.5, False)])
def test_the_needle_warning_is_set_by_the_spacing_at_the_pole(radius, warned):
    """The level-1 quarter disk's surface edge at the pole is 0.1084 R0 (grading 4)."""
    from powdercompact.runner.preflight import prepare
    s = Scene.model_validate(__import__("tomllib").loads(scene(radius=radius)))
    lines = [w for w in prepare(s).warnings if w.startswith("[walls.top]")]
    assert bool(lines) is warned
    assert not lines or "(0.1084 R0)" in lines[0]


def test_contact_extent_between_nodes_where_the_fit_fails():
    coord = np.array([0.0, 0.1, 0.2, 0.3])
    held = np.array([True, False, False, False])
    # the gap not opening outwards (a wall curved more sharply than the nodes): the midpoint
    assert contact_extent(coord, np.array([0.0, 2e-3, 1e-3, 5e-3]), held) == pytest.approx(0.05)
    # the fit extrapolating below the centre node: the midpoint, not zero
    assert contact_extent(coord, np.array([0.0, 1e-3, 1.01e-3, 5e-3]), held) == \
        pytest.approx(0.05)
    # one open node left: the midpoint
    assert contact_extent(coord, np.zeros(4), np.array([True, True, True, False])) == \
        pytest.approx(0.25)
    # held to the last node: the last node
    assert contact_extent(coord, np.zeros(4), np.ones(4, bool)) == pytest.approx(0.3)
    # nothing held: no contact
    assert contact_extent(coord, np.ones(4), np.zeros(4, bool)) == 0.0


def test_contact_extent_where_the_fit_places_the_edge():
    """A Hertz-shaped gap g = (r - e)^(3/2) beyond the edge e = 0.3: g^(2/3) is linear, so the
    fit through the first two open nodes gives e exactly."""
    coord = np.array([0.0, 0.1, 0.2, 0.35, 0.5])
    gap = np.maximum(coord - 0.3, 0.0) ** 1.5
    held = np.array([True, True, True, False, False])
    assert contact_extent(coord, gap, held) == pytest.approx(0.3, rel=1e-12)


def test_a_spanning_wall_lands_a_density_target():
    """Radius 1.5 R0, closed die to density 0.6 (the cell starts at 0.556 with the cap): the
    path's eq.-1 length would end the stage at ln(0.6 / 0.556) = 0.076 in Ez, where the cell
    between the walls is at 0.593; the stage lands on 0.6 instead (to 1e-9)."""
    s = Scene.model_validate(__import__("tomllib").loads(scene(stop="to_density = 0.6")))
    model = build_model(s)
    assert model.initial_density == pytest.approx(0.556, abs=1e-3)
    history = run_scene(s)
    assert history.status == "completed"
    assert float(history["density"][-1]) == pytest.approx(0.6, abs=1e-9)
    assert float(history["Ez"][-1]) < -0.08


def test_a_narrow_indenter_refuses_frames_at_densities(tmp_path, capsys):
    path = tmp_path / "indenter.toml"
    path.write_text(scene(radius=0.4) + "\n[output]\nvtk_at_density = [0.7]\n")
    assert main(["check", str(path)]) == 2
    err = capsys.readouterr().err
    assert "[output] vtk_at_density: the density is not reported" in err

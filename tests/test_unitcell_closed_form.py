"""Every unit-cell measure (measures_2d.measures, paper eqs. 1-7) against a closed form.

A homogeneous cylinder (the Rectangle R0 x R0 in axisymmetry: the quadrant of a cylinder of
height 2 R0) between the frictionless top and lateral walls deforms homogeneously along every
path, so its state follows from the strains alone (Hencky elasticity with the exponential-map J2
return, exact for a fixed principal frame and a deviatoric strain of fixed sign; de Souza Neto,
Peric & Owen 2008, Box 14.3):

    Kirchhoff mean stress  tau_m = K (2 Er + Ez)              (ln J = 2 Er + Ez, log strains)
    tau_zz - tau_rr = q    = clip(2 G (Ez - Er), -sigma_y, sigma_y)   (monotone path)
    Cauchy sigma = tau / J.

With the walls at H = R0 e^Ez and R = R0 e^Er and every top / lateral node in contact, the
measures follow exactly: Lz = -sigma_zz pi R^2, Lr = -sigma_rr 4 pi R H (both halves), a = R,
b = H, Sz = pz = -sigma_zz, Sr = pr = -sigma_rr, Sm = (2 Sr + Sz)/3, S = Sz - Sr,
density = R0^3 / (R^2 H) (eq. 1 with the body's own volume, pi R0^3 in the quadrant:
docs/theory.md, "Density of the discretised particle"), Az = pi R^2, Ar = 4 pi R H,
A0 = 4 pi R0^2. On the free surface of uniaxial (radial) compression sigma_rr = 0
(sigma_zz = 0) fixes the free strain.
The finite-element solution of a homogeneous state is exact (patch test), so the measures must
match to round-off: largest relative error measured 2.0e-13 over all paths (bound 1e-11).

The plane-strain counterpart (per unit thickness) has no closed form past yield (the stress
rotates in the principal space), so there pz = Lz / a and Sz = Lz / R are checked against the
uniform Cauchy stress of the quadrature points, and against the Hencky closed form while elastic.
"""

import numpy as np
import pytest

from powdercompact.cells.model_2d import UnitCellModel
from powdercompact.driver import Driver
from powdercompact.loadpaths import (
    ClosedDie,
    Isostatic,
    Proportional,
    RadialCompression,
    Uniaxial,
    stop_rule,
)
from powdercompact.materials import J2
from powdercompact.mesh import Rectangle
from powdercompact.observers.fields import cauchy_stress
from powdercompact.solver.stepping import StepOptions

E, NU, SY = 1000.0, 0.3, 1.5  # sigma_y != 1, so that a missing /sigma_y shows
K, G = E / (3 * (1 - 2 * NU)), E / (2 * (1 + NU))
R0 = 1.0
# Newton's residual tolerance is 1e-8 of the reactions, but its quadratic last iteration leaves
# the homogeneous state at round-off: 2.0e-13 measured (v0.1.0+, 3 x 3 Q4/P0), bound 50x that.
ROUND_OFF = 1e-11
BOTH = ("top", "lateral")


def _cylinder(walls, section="axisymmetric"):
    """The Rectangle with an 'outer' surface ordered from the equator (R, 0) up the lateral
    side and along the top to the pole (0, H), as measures_2d.measures expects."""
    mesh = Rectangle(R0, R0, 3, 3)
    x = mesh.nodes
    right = mesh.node_sets["right"][np.argsort(x[mesh.node_sets["right"], 1])]
    top = mesh.node_sets["top"][np.argsort(-x[mesh.node_sets["top"], 0])]
    mesh.node_sets["outer"] = np.concatenate([right, top[1:]])
    return UnitCellModel(mesh, J2(E, NU, SY), walls=walls, surface="outer", axis="left",
                         symmetry="bottom", section=section)


def _run(model, stages):
    rows = []
    driver = Driver(model, stepping=StepOptions(initial=2e-3, max=1e-2), observers=[
        lambda inc: rows.append((dict(inc.measures), cauchy_stress(inc).copy()))])
    for path, stop in stages:
        driver.run(path, stop)
    return rows


def _state(Er, Ez):
    """Cauchy (sigma_rr, sigma_zz), tension > 0, of the homogeneous cylinder at (Er, Ez)."""
    q = np.clip(2 * G * (Ez - Er), -SY, SY)
    tau_m = K * (2 * Er + Ez)
    J = np.exp(2 * Er + Ez)
    return (tau_m - q / 3) / J, (tau_m + 2 * q / 3) / J


def _free_strain(fixed, free):
    """The free strain of a stress-free face: free = 'r' gives Er at Ez (sigma_rr = 0),
    'z' gives Ez at Er (sigma_zz = 0); elastic branch first, the yielded one if it is past q."""
    if free == "r":  # K (2 Er + Ez) - q / 3 = 0
        e = fixed * (2 * G / 3 - K) / (2 * K + 2 * G / 3)
        q = 2 * G * (fixed - e)
        return e if abs(q) <= SY else (np.sign(q) * SY / (3 * K) - fixed) / 2
    e = fixed * (4 * G / 3 - 2 * K) / (K + 4 * G / 3)  # K (2 Er + Ez) + 2 q / 3 = 0
    q = 2 * G * (e - fixed)
    return e if abs(q) <= SY else -2 * np.sign(q) * SY / (3 * K) - 2 * fixed


def _expected(Er, Ez):
    """Every measure of the homogeneous cylinder with both walls on it at (Er, Ez)."""
    R, H = R0 * np.exp(Er), R0 * np.exp(Ez)
    s_rr, s_zz = _state(Er, Ez)
    Sz, Sr = -s_zz, -s_rr
    return {"R_R0": R / R0, "H_R0": H / R0, "Lz": Sz * np.pi * R**2, "Lr": Sr * 4 * np.pi * R * H,
            "a_R0": R / R0, "b_R0": H / R0, "Sz": Sz, "Sr": Sr, "pz": Sz, "pr": Sr,
            "Sm": (2 * Sr + Sz) / 3, "S": Sz - Sr, "density": R0**3 / (R**2 * H),
            "Az_A0": R**2 / (4 * R0**2), "Ar_A0": R * H / R0**2,
            "As": (4 * R * H + 2 * R**2) / (4 * R0**2), "Sz_sy": Sz / SY, "Sr_sy": Sr / SY,
            "Sm_sy": (2 * Sr + Sz) / 3 / SY, "S_sy": (Sz - Sr) / SY}


# the measures each wall makes the cell report (measures_2d.measures); the rest must be absent/zero
KEYS = {"top": ["Lz", "a_R0", "Sz", "pz", "Az_A0", "Sz_sy"],
        "lateral": ["Lr", "b_R0", "Sr", "pr", "Ar_A0", "Sr_sy"]}
COMMON = ["R_R0", "H_R0", "Er", "Ez", "density", "Sm", "S", "Sm_sy", "S_sy", "As"]
SCALE = {"Lz": SY * np.pi * R0**2, "Lr": SY * 4 * np.pi * R0**2}  # loads relative to sigma_y A


def _errors(rows, walls, free=None):
    """Largest relative error of every measure over every increment; checks the free strain."""
    worst = dict.fromkeys(COMMON + KEYS["top"] + KEYS["lateral"], 0.0)
    yielded = 0
    for m, _ in rows:
        Er, Ez = np.log(m["R_R0"]), np.log(m["H_R0"])
        if free == "r":  # uniaxial: R is the equator node's radius, set by sigma_rr = 0
            worst["Er"] = max(worst["Er"], abs(Er - _free_strain(Ez, "r")))
        if free == "z":  # radial: H is the pole's height, set by sigma_zz = 0
            worst["Ez"] = max(worst["Ez"], abs(Ez - _free_strain(Er, "z")))
        exp = _expected(Er, Ez)
        for w in ("top", "lateral"):
            if w in walls:
                continue
            for k in KEYS[w]:
                exp[k] = 0.0 if k in ("Lz", "Lr", "a_R0", "b_R0", "Az_A0", "Ar_A0") else exp[k]
            exp["Sz" if w == "top" else "Sr"] = 0.0
        exp.update(_combined(exp))
        keys = COMMON[:2] + COMMON[4:] + [k for w in walls for k in KEYS[w]]
        for k in keys:
            ref = SCALE.get(k, 1.0)
            worst[k] = max(worst[k], abs(m[k] - exp[k]) / ref)
        yielded += abs(2 * G * (Ez - Er)) > SY * (1 + 1e-6)
    return worst, yielded


def _combined(exp):
    """Measures built from Sz, Sr and the areas (after zeroing those of a missing wall)."""
    Sz, Sr = exp["Sz"], exp["Sr"]
    return {"Sm": (2 * Sr + Sz) / 3, "S": Sz - Sr, "Sm_sy": (2 * Sr + Sz) / 3 / SY,
            "S_sy": (Sz - Sr) / SY, "As": exp["Ar_A0"] + 2 * exp["Az_A0"]}


PATHS = {
    "uniaxial": (("top",), [(Uniaxial(), stop_rule(to_Ez=-0.05))], "r"),
    "closed_die": (BOTH, [(ClosedDie(), stop_rule(to_Ez=-0.03))], None),
    "isostatic": (BOTH, [(Isostatic(), stop_rule(to_Ez=-0.01))], None),
    "closed_die_then_isostatic": (BOTH, [(ClosedDie(), stop_rule(to_Ez=-0.01)),
                                         (Isostatic(), stop_rule(to_Ez=-0.02))], None),
    "proportional_1.4pi": (BOTH, [(Proportional(1.4 * np.pi), stop_rule(to_Ez=-0.02))], None),
    "proportional_1.1pi": (BOTH, [(Proportional(1.1 * np.pi), stop_rule(to_Er=-0.02))], None),
    "radial": (("lateral",), [(RadialCompression(), stop_rule(to_Er=-0.03))], "z"),
}


@pytest.mark.parametrize("name", list(PATHS))
def test_every_measure_matches_the_homogeneous_closed_form(name):
    walls, stages, free = PATHS[name]
    rows = _run(_cylinder(walls), stages)
    worst, yielded = _errors(rows, walls, free)
    bad = {k: v for k, v in worst.items() if not v < ROUND_OFF}
    assert not bad, f"measures off their closed form (largest relative error): {bad}"
    if name != "isostatic":  # Er = Ez leaves no deviatoric strain: isostatic stays elastic
        assert yielded >= 3, "the path must go past yield"


def test_plane_strain_measures_follow_the_stress():
    """Plane strain per unit thickness: Sz = Lz / R and pz = Lz / a with a = R (the whole top in
    contact) equal -sigma_yy of the uniform field; while elastic, the Hencky closed form."""
    model = _cylinder(("top",), section="plane_strain")
    rows = _run(model, [(Uniaxial(), stop_rule(to_Ez=-0.05))])
    lam = K - 2 * G / 3
    worst = 0.0
    for m, sigma in rows:
        syy = sigma[..., 1, 1]
        assert np.ptp(syy) < ROUND_OFF * SY, "the field must be homogeneous"
        Sz = -float(syy.mean())
        R, H = m["R_R0"] * R0, m["H_R0"] * R0
        Lz_ref = Sz * R  # the quadrant's top face, per unit thickness
        for k, v, ref in (("Sz", m["Sz"], Sz), ("pz", m["pz"], Sz), ("a_R0", m["a_R0"], R / R0),
                          ("Lz", m["Lz"], Lz_ref), ("Sz_sy", m["Sz_sy"], Sz / SY),
                          ("density", m["density"], R0**2 / (R * H))):  # the body's area R0^2
            err = abs(v - ref) / max(abs(ref), SY * R0)
            assert err < ROUND_OFF, f"{k} = {v!r}, reference {ref!r}"
            worst = max(worst, err)
        Ex, Ey = np.log(R / R0), np.log(H / R0)
        if abs(2 * G * (Ey - Ex)) < 0.5 * SY:  # well inside the elastic range (Hencky, eps_z = 0)
            tau_xx = lam * (Ex + Ey) + 2 * G * Ex
            tau_yy = lam * (Ex + Ey) + 2 * G * Ey
            J = np.exp(Ex + Ey)
            assert abs(tau_xx / J) < ROUND_OFF * SY  # the free side carries nothing
            assert Sz == pytest.approx(-tau_yy / J, rel=ROUND_OFF)
    assert Sz > SY  # past yield: 2/sqrt(3) sigma_y in the rigid-plastic limit

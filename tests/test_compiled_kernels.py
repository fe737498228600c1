"""Compiled kernels (assembly.compiled, materials.j2_section_compiled) against the numpy path.

The compiled loops compute the same sums and the same return mapping in another order, so they
must agree with the numpy forms to round-off: 1e-12 relative (largest entry difference over the
largest entry of the numpy result), on the special states of the reduced algebra
(tests/test_materials_section.py `cases`) and on assembled residuals and tangents of plastically
deformed meshes of every element pair, both sections, both kinematics and a hexahedral mesh.
"""

from __future__ import annotations

import numpy as np
import pytest
from test_materials_section import SECTIONS, cases, rel

from powdercompact.assembly.system import MechanicalSystem
from powdercompact.materials import J2
from powdercompact.mesh import Box, QuarterDisk

REL = 1e-12
E, NU, SY, HARD = 200.0, 0.3, 1.0, 20.0


@pytest.mark.parametrize("section", SECTIONS)
@pytest.mark.parametrize("hardening", [0.0, HARD])
def test_compiled_j2_equals_numpy(section, hardening):
    material = J2(E, NU, SY, hardening)
    assert material.compiled_section_update
    for label, F, state in cases(np.random.default_rng(21), material, section):
        a = material.update_section(F, state, section)
        b = material.update_section_compiled(F, state, section)
        assert b.section == section
        assert rel(b.stress, a.stress) <= REL, f"{label}: stress"
        assert rel(b.tangent, a.tangent) <= REL, f"{label}: tangent"
        assert b.state.keys() == a.state.keys()
        for key in a.state:
            assert rel(b.state[key], a.state[key]) <= REL, f"{label}: {key}"


def test_a_law_of_its_own_takes_the_numpy_path():
    """A subclass with its own linearised_law (a nonlinear law) is not served by the compiled
    loop, which knows only sigma_y + H alpha."""

    class Softer(J2):
        def linearised_law(self, eps_e_trial, alpha):
            return self.H, self.sigma_y * np.ones_like(alpha)

    assert not Softer(E, NU, SY).compiled_section_update


def _assert_same_evaluation(mesh, dim, **kind):
    """f, K and state of the compiled and the numpy system at one plastic state, to REL."""
    material = J2(1000.0, 0.3, 1.0)
    fast, ref = (MechanicalSystem(mesh, material, fast=flag, **kind) for flag in (True, False))
    u = _deformed(mesh, dim)
    state = ref.initial_state()
    (f1, K1, r1), (f2, K2, r2) = fast.evaluate(u, state), ref.evaluate(u, state)
    assert r2.state["alpha"].max() > 0
    assert rel(f1, f2) <= REL and rel(K1.toarray(), K2.toarray()) <= REL
    for key in r2.state:
        assert rel(r1.state[key], r2.state[key]) <= REL, key


def _deformed(mesh, dim):
    rng = np.random.default_rng(22)
    u = np.zeros(dim * len(mesh.nodes))
    u[dim - 1::dim] = -0.05 * mesh.nodes[:, dim - 1]  # 5 % compression: plastic everywhere
    return u + 1e-3 * rng.normal(size=u.size)


SYSTEMS = [
    ("Q4", "P0", "axisymmetric", "finite"),
    ("Q4", "none", "axisymmetric", "finite"),
    ("Q9", "P1", "axisymmetric", "finite"),
    ("Q4", "P0", "plane_strain", "finite"),
    ("Q9", "P1", "plane_strain", "small"),
    ("Q4", "P0", "axisymmetric", "small"),
]


@pytest.mark.parametrize("element, pressure, section, strain", SYSTEMS)
def test_compiled_system_equals_numpy(element, pressure, section, strain):
    _assert_same_evaluation(QuarterDisk(1.0, level=1, element=element), 2, section=section,
                            strain=strain, pressure=pressure)


@pytest.mark.parametrize("element, pressure", [("H8", "P0"), ("H27", "P1")])
def test_compiled_sums_serve_hexahedra(element, pressure):
    """3D: the element sums are compiled (nine components), the material takes its 3x3 path."""
    _assert_same_evaluation(Box(divisions=(2, 2, 2), element=element), 3, section="3d",
                            strain="finite", pressure=pressure)

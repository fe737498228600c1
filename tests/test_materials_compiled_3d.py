"""The compiled 3D J2 update (materials.j2_3d_compiled) and 3D Jacobian (assembly.compiled)
against their numpy references, j2_finite.J2.update_finite and kinematics.FiniteStrain.theta.

The compiled loops compute the same spectral log strain, return mapping and pull-back in
another order (and the eigenpairs by another LAPACK binding), so they must agree to round-off:
1e-12 relative (largest entry difference over the largest entry of the numpy result), on random
3D stretches with rotations, equal and isotropic stretches (the divided differences' limits),
prestrained states loaded further, unloaded and reversed, with and without hardening.
"""

from __future__ import annotations

import numpy as np
import pytest

from powdercompact.assembly.kinematics import FiniteStrain
from powdercompact.materials import J2

REL = 1e-12
N = 40


def rel(a, b):
    scale = np.abs(b).max()
    return np.abs(a - b).max() / (scale if scale > 0 else 1.0)


def rotation(rng, n):
    """n random rotations (QR of Gaussian matrices, det +1)."""
    Q, R = np.linalg.qr(rng.normal(size=(n, 3, 3)))
    Q = Q * np.sign(np.diagonal(R, axis1=-2, axis2=-1))[..., None, :]
    return Q * np.sign(np.linalg.det(Q))[..., None, None]


def stretch(rng, amplitude, n=N):
    """R (I + amplitude X) with X random: general 3D deformation gradients."""
    return rotation(rng, n) @ (np.eye(3) + amplitude * rng.uniform(-1, 1, size=(n, 3, 3)))


def cases(rng, material):
    virgin = material.initial_state((N,))
    F0 = stretch(rng, 0.05)
    pre = material.update_finite(F0, virgin).state
    more = F0 @ np.diag([0.99, 1.015, 0.995])
    back = F0 @ np.diag([1.0003, 0.9997, 1.0])
    equal = np.broadcast_to(np.diag([1.03, 1.03, 0.97]), (N, 3, 3))
    return [
        # 1e-3, not smaller: b = I + O(strain) loses digits in both paths alike (at 1e-4 the two
        # differ by 4.5e-12, the conditioning of ln b, not a fault of either)
        ("random elastic", stretch(rng, 1e-3), virgin),
        ("random plastic", stretch(rng, 0.05), virgin),
        ("large plastic", stretch(rng, 0.4), virgin),
        ("F = I", np.broadcast_to(np.eye(3), (N, 3, 3)), virgin),
        ("isotropic stretch", np.broadcast_to(1.01 * np.eye(3), (N, 3, 3)), virgin),
        ("two equal stretches", equal, virgin),
        ("two equal stretches, rotated", rotation(rng, N) @ equal, virgin),
        ("prestrained, further loading", more, pre),
        ("prestrained, unloading", back, pre),
        ("prestrained, F = I (reverse flow)", np.broadcast_to(np.eye(3), (N, 3, 3)), pre),
    ]


@pytest.mark.parametrize("hardening", [0.0, 20.0])
def test_compiled_3d_j2_equals_numpy(hardening):
    material = J2(200.0, 0.3, 1.0, hardening)
    plastic_seen = False
    for label, F, state in cases(np.random.default_rng(31), material):
        a = material.update_finite(F, state)
        b = material.update_section_compiled(F, state, "3d")
        assert b.section == "3d" and b.tangent.shape == (N, 9, 9)
        assert rel(b.stress, a.stress) <= REL, f"{label}: stress"
        assert rel(b.tangent, a.tangent.reshape(N, 9, 9)) <= REL, f"{label}: tangent"
        assert b.state.keys() == a.state.keys()
        for key in a.state:
            assert rel(b.state[key], a.state[key]) <= REL, f"{label}: {key}"
        yielded = bool((a.state["alpha"] > state["alpha"]).any())
        assert not (label == "random elastic" and yielded), "the elastic case yielded"
        plastic_seen |= yielded
    assert plastic_seen


def test_compiled_3d_jacobian_equals_numpy():
    H = stretch(np.random.default_rng(32), 0.2).reshape(4, 10, 3, 3) - np.eye(3)
    fast, ref = FiniteStrain("3d", fast=True), FiniteStrain("3d", fast=False)
    assert fast.fast and not ref.fast
    for x, y in zip(fast.theta(H, "3d"), ref.theta(H, "3d"), strict=True):
        assert rel(x, y) <= REL

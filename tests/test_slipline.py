"""The slip-line solution of Fig. 6b (block of height 2H between opposed dies of half-width a).

Numbers and where they come from:
- a/H small (H/a past the critical ratio): Prandtl's flat punch, pz = 2k (1 + pi/2) with
  k = sigma_y / sqrt 3, i.e. 2.9685 sigma_y (Hill 1950, ch. VIII);
- a = H: the triangles under the two dies meet at the centre, pz = 2k = 2/sqrt 3 sigma_y;
- the closed form of the axis depth, D = I0(2 theta) - 1 + 2 int_0^theta I0(2t) dt, against
  the slip-line net built point by point (mean-chord rule), which must converge to it at
  second order in the angular step;
- the dies stop interacting at a/H = 1 / 8.7115; the paper (sec. 4.1.2) reads the curve as
  beginning to fall "at about a/H = 0.12".
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.integrate import quad
from scipy.special import i0

from powdercompact.paper import figures as F
from powdercompact.paper import slipline as S

PRANDTL_SY = (1 + math.pi / 2) * 2 / math.sqrt(3)  # 2.96850 sigma_y


def test_non_interacting_dies_give_prandtls_pressure():
    assert PRANDTL_SY == pytest.approx(2.968500, abs=1e-6)
    np.testing.assert_allclose(S.block_pressure([0.01, 0.05, 0.1, 0.114]), PRANDTL_SY,
                               rtol=1e-12)


def test_dies_as_wide_as_the_block_is_high_give_the_plane_strain_yield_stress():
    assert float(S.block_pressure(1.0)) == pytest.approx(2 / math.sqrt(3), rel=1e-12)
    assert S.hill_field(0.0) == pytest.approx((1.0, 1.0), abs=1e-15)


def test_curve_falls_monotonically_and_is_continuous_at_the_transition():
    x = np.linspace(0.005, 1.0, 400)
    p = S.block_pressure(x)
    assert np.all(np.diff(p) <= 1e-12)
    crit = 1 / S.critical_ratio()
    assert float(S.block_pressure(crit * 1.001)) == pytest.approx(PRANDTL_SY, rel=2e-3)
    assert np.isnan(S.block_pressure([0.0, 1.2])).all()  # outside the drawn range


def test_transition_where_the_paper_sees_the_curve_fall():
    ratio = S.critical_ratio()
    assert ratio == pytest.approx(8.7115, abs=1e-4)  # closed form, brentq to 1e-14 in theta
    assert 1 / ratio == pytest.approx(0.12, abs=0.01)  # paper, sec. 4.1.2: "about 0.12"


def test_struve_form_of_the_integral_of_i0():
    for t in (0.2, 0.8, 1.5):
        assert S._j(t) == pytest.approx(quad(lambda s: i0(2 * s), 0, t)[0], rel=1e-12)


def test_slip_line_net_converges_to_the_closed_form_at_second_order():
    theta = 1.4  # past the critical fan angle 1.3507
    errors = []
    for n in (70, 140, 280):
        phi, depth = S.net_axis_depth(theta, n)
        errors.append(np.max(np.abs(depth - S.axis_depth(phi))))
    rates = np.log2(np.array(errors[:-1]) / np.array(errors[1:]))
    assert errors[-1] < 1e-5 * S.axis_depth(theta)  # relative to the depth, step 0.005 rad
    np.testing.assert_allclose(rates, 2.0, atol=0.1)


def test_fig6b_draws_the_slip_line_curve(tmp_path):
    f = F.fig6b(None, None, tmp_path / "fig6b.png")
    rows = [r.split(",") for r in (tmp_path / "fig6b.csv").read_text().splitlines()[1:]]
    block = [(float(r[1]), float(r[2])) for r in rows if r[0].startswith("slip-line")]
    assert len(block) == 200 and block[-1] == pytest.approx((1.0, 2 / math.sqrt(3)))
    assert block[0][1] == pytest.approx(PRANDTL_SY)
    assert f.missing == ["sphere run", "cylinder (plane strain) run"]

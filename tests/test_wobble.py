"""The saw-tooth measures (studies/wobble.py) on histories whose answer is known."""

from __future__ import annotations

import numpy as np
import pytest

from powdercompact.studies.wobble import contact_wobble, largest_jump, wobble

X = np.linspace(0.0, 0.5, 501)  # rows every 1e-3 in -Ez


def test_a_quadratic_history_has_no_wobble():
    assert wobble(X, 2.0 + X - 3.0 * X**2) < 1e-12


def test_alternating_rows_wobble_by_their_amplitude():
    """y = 1 +- A on alternate rows: a fit over 51 rows runs through 1 (to A/51), so the
    deviation is A / 1 to within 2 A / 51."""
    A = 0.05
    y = 1.0 + A * (-1.0) ** np.arange(len(X))
    assert abs(wobble(X, y) - A) < 2 * A / 51 * 1.5


def test_a_tooth_is_measured_relative_to_the_fit():
    """One row 10 % above a smooth history (y = 2 + x) stands out by about 10 % of the fit there
    (the fit is pulled towards it by 1/51 of its height)."""
    y = 2.0 + X
    y[250] *= 1.1
    assert 0.09 < wobble(X, y) < 0.1


def test_too_few_rows_give_nan_and_nan_rows_are_dropped():
    assert np.isnan(wobble(X[::30], 1.0 + X[::30]))  # windows of 2 rows
    y = 1.0 + X.copy()
    y[::7] = np.nan
    assert wobble(X, y) < 1e-12


def test_the_largest_jump_is_between_rows_inside_the_span():
    x = np.array([0.01, 0.04, 0.05, 0.06, 0.49])
    y = np.array([5.0, 1.0, 1.2, 1.1, 9.0])  # the jumps to and from rows outside do not count
    assert np.isclose(largest_jump(x, y), 0.2)


def test_contact_wobble_reads_history_columns_against_minus_ez():
    cols = {"Ez": -X, "pz_sy": 3.0 - X, "Sz_sy": 0.1 + X**2, "Sm_sy": 0.2 + X,
            "a_R0": np.sqrt(X + 0.01)}
    w = contact_wobble(cols)
    assert set(w) == {"pz_sy", "Sz_sy", "Sm_sy", "a_R0", "pz_jump"}
    assert w["pz_sy"] < 1e-12 and w["Sz_sy"] < 1e-12 and w["Sm_sy"] < 1e-12
    assert w["a_R0"] < 1e-3
    assert np.isclose(w["pz_jump"], 1e-3 / (3.0 - 0.479))  # the last pair: smallest pz


def test_the_trend_at_a_point_is_the_curve_without_its_teeth():
    """trend_at on q = 0.5 + x - 2 x^2 sampled every 2.5e-4: q(0.15) to 1e-7 (the linear
    interpolation between rows errs by h^2 |q''| / 8 = 3e-8), also with 50 extra rows bunched
    near 0.14 (the fit is weighted by strain, not by rows); with a zero-mean sawtooth of size
    0.02 and period 0.005 or 0.01 added, q(0.15) to within 2.5 % of the tooth's size (linear
    interpolation across each drop shifts its mean by half a row spacing over the period)."""
    from powdercompact.studies.wobble import trend_at

    x = np.linspace(0.0, 0.3, 1201)
    q = 0.5 + x - 2.0 * x**2
    exact = 0.5 + 0.15 - 2.0 * 0.15**2
    assert trend_at(x, q, 0.15) == pytest.approx(exact, abs=1e-7)
    bunched = np.sort(np.concatenate([x[::10], 0.14 + 0.001 * np.linspace(0.01, 0.99, 50)]))
    assert trend_at(bunched, 0.5 + bunched - 2.0 * bunched**2, 0.15) == pytest.approx(
        exact, abs=1e-5)
    for period in (0.005, 0.01):
        saw = (x / period) % 1.0 - 0.5
        assert abs(trend_at(x, q + 0.02 * saw, 0.15) - exact) <= 0.025 * 0.02

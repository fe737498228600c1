"""pz, Sz and a against their mesh-converged values (studies/contact_accuracy.py).

The machinery on histories whose answer is known (default run), then the estimate on the
uniaxial example scene itself (slow): the numbers are docs/theory.md section 9, "Accuracy
against the mesh-converged values".
"""

from __future__ import annotations

import numpy as np
import pytest

from powdercompact.studies.contact_accuracy import STRAINS, accuracy

X = np.linspace(0.0, 0.5, 501)


def _history(e):
    """A history whose every column is its exact value times (1 + e)."""
    exact = {"pz_sy": 3.0 - 2.0 * X, "Sz_sy": 0.1 + X, "a_R0": np.sqrt(X + 0.01)}
    cols = {k: v * (1.0 + e) for k, v in exact.items()}
    cols["Ez"] = -X
    return cols, exact


def test_an_error_of_order_0p8_is_extrapolated_away():
    """Relative errors 0.3 h^0.8 with h = 1, 1/2, 1/4: observed order 0.8 (inside [0.5, 1], Q4's
    formal order), the extrapolation exact, the finest value 0.3 / 4^0.8 = 9.90 % off it and
    its band 1.25 times that."""
    histories = [_history(0.3 * h**0.8)[0] for h in (1.0, 0.5, 0.25)]
    exact = _history(0.0)[1]
    rows = accuracy(histories)
    assert len(rows) == 3 * len(STRAINS)
    for r in rows:
        want = float(np.interp(r["strain"], X, exact[r["column"]]))
        assert r["behaviour"] == "monotone" and r["order"] == pytest.approx(0.8, abs=1e-9)
        assert r["extrapolated"] == pytest.approx(want, rel=1e-9)
        assert r["distance"] == pytest.approx(0.3 / 4**0.8, rel=1e-9)
        assert r["band"] == pytest.approx(1.25 * 0.3 / 4**0.8, rel=1e-9)  # Fs = 1.25


def test_a_history_alternating_between_meshes_is_oscillatory():
    """Values 6 % up, 3 % down, 1.5 % up: no order; the band is the largest change (9 %)
    over the finest value."""
    hist = [_history(e)[0] for e in (0.06, -0.03, 0.015)]
    for r in accuracy(hist):
        assert r["behaviour"] == "oscillatory"
        assert r["distance"] == 0.0 and r["band"] == pytest.approx(0.09 / 1.015, rel=1e-9)

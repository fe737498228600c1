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


def test_read_on_the_trends_the_teeth_of_each_mesh_drop_out():
    """Relative errors 0.1 h on h = 1, 1/2, 1/4, times a zero-mean tooth of 4 % h peak to peak
    and period 0.0125 h in -Ez, at phases 0, 0.6, 0.3 (rows every 1e-3; each mesh's teeth fall
    elsewhere, as on the real ladders): read on the rows no triple is monotone; read on the
    trends (``trend=True``, ``studies.wobble.trend_at``: a whole number of teeth in each
    window) every one has order 1 within 0.15 and its extrapolation within 0.3 % of the exact
    value (what is left: linear interpolation across each drop of the finest teeth, 3 rows a
    period)."""
    def toothed(h, phase):
        cols, exact = _history(0.1 * h)
        saw = (X / (0.0125 * h) + phase) % 1.0 - 0.5
        for k in exact:
            cols[k] = cols[k] * (1.0 + 0.04 * h * saw)
        return cols

    histories = [toothed(h, ph) for h, ph in ((1.0, 0.0), (0.5, 0.6), (0.25, 0.3))]
    exact = _history(0.0)[1]
    assert all(r["behaviour"] != "monotone" for r in accuracy(histories))
    for r in accuracy(histories, trend=True):
        want = float(np.interp(r["strain"], X, exact[r["column"]]))
        assert r["order"] == pytest.approx(1.0, abs=0.15)
        assert r["extrapolated"] == pytest.approx(want, rel=3e-3)


def test_a_history_alternating_between_meshes_is_oscillatory():
    """Values 6 % up, 3 % down, 1.5 % up: no order; the band is the largest change (9 %)
    over the finest value."""
    hist = [_history(e)[0] for e in (0.06, -0.03, 0.015)]
    for r in accuracy(hist):
        assert r["behaviour"] == "oscillatory"
        assert r["distance"] == 0.0 and r["band"] == pytest.approx(0.09 / 1.015, rel=1e-9)

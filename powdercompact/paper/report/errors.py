"""Each number of the report with its discretisation error and a verdict that uses both.

The checks are run again on the runs moved to the ends of their error bands
(:func:`powdercompact.paper.errors.scaled`: every estimated column times 1 +- its relative
error; each run up or down, every combination). A number's error is the largest change of its
value, and its verdict with the error is "yes" when it is within the bound at every end, "no"
when at none, "cannot tell" otherwise. A number no calibrated column reaches has no estimate
(the minimum's location, the cylinder, the yield surfaces).
"""

from __future__ import annotations

import itertools
import math

from powdercompact.paper.errors import scaled

WITH_ERROR = {True: "yes", False: "**no**", None: "cannot tell"}


def with_errors(rows: list[dict], roles: dict, surfaces: dict, check) -> list[dict]:
    """``rows`` with ``error`` (largest change of the value, or None) and ``within_error``
    ("yes", "**no**", "cannot tell", or None without an estimate); ``check`` is
    validation_rows (roles, surfaces) -> rows, run on every combination of band ends."""
    moved = {k: (scaled(h, +1.0), scaled(h, -1.0)) for k, h in roles.items()}
    moved = {k: v for k, v in moved.items() if v[0] is not None}
    ends = []
    for signs in itertools.product((0, 1), repeat=len(moved)):
        varied = {**roles, **{k: moved[k][s] for k, s in zip(moved, signs, strict=True)}}
        ends.append({r["quantity"]: r for r in check(varied, surfaces)})
    out = []
    for r in rows:
        others = [e[r["quantity"]] for e in ends if r["quantity"] in e]
        change = _change(r, others)
        verdicts = {r["within"], *(o["within"] for o in others)}
        if change is None or r["within"] is None or None in verdicts:
            out.append({**r, "error": change, "within_error": None})
            continue
        both = True if verdicts == {True} else False if verdicts == {False} else None
        out.append({**r, "error": change, "within_error": WITH_ERROR[both]})
    return out


def _change(row, others) -> float | None:
    """The largest change of the row's first value over the band ends; None if it does not
    move (no estimate reaches it) or it has no value."""
    if not row.get("value") or not others:
        return None
    v = row["value"][0]
    changes = [abs(o["value"][0] - v) for o in others if o.get("value")]
    big = max(changes, default=0.0)
    return big if big > 0 and math.isfinite(big) else None

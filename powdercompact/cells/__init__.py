"""The unit cells: one particle of a regular array between rigid walls (docs/theory.md).

``model_2d`` and ``measures_2d``: the axisymmetric and plane-strain cells of the paper (their
model, and the measures eqs. 1-7 from its walls and surface); ``model_3d`` and
``measures_3d``: the simple cubic, BCC and FCC octants and their per-contact measures. The
measures are pure functions of positions and wall forces; the models build a scene's mesh,
walls and symmetry conditions and call them.
"""

"""The assembled tangent by central differences of the assembled force, column by column
(step h = 1e-6 max |u|): what the tangent tests of every element family compare against."""

import numpy as np


def central_difference_tangent(system, u, state) -> np.ndarray:
    """dense dF/du of ``system.evaluate`` at (u, state), one column per dof."""
    h = 1e-6 * np.max(np.abs(u))
    K_fd = np.empty((system.n_dofs, system.n_dofs))
    for j in range(system.n_dofs):
        du = np.zeros_like(u)
        du[j] = h
        f_plus = system.evaluate(u + du, state, tangent=False)[0]
        f_minus = system.evaluate(u - du, state, tangent=False)[0]
        K_fd[:, j] = (f_plus - f_minus) / (2.0 * h)
    return K_fd

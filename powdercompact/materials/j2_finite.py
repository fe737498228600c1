"""Finite-strain J2 plasticity: exponential-map return on the logarithmic elastic strain.

Multiplicative split F = F_e F_p, b_e = F_e F_e^T = F Cp^-1 F^T; with the Hencky energy the
return is the small-strain radial return on 1/2 ln(b_e_trial) and is exactly plastically
incompressible and objective (Simo 1992; de Souza Neto, Peric & Owen 2008, Box 14.3).
"""

from __future__ import annotations

import numpy as np

from powdercompact.materials.base import MATERIALS, Response
from powdercompact.materials.elastic import log_strain, piola_response
from powdercompact.materials.j2_3d_compiled import j2_3d_update
from powdercompact.materials.j2_section_compiled import j2_section_update
from powdercompact.materials.j2_small import (
    YIELD_TOL,
    J2SmallStrain,
    radial_return,
    radial_return_principal,
)
from powdercompact.materials.section import (
    SECTION_COMPONENTS,
    block_trial,
    det2,
    from_eig2,
    join,
    mt,
    principal_stress_to_P,
    principal_tangent,
    section_tangent,
    split,
)
from powdercompact.materials.tensors import I2, ddot44, from_eig, transpose


def unimodular_sym(A):
    """sym(A) det(A)^(-1/3): keeps det(Cp^-1) = 1 to round-off over many increments."""
    A = 0.5 * (A + transpose(A))
    return A / np.cbrt(np.linalg.det(A))[..., None, None]


@MATERIALS.register
class J2(J2SmallStrain):
    """Elastic-perfectly-plastic (or linearly hardening) von Mises solid, small and finite strain.

    State: "eps_p" (..., 3, 3) small-strain plastic strain, "Cp_inv" (..., 3, 3) inverse plastic
    right Cauchy-Green tensor (I initially, det 1), "alpha" (...) accumulated plastic strain.
    Each kinematics updates its own keys and passes the other's through unchanged; the
    effective plastic strain (base.plastic_strain) uses -1/2 ln Cp^-1 at finite strain.
    """

    name = "j2"

    def initial_state(self, shape):
        state = super().initial_state(shape)
        state["Cp_inv"] = np.broadcast_to(I2, tuple(shape) + (3, 3)).copy()
        return state

    def update_finite(self, F, state):
        """Box 14.3, the plastic points picked by the radial-return mask.

        1. elastic_predictor: b_e_trial = F Cp^-1 F^T, eps_e_trial = 1/2 ln(b_e_trial)
        2. return_mapping: radial return (Box 7.3) on eps_e_trial -> tau_dev = s, beta, alpha;
           eps_e = tr(eps_e_trial)/3 I + beta dev(eps_e_trial) (coaxial with b_e_trial)
        3. plastic_update: b_e = exp(2 eps_e), Cp^-1 = F^-1 b_e F^-T (det kept at 1)
        4. stress_and_tangent: P_dev = tau_dev F^-T; dtau = D_alg : 1/2 L : db_e_trial,
           db_e_trial = dF Cp^-1 F^T + F Cp^-1 dF^T, dP = dtau F^-T - tau F^-T dF^T F^-T
        """
        # 1. elastic_predictor
        Cp_inv = state["Cp_inv"]
        A = np.matmul(F, Cp_inv)
        trial = log_strain(np.matmul(A, transpose(F)))
        # 2. return_mapping
        law = self.linearised_law(trial.eps, state["alpha"])
        ret = radial_return(trial.eps, state["alpha"], self.G, *law)
        # 3. plastic_update
        Finv = np.linalg.inv(F)
        Cp_inv_new = self._plastic_update(Finv, trial, ret, Cp_inv)
        # 4. stress_and_tangent
        P, dP = piola_response(Finv, A, ret.s, ddot44(ret.tangent, trial.L))
        return Response(P, dP, {**state, "Cp_inv": Cp_inv_new, "alpha": ret.alpha})

    @staticmethod
    def _plastic_update(Finv, trial, ret, Cp_inv):
        """Step 3 at the plastic points (principal eps_e, b_e, Cp^-1); elastic ones keep theirs."""
        p = ret.plastic
        eps_trial = 0.5 * np.log(trial.lam[p])  # principal trial strains (m, 3)
        mean = eps_trial.mean(axis=-1, keepdims=True)
        eps_e = mean + ret.beta[p][..., None] * (eps_trial - mean)
        b_e = from_eig(np.exp(2.0 * eps_e), trial.n[p])
        Cp_inv = Cp_inv.copy()
        Cp_inv[p] = unimodular_sym(np.matmul(np.matmul(Finv[p], b_e), transpose(Finv[p])))
        return Cp_inv

    def update_section(self, F, state, section):
        """update_finite on block tensors (materials.section): the same four steps, with the
        return on principal values and the tangent on the section's components of F."""
        Cp_inv = state["Cp_inv"]
        trial = block_trial(F, Cp_inv)
        law = self.linearised_law(trial.eps, state["alpha"])
        ret = radial_return_principal(trial.eps, state["alpha"], self.G, *law)
        Cp_inv_new = _plastic_update_section(trial, ret, Cp_inv)
        P = principal_stress_to_P(ret.s, trial)
        K = section_tangent(principal_tangent(ret.D3, ret.shear, trial), P, trial, section)
        return Response(P, K, {**state, "Cp_inv": Cp_inv_new, "alpha": ret.alpha}, section)

    @property
    def compiled_section_update(self) -> bool:
        """Whether update_section_compiled serves this material: the linear law only (a
        subclass with its own linearised_law, a power law say, takes the numpy path)."""
        return type(self).linearised_law is J2SmallStrain.linearised_law

    def update_section_compiled(self, F, state, section):
        """update_section by one compiled loop over the points (materials.j2_section_compiled),
        the same steps and yield test; the numpy update_section is its reference. Section "3d"
        (no blocks): the 3x3 loop of materials.j2_3d_compiled, the tangent on the nine
        components of F, with update_finite as its reference."""
        shape = F.shape[:-2]
        n = int(np.prod(shape))
        args = (np.ascontiguousarray(F).reshape(n, 3, 3),
                np.ascontiguousarray(state["Cp_inv"]).reshape(n, 3, 3),
                np.ascontiguousarray(state["alpha"], dtype=float).reshape(n),
                float(self.G), float(self.H), float(self.sigma_y), YIELD_TOL)
        if section == "3d":
            n_c = 9
            P, K, Cp_inv, alpha = j2_3d_update(*args)
        else:
            n_c = len(SECTION_COMPONENTS[section][0])
            P, K, Cp_inv, alpha = j2_section_update(*args, n_c)
        new = {**state, "Cp_inv": Cp_inv.reshape(shape + (3, 3)), "alpha": alpha.reshape(shape)}
        return Response(P.reshape(shape + (3, 3)), K.reshape(shape + (n_c, n_c)), new, section)


def _plastic_update_section(trial, ret, Cp_inv):
    """Step 3 on blocks: b_e = exp(2 eps_e) coaxial with b_e_trial, Cp^-1 = F^-1 b_e F^-T."""
    p = ret.plastic
    eps = trial.eps[p]
    mean = eps.mean(axis=-1, keepdims=True)
    b_e = np.exp(2.0 * (mean + ret.beta[p][..., None] * (eps - mean)))
    eig = type(trial.eig)(*(x[p] for x in trial.eig))
    Fi2, fi3 = split(trial.Finv[p])
    C2 = np.matmul(np.matmul(Fi2, from_eig2(b_e[..., :2], eig)), mt(Fi2))
    C2 = 0.5 * (C2 + mt(C2))
    c3 = b_e[..., 2] * fi3**2
    scale = np.cbrt(det2(C2) * c3)
    Cp_inv = Cp_inv.copy()
    Cp_inv[p] = join(C2 / scale[..., None, None], c3 / scale)
    return Cp_inv

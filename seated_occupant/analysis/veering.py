"""Veering of modes 4 and 5 over the seat spring k2 and the neck spring kt2 (paper Figures 7 and 8).

Frequencies on a (k2, kt2) grid from 1/1000 to 2 x baseline, and the veering index of du Bois, Adhikari
and Lieven (2011) that the paper's Equations 14-19 state (with their printing slips put right: ``M`` in
Eq. 15 is the mass matrix, Eq. 19 is ``phi_i^T (dK/da - lambda_i dM/da) phi_i``). For mass-normalised
modes ``phi`` with eigenvalues ``lambda`` and a parameter ``a``:

    alpha_ij = phi_j^T (K' - lambda_i M') phi_i              modal coupling (Eq. 17)
    sigma_i  = phi_i^T (K' - lambda_i M') phi_i              eigenvalue sensitivity (Eq. 19)
    phi_i'   = -1/2 (phi_i^T M' phi_i) phi_i + sum_{k != i} alpha_ik / (lambda_i - lambda_k) phi_k   (Eq. 16)
    MDF_ij   = (phi_i'^T M phi_j)^2 / (phi_i'^T M phi_i')    modal dependence factor (Eq. 15)
    CSQ_ij   = alpha_ij^2 / (alpha_ij^2 + ((sigma_j - sigma_i) / 2)^2)   cross-sensitivity quotient (Eq. 18)
    VI_ij    = MDF_ij CSQ_ij MDF_ji                          veering index (Eq. 14), in [0, 1]

The eigenvector derivative uses every mode (the full modal expansion; with only the pair, MDF would be
1 for any stiffness parameter). VI is unchanged by rescaling ``a``, so it is computed per unit of
``ln a``; the matrix derivatives are forward differences of the assembled matrices (relative step 1e-5:
the index needs the derivative to a few digits, not more, and this costs one assembly per parameter).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING, Any, cast

import numpy as np

from seated_occupant.analysis import budget
from seated_occupant.analysis.parametric import batched_modes, linear_matrices

if TYPE_CHECKING:
    from seated_occupant.occupant.parameters import OccupantParameters

__all__ = ["VEERING_PARAMETERS", "VeeringStudy", "veering_index", "veering_study"]

VEERING_PARAMETERS = ("seat_spring_2_stiffness", "neck_torsional_stiffness")


def veering_index(mass: np.ndarray, shapes: np.ndarray, eigenvalues: np.ndarray, d_stiffness: np.ndarray,
                  d_mass: np.ndarray | None = None, *, pair: tuple[int, int] = (3, 4)) -> np.ndarray:
    """Veering index VI_ij (n,) of modes ``pair`` (0-based) for a batch of systems.

    Args:
        mass: (n, d, d) mass matrices; shapes: (n, d, d) mass-normalised modes as columns; eigenvalues:
            (n, d) in 1/s^2; d_stiffness, d_mass: (n, d, d) derivatives with respect to the parameter.
    """
    i, j = pair
    d_mass = np.zeros_like(d_stiffness) if d_mass is None else d_mass
    n, d = eigenvalues.shape

    def coupling(a: int) -> np.ndarray:
        # (n, d): alpha_{a k} = phi_k^T (K' - lambda_a M') phi_a for every k.
        operator = d_stiffness - eigenvalues[:, a, None, None] * d_mass
        return cast("np.ndarray", np.einsum("nrk,nrs,ns->nk", shapes, operator, shapes[:, :, a]))

    def mdf(a: int, b: int, alpha_a: np.ndarray) -> np.ndarray:
        gap = eigenvalues[:, a, None] - eigenvalues
        coefficients = np.where(np.arange(d) == a, 0.0, alpha_a / np.where(np.arange(d) == a, 1.0, gap))
        self_term = -0.5 * np.einsum("nr,nrs,ns->n", shapes[:, :, a], d_mass, shapes[:, :, a])
        coefficients[:, a] = self_term
        # phi_a' = shapes @ coefficients; with mass-normalised shapes, phi_a'^T M phi_k = coefficient k.
        return cast("np.ndarray", coefficients[:, b] ** 2 / np.sum(coefficients ** 2, axis=1))

    alpha_i, alpha_j = coupling(i), coupling(j)
    sigma_i, sigma_j = alpha_i[:, i], alpha_j[:, j]
    a_ij = alpha_i[:, j]
    csq = a_ij ** 2 / (a_ij ** 2 + (0.5 * (sigma_j - sigma_i)) ** 2)
    return cast("np.ndarray", mdf(i, j, alpha_i) * csq * mdf(j, i, alpha_j))


@dataclass(frozen=True)
class VeeringStudy:
    """Modes 4 and 5 over the grid ``factors_k2`` (a,) x ``factors_kt2`` (b,) of baseline multiples.

    ``frequencies_hz`` (a, b, 5); ``veering_index[name]`` (a, b) for each parameter name.
    """

    factors_k2: np.ndarray
    factors_kt2: np.ndarray
    baseline: tuple[float, float]
    frequencies_hz: np.ndarray
    veering_index: dict[str, np.ndarray]

    def gap_hz(self) -> np.ndarray:
        """(a, b) f5 - f4, Hz."""
        return cast("np.ndarray", self.frequencies_hz[..., 4] - self.frequencies_hz[..., 3])

    def as_dict(self) -> dict[str, Any]:  # Any: JSON/YAML-ready values of mixed types
        """JSON-ready (factors of the baseline, Hz, unit-free indices)."""
        def clean(a: np.ndarray) -> Any:  # Any: JSON-ready values of mixed types
            return np.where(np.isfinite(a), a, np.nan).tolist()

        gap = self.gap_hz()
        where = np.unravel_index(int(np.nanargmin(gap)), gap.shape)
        return {
            "parameters": list(VEERING_PARAMETERS), "baseline": list(self.baseline),
            "factors_k2": self.factors_k2.tolist(), "factors_kt2": self.factors_kt2.tolist(),
            "f4_hz": clean(self.frequencies_hz[..., 3]), "f5_hz": clean(self.frequencies_hz[..., 4]),
            "veering_index": {k: clean(v) for k, v in self.veering_index.items()},
            "smallest_gap": {"hz": float(gap[where]), "factor_k2": float(self.factors_k2[where[0]]),
                             "factor_kt2": float(self.factors_kt2[where[1]])},
        }


def veering_study(params: OccupantParameters, *, factors_k2: np.ndarray | None = None,
                  factors_kt2: np.ndarray | None = None, step: float = 1e-5) -> VeeringStudy:
    """Frequencies and veering indices of modes 4 and 5 over the (k2, kt2) grid."""
    fa = np.geomspace(1e-3, 2.0, 41) if factors_k2 is None else np.asarray(factors_k2, float)
    fb = np.geomspace(1e-3, 2.0, 41) if factors_kt2 is None else np.asarray(factors_kt2, float)
    budget.require(f"veering: a {fa.size} x {fb.size} grid", 3 * fa.size * fb.size, budget.MAX_LINEAR_ANALYSES,
                   "linear analyses", parameters=("factors_k2", "factors_kt2"))
    k2, kt2 = (getattr(params, name) for name in VEERING_PARAMETERS)
    grid = [(a, b) for a in fa for b in fb]
    # Each grid point, then each point with one parameter stepped up (forward differences).
    scales = [(1.0, 1.0), (1 + step, 1.0), (1.0, 1 + step)]
    variants = [params.replace(seat_spring_2_stiffness=k2 * a * sa, neck_torsional_stiffness=kt2 * b * sb)
                for sa, sb in scales for a, b in grid]
    mass, stiffness, _ = linear_matrices(variants)
    n = len(grid)
    m0, k0 = mass[:n], stiffness[:n]
    frequencies, shapes, eigenvalues = batched_modes(m0, k0)
    denominator = np.log1p(step)
    indices = {}
    for p, name in enumerate(VEERING_PARAMETERS):
        up = 1 + p
        dk = (stiffness[up * n:(up + 1) * n] - k0) / denominator
        dm = (mass[up * n:(up + 1) * n] - m0) / denominator
        with np.errstate(invalid="ignore", divide="ignore"):
            vi = veering_index(m0, shapes, eigenvalues, dk, dm)
        vi[~np.all(eigenvalues >= 0, axis=1)] = np.nan
        indices[name] = vi.reshape(fa.size, fb.size)
    return VeeringStudy(factors_k2=fa, factors_kt2=fb, baseline=(k2, kt2),
                        frequencies_hz=frequencies.reshape(fa.size, fb.size, -1), veering_index=indices)

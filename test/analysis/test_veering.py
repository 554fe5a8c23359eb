"""Veering index (Eq. 14-19) on a two-mass system with an analytic answer, and on the occupant (Figs. 7-8)."""

from __future__ import annotations

import numpy as np
import pytest

from seated_occupant.analysis.parametric import batched_modes
from seated_occupant.analysis.veering import VEERING_PARAMETERS, veering_index, veering_study
from seated_occupant.occupant.parameters import Backrest, OccupantParameters


def _two_mass(k1: np.ndarray, k2: float = 1.0, kc: float = 0.01) -> tuple[np.ndarray, np.ndarray]:
    n = k1.size
    mass = np.broadcast_to(np.eye(2), (n, 2, 2)).copy()
    stiffness = np.zeros((n, 2, 2))
    stiffness[:, 0, 0] = k1 + kc
    stiffness[:, 1, 1] = k2 + kc
    stiffness[:, 0, 1] = stiffness[:, 1, 0] = -kc
    return mass, stiffness


def test_two_masses_veer_where_the_uncoupled_frequencies_cross() -> None:
    # M = I, K = [[k1 + kc, -kc], [-kc, k2 + kc]], parameter k1: at k1 = k2 the modes are (1, +-1)/sqrt 2,
    # both eigenvalue sensitivities are 1/2, so CSQ = 1, and with two modes MDF = 1: VI = 1. Far away the
    # modes are localised, the coupling alpha -> 0: VI -> 0.
    k1 = np.array([0.2, 1.0, 5.0])
    mass, stiffness = _two_mass(k1)
    _, shapes, eigenvalues = batched_modes(mass, stiffness)
    d_stiffness = np.zeros_like(stiffness)
    d_stiffness[:, 0, 0] = 1.0
    vi = veering_index(mass, shapes, eigenvalues, d_stiffness, pair=(0, 1))
    assert vi[1] == pytest.approx(1.0, abs=1e-9)
    assert vi[0] < 0.01 and vi[2] < 0.01


@pytest.fixture(scope="module")
def study():
    grid = np.linspace(1e-3, 2.0, 41)
    return veering_study(OccupantParameters(backrest=Backrest.FIXED), factors_k2=grid, factors_kt2=grid)


@pytest.mark.parametrize("axis", [0, 1])
def test_modes_4_and_5_approach_and_turn_away_without_crossing(study, axis: int) -> None:
    gap = study.gap_hz()
    cut = gap[:, 25] if axis == 0 else gap[20, :]  # through kt2 = 1.25 x / k2 = 1 x baseline
    assert np.all(study.gap_hz() > 0)  # never cross anywhere on the grid
    i = int(np.argmin(cut))
    assert 0 < i < cut.size - 1 and cut[i] < 0.25 * min(cut[0], cut[-1])
    vi = study.veering_index[VEERING_PARAMETERS[axis]]
    vi_cut = vi[:, 25] if axis == 0 else vi[20, :]
    assert abs(int(np.nanargmax(vi_cut)) - i) <= 2 and np.nanmax(vi_cut) > 0.5
    finite = vi_cut[np.isfinite(vi_cut)]  # a neck spring near zero cannot hold the head: no modes there
    assert finite[0] < 0.05 and finite[-1] < 0.05

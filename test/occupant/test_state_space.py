"""LinearModel.state_space: the first-order form of the same linear model, checked against its own
second-order solution and against the undamped modes."""

from __future__ import annotations

import numpy as np
import pytest

from seated_occupant.occupant.linear import LinearModel, linearize, natural_modes
from seated_occupant.occupant.model import build_model
from seated_occupant.occupant.parameters import OccupantParameters


@pytest.fixture(scope="module")
def linear() -> LinearModel:
    return linearize(build_model(OccupantParameters(backrest="fixed")))


@pytest.mark.parametrize("f_hz", [0.5, 2.0, 4.16, 9.0, 20.0])
def test_harmonic_response_equals_the_second_order_solution(linear: LinearModel, f_hz: float) -> None:
    a, b = linear.state_space()
    assert a.shape == (10, 10) and b.shape == (10, 2)
    w = 2 * np.pi * f_hz
    # Base motion zb = e^{jwt}: input vector (zb, zb') = (1, jw).
    state = np.linalg.solve(1j * w * np.eye(10) - a, b @ np.array([1.0, 1j * w]))
    direct = np.linalg.solve(-w**2 * linear.mass + 1j * w * linear.damping + linear.stiffness,
                             linear.base_stiffness + 1j * w * linear.base_damping)
    np.testing.assert_allclose(state[:5], direct, rtol=1e-10, atol=1e-14)
    np.testing.assert_allclose(state[5:], 1j * w * direct, rtol=1e-10, atol=1e-14)


def test_undamped_poles_are_the_natural_frequencies(linear: LinearModel) -> None:
    undamped = type(linear)(**{**linear.__dict__, "damping": np.zeros((5, 5))})
    a, _ = undamped.state_space()
    poles = np.linalg.eigvals(a)
    assert np.max(np.abs(poles.real)) < 1e-6 * np.max(np.abs(poles))
    frequencies = np.sort(np.abs(poles.imag))[::2] / (2 * np.pi)
    np.testing.assert_allclose(frequencies, natural_modes(linear).frequencies_hz, rtol=1e-9)


def test_damped_poles_are_stable(linear: LinearModel) -> None:
    a, _ = linear.state_space()
    assert np.all(np.linalg.eigvals(a).real < 0)

"""Tests of the periodic pseudo-spectral vorticity solver and the Lamb–Oseen vortex."""

import numpy as np
import pytest

from auvfleet.environment.navier_stokes import (
    lamb_oseen_velocity,
    lamb_oseen_vorticity,
    snapshot_times,
    solve_vorticity_periodic,
)


def _grid(length, n):
    x = np.arange(n) * (length / n)
    return np.meshgrid(x, x)


def _spectral_curl(u, v, length):
    """ω = ∂v/∂x − ∂u/∂y of periodic fields indexed [..., iy, ix], by FFT."""
    n = u.shape[-1]
    k = 2.0 * np.pi * np.fft.fftfreq(n, d=length / n)
    dvdx = np.fft.ifft(1j * k * np.fft.fft(v, axis=-1), axis=-1).real
    dudy = np.fft.ifft(1j * k[:, np.newaxis] * np.fft.fft(u, axis=-2), axis=-2).real
    return dvdx - dudy


def _centre_of_vorticity(omega, length):
    """Centre of a periodic vorticity blob from the phase of its first Fourier mode.

    For a blob that only translates, the phase shifts exactly with the blob, whatever its
    shape, and the periodic wrap needs no special care.
    """
    n = omega.shape[-1]
    phase = np.exp(2j * np.pi * np.arange(n) / n)
    cx = np.angle(np.sum(omega * phase[np.newaxis, :])) * length / (2.0 * np.pi)
    cy = np.angle(np.sum(omega * phase[:, np.newaxis])) * length / (2.0 * np.pi)
    return np.mod([cx, cy], length)


def _azimuthal(u, v, dx, dy):
    r = np.hypot(dx, dy)
    return (-u * dy + v * dx) / np.where(r > 0.0, r, 1.0)


# --- Lamb–Oseen analytic field ---------------------------------------------------------------


def test_lamb_oseen_velocity_is_the_azimuthal_profile():
    gamma, rc, nu, t = 40.0, 12.0, 0.5, 30.0
    a2 = rc**2 + 4.0 * nu * t
    r = np.array([0.5, 5.0, 12.0, 40.0, 200.0])
    theta = np.array([0.3, 1.7, 2.9, -2.0, 4.0])
    x, y = 10.0 + r * np.cos(theta), -5.0 + r * np.sin(theta)
    u, v = lamb_oseen_velocity(x, y, t, (10.0, -5.0), gamma, rc, nu)
    expected = gamma / (2 * np.pi * r) * (1 - np.exp(-(r**2) / a2))
    # Counter-clockwise for Γ > 0: velocity along (−sin θ, cos θ).
    np.testing.assert_allclose(u, -expected * np.sin(theta), rtol=1e-12)
    np.testing.assert_allclose(v, expected * np.cos(theta), rtol=1e-12)


def test_lamb_oseen_velocity_is_finite_and_zero_at_the_centre():
    u, v = lamb_oseen_velocity(np.array([3.0, 3.0 + 1e-9]), 4.0, 0.0, (3.0, 4.0), 50.0, 10.0, 0.5)
    assert u[0] == 0.0 and v[0] == 0.0
    # Solid-body rotation near the centre: v ≈ Γ/(2π r_c²)·r.
    np.testing.assert_allclose(v[1], 50.0 / (2 * np.pi * 100.0) * 1e-9, rtol=1e-6)


def test_lamb_oseen_vorticity_is_the_curl_of_the_velocity_and_holds_the_circulation():
    length, n = 400.0, 256
    gx, gy = _grid(length, n)
    centers = [(150.0, 210.0), (260.0, 180.0)]
    gammas, radii, nu, t = [35.0, -20.0], [14.0, 10.0], 0.5, 20.0
    u, v = lamb_oseen_velocity(gx, gy, t, centers, gammas, radii, nu)
    omega = lamb_oseen_vorticity(gx, gy, t, centers, gammas, radii, nu)
    h = length / n

    def d(f, axis):  # fourth-order central difference
        return (
            8 * (np.roll(f, -1, axis) - np.roll(f, 1, axis))
            - (np.roll(f, -2, axis) - np.roll(f, 2, axis))
        ) / (12 * h)

    inner = (slice(20, -20), slice(20, -20))
    # On a 1.56 m grid against cores ≥ 11.8 m the difference error is ~(h/a)⁴ ≈ 3e-4.
    curl = d(v, 1) - d(u, 0)
    np.testing.assert_allclose(curl[inner], omega[inner], atol=1e-3 * np.abs(omega).max())
    np.testing.assert_allclose(omega.sum() * h * h, sum(gammas), rtol=1e-6)


def test_lamb_oseen_rejects_bad_vortices():
    with pytest.raises(ValueError, match="core radii"):
        lamb_oseen_velocity(0.0, 0.0, 0.0, (0.0, 0.0), 1.0, 0.0, 0.5)
    with pytest.raises(ValueError, match="same vortices"):
        lamb_oseen_vorticity(0.0, 0.0, 0.0, [(0.0, 0.0), (1.0, 1.0)], [1.0], [1.0, 2.0], 0.5)
    with pytest.raises(ValueError, match="positive"):
        lamb_oseen_velocity(0.0, 0.0, -60.0, (0.0, 0.0), 1.0, 10.0, 0.5)


# --- snapshot times --------------------------------------------------------------------------


def test_snapshot_times_are_exact_multiples_and_end_at_t_end():
    np.testing.assert_array_equal(snapshot_times(400.0, 5.0), 5.0 * np.arange(81))
    t = snapshot_times(1.0, 0.1)
    assert t.size == 11 and t[-1] == pytest.approx(1.0, abs=1e-12)
    np.testing.assert_array_equal(snapshot_times(12.0, 5.0), [0.0, 5.0, 10.0, 12.0])
    np.testing.assert_array_equal(snapshot_times(0.0, 5.0), [0.0])
    with pytest.raises(ValueError):
        snapshot_times(10.0, 0.0)


# --- the solver ------------------------------------------------------------------------------


def test_solver_reproduces_lamb_oseen_decay():
    # One vortex, no background: the Lamb–Oseen vortex is an exact solution of 2-D NS.
    # Box effects (§2.3 of the paper, "periodic images aside"): the periodic square removes the mean
    # vorticity Γ/L², i.e. adds a uniform −Γ/L², which changes u_θ by −Γr/(2L²). Relative to
    # Γ/(2πr) that is πr²/L², 1.1 % at r = 3a for L = 1536 m and 0.54 % in L2 over r ≤ 3a.
    # The images themselves only enter at O((r/L)⁴), ~1e-5. Spacing 4 m against a core of
    # 18 m (30 m at the end) keeps the spectral truncation far below both.
    length, n = 1536.0, 384
    gamma, rc, nu, t_end = 50.0, 18.0, 0.5, 300.0
    centre = (length / 2, length / 2)
    gx, gy = _grid(length, n)
    omega0 = lamb_oseen_vorticity(gx, gy, 0.0, centre, gamma, rc, nu)
    t, u, v = solve_vorticity_periodic(omega0, length, nu, (0.0, 0.0), t_end, 100.0)
    np.testing.assert_array_equal(t, [0.0, 100.0, 200.0, 300.0])

    dx, dy = gx - centre[0], gy - centre[1]
    a_end = np.sqrt(rc**2 + 4 * nu * t_end)
    region = np.hypot(dx, dy) <= 3.0 * a_end
    exact = _azimuthal(*lamb_oseen_velocity(gx, gy, t_end, centre, gamma, rc, nu), dx, dy)
    frozen = _azimuthal(*lamb_oseen_velocity(gx, gy, 0.0, centre, gamma, rc, nu), dx, dy)
    solved = _azimuthal(u[-1], v[-1], dx, dy)

    def rel_l2(field):
        return np.linalg.norm((field - exact)[region]) / np.linalg.norm(exact[region])

    error = rel_l2(solved)
    assert error <= 0.01  # the issue asked ≤ 2 %, this test ≤ 1 %; measured 0.54 %
    # A solver that did not diffuse would sit at the t = 0 profile, 36 % away.
    assert error < 0.05 * rel_l2(frozen)
    # With the removed mean vorticity added back analytically, only O(1e-5) is left: the
    # remaining 0.5 % is entirely the box, not the solver.
    mean_correction = -gamma * np.hypot(dx, dy) / (2.0 * length**2)
    assert rel_l2(solved - mean_correction) <= 1e-4
    # The flow stays azimuthal: no radial velocity beyond the images' O(1e-5).
    radial = (u[-1] * dx + v[-1] * dy) / np.maximum(np.hypot(dx, dy), 1e-12)
    assert np.abs(radial[region]).max() <= 1e-4 * np.abs(exact[region]).max()


def test_background_advects_the_vortex_by_u_t():
    length, n = 512.0, 128
    gx, gy = _grid(length, n)
    omega0 = lamb_oseen_vorticity(gx, gy, 0.0, (200.0, 300.0), 40.0, 20.0, 0.5)
    background = (0.3, -0.2)
    t, u, v = solve_vorticity_periodic(omega0, length, 0.5, background, 200.0, 50.0)
    omega = _spectral_curl(u, v, length)
    for k in range(t.size):
        expected = np.mod(np.array([200.0, 300.0]) + np.array(background) * t[k], length)
        np.testing.assert_allclose(_centre_of_vorticity(omega[k], length), expected, atol=1e-6)
    # The peak vorticity decays as Γ/(π a²), unaffected by the drift.
    a2 = 20.0**2 + 4 * 0.5 * t[-1]
    assert omega[-1].max() == pytest.approx(40.0 / (np.pi * a2), rel=2e-2)


def test_background_is_galilean_for_interacting_vortices():
    # Three interacting vortices change shape a lot by t_end; with a background the result
    # must be the same flow shifted by U·t (here exactly (5, −2) grid cells).
    length, n = 256.0, 64
    gx, gy = _grid(length, n)
    omega0 = lamb_oseen_vorticity(
        gx,
        gy,
        0.0,
        [(100.0, 120.0), (150.0, 130.0), (128.0, 80.0)],
        [40.0, -30.0, 25.0],
        [15.0, 12.0, 18.0],
        0.05,
    )
    _, u_still, v_still = solve_vorticity_periodic(omega0, length, 0.05, (0.0, 0.0), 100.0, 100.0)
    _, u_moving, v_moving = solve_vorticity_periodic(
        omega0, length, 0.05, (0.2, -0.08), 100.0, 100.0
    )
    scale = np.abs(u_still[-1]).max()
    assert np.abs(u_still[-1] - u_still[0]).max() > 0.5 * scale  # the flow did evolve
    shift = dict(shift=(-2, 5), axis=(0, 1))
    np.testing.assert_allclose(u_moving[-1], np.roll(u_still[-1], **shift), atol=1e-5 * scale)
    np.testing.assert_allclose(v_moving[-1], np.roll(v_still[-1], **shift), atol=1e-5 * scale)


def test_time_stepping_is_fourth_order():
    length, n = 256.0, 64
    gx, gy = _grid(length, n)
    omega0 = lamb_oseen_vorticity(
        gx, gy, 0.0, [(100.0, 120.0), (150.0, 130.0)], [40.0, -30.0], [15.0, 12.0], 0.05
    )

    def final_u(cfl):
        return solve_vorticity_periodic(omega0, length, 0.05, (0.2, -0.08), 100.0, 100.0, cfl)[1][
            -1
        ]

    reference = final_u(0.05)
    errors = [np.abs(final_u(cfl) - reference).max() for cfl in (1.0, 0.5)]
    # Halving the step divides an RK4 error by 16; allow for the pre-asymptotic range.
    assert errors[0] / errors[1] > 10.0


def test_energy_decays_only_by_viscosity():
    # Four interacting vortices, nearly inviscid. With the 2/3 rule the truncated system
    # conserves energy exactly, so kinetic energy E = ½⟨u² + v²⟩ can only fall, and by the
    # viscous rate dE/dt = −ν⟨ω²⟩.
    length, n, nu = 512.0, 128, 1e-3
    gx, gy = _grid(length, n)
    omega0 = lamb_oseen_vorticity(
        gx,
        gy,
        0.0,
        [(200.0, 250.0), (260.0, 260.0), (230.0, 300.0), (300.0, 200.0)],
        [50.0, 50.0, -40.0, 30.0],
        [15.0, 15.0, 20.0, 18.0],
        nu,
    )
    t, u, v = solve_vorticity_periodic(omega0, length, nu, (0.1, 0.05), 400.0, 10.0)
    energy = 0.5 * np.mean(u**2 + v**2, axis=(1, 2))
    enstrophy = np.mean(_spectral_curl(u, v, length) ** 2, axis=(1, 2))
    assert np.all(np.diff(energy) <= 1e-12 * energy[0])
    assert np.abs(u[-1] - u[0]).max() > 0.5 * np.abs(u[0]).max()  # the flow did evolve
    predicted = -nu * np.diff(t) * 0.5 * (enstrophy[1:] + enstrophy[:-1])
    np.testing.assert_allclose(np.diff(energy), predicted, rtol=1e-2)


def test_solver_is_deterministic_and_keeps_velocity_divergence_free():
    length, n = 256.0, 64
    gx, gy = _grid(length, n)
    rng = np.random.default_rng(3)
    omega0 = lamb_oseen_vorticity(
        gx, gy, 0.0, rng.uniform(60, 200, (3, 2)), [30.0, -20.0, 10.0], [14.0, 12.0, 16.0], 0.5
    )
    first = solve_vorticity_periodic(omega0, length, 0.5, (0.1, 0.2), 60.0, 20.0)
    second = solve_vorticity_periodic(omega0, length, 0.5, (0.1, 0.2), 60.0, 20.0)
    for a, b in zip(first, second, strict=True):
        np.testing.assert_array_equal(a, b)
    _, u, v = first
    k = 2.0 * np.pi * np.fft.fftfreq(n, d=length / n)
    div = np.fft.ifft(1j * k * np.fft.fft(u, axis=-1), axis=-1).real
    div += np.fft.ifft(1j * k[:, np.newaxis] * np.fft.fft(v, axis=-2), axis=-2).real
    assert np.abs(div).max() <= 1e-12 * np.abs(u).max() / (length / n)


def test_solver_rejects_bad_input():
    with pytest.raises(ValueError, match="square"):
        solve_vorticity_periodic(np.zeros((8, 16)), 100.0, 0.5, (0.0, 0.0), 10.0, 5.0)
    with pytest.raises(ValueError, match="non-finite"):
        solve_vorticity_periodic(np.full((8, 8), np.nan), 100.0, 0.5, (0.0, 0.0), 10.0, 5.0)
    with pytest.raises(ValueError, match="nu"):
        solve_vorticity_periodic(np.zeros((8, 8)), 100.0, -1.0, (0.0, 0.0), 10.0, 5.0)

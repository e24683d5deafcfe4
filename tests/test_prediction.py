"""Prediction–correction (§3.1.3, §5.3): ARIMA forecasts, blends, collision odds."""

from __future__ import annotations

import warnings

import numpy as np
import pytest
from scipy.stats import ncx2
from statsmodels.tools.sm_exceptions import ConvergenceWarning
from statsmodels.tsa.arima.model import ARIMA

from auvfleet.environment.build import build_dynamic, build_environment, build_terrain
from auvfleet.environment.dynamic import DynamicModel, DynamicObstacles
from auvfleet.mission.prediction import (
    ArimaForecaster,
    PhysicsPrior,
    collision_probability,
    environment_state,
    physics_rollout,
    predict_environment_state,
    predict_obstacles,
)
from auvfleet.scenario import load_scenario
from auvfleet.scenario.load import parse_scenario

QUIET = DynamicModel(accel_noise_var=(0.0, 0.0, 0.0), velocity_noise=0.0, position_noise=0.0)
BOX = [[-1e4, 1e4], [-1e4, 1e4], [-1e4, 1e4]]


def flat(floor_z: float = -1e4):
    return lambda xy: np.full(np.shape(xy)[:-1], floor_z)


def ar_velocity(n: int, seed: int, m: int = 3) -> np.ndarray:
    """A noisy AR(1) velocity like the obstacles' (φ = 0.9 around a drift), (n, m)."""
    rng = np.random.default_rng(seed)
    drift = np.array([0.15, -0.1, 0.05, 0.0])[:m]
    v = np.zeros((n, m))
    for k in range(1, n):
        v[k] = 0.9 * v[k - 1] + drift + 0.22 * rng.standard_normal(m)
    return v


def direct_fit(y: np.ndarray, order=(1, 1, 0), trend="n"):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        return ARIMA(y, order=order, trend=trend).fit()


# --- agreement with statsmodels --------------------------------------------------------
@pytest.mark.parametrize(
    ("update", "order"),
    [("filter", (1, 1, 0)), ("filter", (1, 0, 0)), ("append", (1, 1, 0)), ("extend", (1, 1, 0))],
)
def test_forecast_agrees_with_direct_statsmodels(update, order):
    y = ar_velocity(100, seed=1)
    y[85, 1] = np.nan  # a missing observation among the appended ones
    trend = "c" if order[1] == 0 else "n"
    fc = ArimaForecaster(order=order, refit_every=1000, max_history=1000, update=update)

    f = fc.forecast(y[:80], 10, key="v")
    direct = [direct_fit(y[:80, j], order, trend) for j in range(3)]
    want = np.stack([r.get_forecast(10).predicted_mean for r in direct], axis=1)
    want_var = np.stack([r.get_forecast(10).var_pred_mean for r in direct], axis=1)
    assert f.methods == ("arima",) * 3
    np.testing.assert_allclose(f.mean, want, rtol=0, atol=1e-8)
    np.testing.assert_allclose(f.variance, want_var, rtol=1e-8, atol=1e-10)

    for t in range(81, 100):  # one new row per call: applied, never refitted
        f = fc.forecast(y[:t], 10, key="v")
    assert fc.n_fits == 3
    appended = [r.append(y[80:99, j], refit=False) for j, r in enumerate(direct)]
    want = np.stack([r.forecast(10) for r in appended], axis=1)
    want_var = np.stack([r.get_forecast(10).var_pred_mean for r in appended], axis=1)
    np.testing.assert_allclose(f.mean, want, rtol=0, atol=1e-8)
    np.testing.assert_allclose(f.variance, want_var, rtol=1e-8, atol=1e-10)
    assert np.all(np.diff(f.variance, axis=0) > 0)  # uncertainty grows with the horizon


def test_missing_values_inside_the_fit_window_agree_with_statsmodels():
    y = ar_velocity(70, seed=2, m=1)[:, 0]
    y[[20, 21, 40]] = np.nan
    y[-1] = np.nan  # the last row missing too: the forecast is still from the last row
    f = ArimaForecaster().forecast(y, 5)
    want = direct_fit(y).get_forecast(5)
    np.testing.assert_allclose(f.mean[:, 0], want.predicted_mean, atol=1e-8)
    np.testing.assert_allclose(f.variance[:, 0], want.var_pred_mean, rtol=1e-8)


# --- refit policy ------------------------------------------------------------------------
def test_refits_only_every_k_rows(monkeypatch):
    calls = []
    original = ARIMA.fit

    def counting_fit(self, *args, **kwargs):
        calls.append(self.endog.shape[0])
        return original(self, *args, **kwargs)

    monkeypatch.setattr(ARIMA, "fit", counting_fit)
    k, n = 7, 60
    y = ar_velocity(n, seed=3, m=2)
    fc = ArimaForecaster(refit_every=k, max_history=1000)
    assert fc.min_obs == 11  # d + max(10, 3·(p + q + 1)) for (1, 1, 0)
    for t in range(1, n + 1):
        f = fc.forecast(y[:t], 4, key="a")
        assert f.methods == (("short",) * 2 if t < fc.min_obs else ("arima",) * 2)
    fit_at = list(range(fc.min_obs, n + 1, k))  # first when long enough, then every k rows
    assert calls == [t for t in fit_at for _ in range(2)]  # the window length at each fit
    assert fc.n_fits == len(calls)
    assert fc.n_updates == 2 * (n - fc.min_obs + 1 - len(fit_at))


def test_windows_cap_the_fit_and_a_different_series_refits():
    y = ar_velocity(150, seed=4, m=1)
    fc = ArimaForecaster(max_history=50)
    fc.forecast(y, 3, key="a")
    assert fc._series["a"].components[0].results.nobs == 50
    # Same key, a series that is not a continuation: the key starts over.
    other = ar_velocity(150, seed=5, m=1)
    f = fc.forecast(other, 3, key="a")
    assert fc.n_fits == 2
    fresh = ArimaForecaster(max_history=50).forecast(other, 3)
    np.testing.assert_allclose(f.mean, fresh.mean, atol=1e-12)


# --- fallbacks ----------------------------------------------------------------------------
def test_short_series_carry_the_last_value_with_random_walk_variance():
    fc = ArimaForecaster()
    y = np.array([[1.0, 0.5], [1.2, np.nan], [1.1, 0.7], [1.5, np.nan]])
    f = fc.forecast(y, 4)
    assert f.methods == ("short", "short")
    np.testing.assert_array_equal(f.mean, [[1.5, 0.7]] * 4)
    s2 = np.array([np.mean(np.diff([1.0, 1.2, 1.1, 1.5]) ** 2), 0.2**2])
    np.testing.assert_allclose(f.variance, np.arange(1, 5)[:, None] * s2)
    assert fc.n_fits == 0

    one = fc.forecast(np.array([[2.0, 3.0]]), 3, key="one")
    np.testing.assert_array_equal(one.mean, [[2.0, 3.0]] * 3)
    np.testing.assert_array_equal(one.variance, 0.0)
    empty = fc.forecast(np.full((5, 1), np.nan), 3, key="empty")
    assert empty.methods == ("empty",) and np.all(np.isnan(empty.mean))


def test_constant_series_fall_back_without_fitting_or_warning():
    y = ar_velocity(60, seed=6, m=2)
    y[:, 1] = 0.8  # e.g. a velocity component that stays put
    fc = ArimaForecaster()
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # nothing may leak from statsmodels
        f = fc.forecast(y, 5)
    assert f.methods == ("arima", "constant")
    np.testing.assert_array_equal(f.mean[:, 1], 0.8)
    np.testing.assert_array_equal(f.variance[:, 1], 0.0)
    assert fc.n_fits == 1  # only the varying component was fitted
    # A component whose window turns constant drops its model.
    still = np.vstack([y, np.tile(y[-1], (120, 1))])
    f = fc.forecast(still, 5)
    assert f.methods == ("constant", "constant")


def test_convergence_warnings_are_counted_other_warnings_and_errors_surface(monkeypatch):
    y = ar_velocity(40, seed=7, m=1)
    original = ARIMA.fit

    def noisy_fit(self, *args, **kwargs):
        warnings.warn("optimizer did not converge", ConvergenceWarning, stacklevel=2)
        warnings.warn("something real", RuntimeWarning, stacklevel=2)
        return original(self, *args, **kwargs)

    monkeypatch.setattr(ARIMA, "fit", noisy_fit)
    fc = ArimaForecaster()
    with pytest.warns(RuntimeWarning, match="something real"):
        f = fc.forecast(y, 3)
    assert f.methods == ("arima",)
    assert fc.n_silenced_warnings >= 1

    def singular_fit(self, *args, **kwargs):
        raise np.linalg.LinAlgError("Schur decomposition solver error")

    monkeypatch.setattr(ARIMA, "fit", singular_fit)
    fc = ArimaForecaster(refit_every=5)
    f = fc.forecast(y, 3)
    assert f.methods == ("failed",) and fc.n_failed_fits == 1
    np.testing.assert_array_equal(f.mean[:, 0], y[-1, 0])  # last value carried
    assert "LinAlgError" in fc.last_error
    fc.forecast(y, 3)  # no new row: no retry yet
    assert fc.n_fits == 1
    more = np.vstack([y, ar_velocity(5, seed=9, m=1) + y[-1]])
    fc.forecast(more, 3)  # refit_every rows later: retried
    assert fc.n_fits == 2

    def broken_fit(self, *args, **kwargs):
        raise ValueError("a bug, not a numerical failure")

    monkeypatch.setattr(ARIMA, "fit", broken_fit)
    with pytest.raises(ValueError, match="a bug"):
        ArimaForecaster().forecast(y, 3)


def test_failed_refit_keeps_the_earlier_model(monkeypatch):
    y = ar_velocity(80, seed=8, m=1)
    fc = ArimaForecaster(refit_every=5, max_history=1000)
    fc.forecast(y[:60], 3)
    reference = direct_fit(y[:60, 0]).append(y[60:70, 0], refit=False).forecast(3)

    def singular_fit(self, *args, **kwargs):
        raise np.linalg.LinAlgError("singular")

    monkeypatch.setattr(ARIMA, "fit", singular_fit)
    for t in range(61, 71):
        f = fc.forecast(y[:t], 3)
    assert f.methods == ("arima",) and fc.n_failed_fits == 2
    np.testing.assert_allclose(f.mean[:, 0], reference, atol=1e-8)


# --- physics prior and obstacle prediction ------------------------------------------------
@pytest.mark.parametrize("damping_model", ["linear", "quadratic"])
def test_physics_rollout_is_the_noise_free_model(damping_model):
    model = DynamicModel(
        damping_model=damping_model,
        accel_noise_var=(0.0, 0.0, 0.0),
        velocity_noise=0.0,
        position_noise=0.0,
    )
    waypoints = [np.array([[6.0, 0.0, 0.0], [6.0, 6.0, 0.0]]), np.array([[-5.0, 2.0, 1.0]])]
    obstacles = DynamicObstacles(
        ["a", "b"], [1.0, 1.0], np.zeros((2, 3)), [[0.5, 0, 0], [0, 0.3, 0]], waypoints,
        model, flat(), BOX,
    )  # fmt: skip
    state = obstacles.initial_state()
    truth_p, truth_v, switched = [], [], False
    rng = np.random.default_rng(0)
    for _ in range(40):
        state = obstacles.step(state, 0.5, rng)
        truth_p.append(state.positions)
        truth_v.append(state.velocities)
        switched |= bool(state.targets[0] != 0)
    assert switched  # the rollout must follow the waypoint switch
    prior = PhysicsPrior.from_obstacles(obstacles, [0, 0])
    p, v = prior.rollout(obstacles.starts, obstacles.start_velocities, 0.5, 40)
    np.testing.assert_allclose(p, truth_p, atol=1e-12)
    np.testing.assert_allclose(v, truth_v, atol=1e-12)
    # Single goals, no switching: the same as the first goal held fixed.
    p1, _ = physics_rollout([[0, 0, 0]], [[0.5, 0, 0]], model, [[6.0, 0, 0]], 0.5, 3)
    np.testing.assert_allclose(p1, p[:3, :1], atol=1e-12)


def test_alpha_zero_gives_the_physics_prior_and_alpha_blends_velocities():
    obstacles = DynamicObstacles(
        ["a"], [1.0], [[0, 0, 0]], [[0.2, 0.1, 0]], [np.array([[30.0, 10.0, 0.0]])], QUIET,
        flat(), BOX,
    )  # fmt: skip
    track = obstacles.simulate(20.0, 0.5, np.random.default_rng(0))
    prior = PhysicsPrior.from_obstacles(obstacles, [0])
    fc = ArimaForecaster()
    pred0 = predict_obstacles(track.positions, track.velocities, 0.5, 10, prior, 0.0, fc)
    p_phys, v_phys = prior.rollout(track.positions[-1], track.velocities[-1], 0.5, 10)
    np.testing.assert_allclose(pred0.positions, p_phys, atol=1e-10)
    np.testing.assert_allclose(pred0.velocities, v_phys, atol=1e-12)
    pred = predict_obstacles(track.positions, track.velocities, 0.5, 10, prior, 0.7, fc)
    arima = fc.forecast(track.velocities[:, 0], 10, key=0).mean
    arima = np.where(np.isfinite(arima), arima, v_phys[:, 0])
    np.testing.assert_allclose(pred.velocities[:, 0], 0.7 * arima + 0.3 * v_phys[:, 0])


def test_noisy_constant_velocity_track():
    rng = np.random.default_rng(11)
    dt, steps, n = 0.5, 10, 160
    t = dt * np.arange(n)
    v_true = np.array([[0.8, -0.4, 0.1], [-0.3, 0.6, 0.0]])
    truth = np.array([10.0, 0.0, 0.0]) + t[:, None, None] * v_true  # (T, 2, 3)
    obs_p = truth + 0.3 * rng.standard_normal(truth.shape)
    obs_v = v_true + 0.1 * rng.standard_normal(truth.shape)
    fc = ArimaForecaster(refit_every=40)
    err, base, std = [], [], []
    times = range(40, n - steps, 5)
    for now in times:
        pred = predict_obstacles(
            obs_p[: now + 1], obs_v[: now + 1], dt, steps, forecaster=fc, position_noise=0.3
        )
        future = truth[now + 1 : now + 1 + steps]
        err.append(np.linalg.norm(pred.positions - future, axis=-1))
        base.append(np.linalg.norm(obs_p[now][None] - future, axis=-1))
        std.append(pred.position_std)
    err, base, std = np.mean(err, axis=0), np.mean(base, axis=0), np.mean(std, axis=0)
    assert np.all(err[-1] < 0.5 * base[-1])  # far better than "it stays where it was seen"
    assert np.all(np.diff(err, axis=0) > -0.02)  # the error grows with the horizon …
    assert np.all(err[-1] > err[0])
    assert np.all(np.diff(std, axis=0) > 0)  # … and so does the predicted uncertainty
    # 6 components fitted at the first call, then every 40 rows (8 calls), not every call.
    assert fc.n_fits == 6 * (1 + (len(times) - 1) * 5 // 40)


@pytest.fixture(scope="module")
def default_obstacle_track():
    """The default scenario's moving obstacles, 150 s at Δt = 0.5 s, with their targets."""
    scenario = load_scenario("default", check=False).scenario
    dynamic = build_dynamic(scenario, build_terrain(scenario))
    rng = np.random.default_rng(3)
    state = dynamic.initial_state()
    positions, velocities, targets = [state.positions], [state.velocities], [state.targets]
    for _ in range(300):
        state = dynamic.step(state, 0.5, rng)
        positions.append(state.positions)
        velocities.append(state.velocities)
        targets.append(state.targets)
    return dynamic, np.array(positions), np.array(velocities), np.array(targets)


def test_default_scenario_obstacles_predicted_10_steps(default_obstacle_track):
    dynamic, positions, velocities, targets = default_obstacle_track
    assert len(dynamic) == 4
    sensor = np.random.default_rng(5)
    obs_p = positions + 0.2 * sensor.standard_normal(positions.shape)
    obs_v = velocities + 0.05 * sensor.standard_normal(velocities.shape)
    times = range(40, 290, 6)
    base = np.mean([np.linalg.norm(obs_p[t] - positions[t + 10], axis=-1) for t in times])
    errors = {}
    fc = ArimaForecaster(refit_every=100, max_history=60)  # the forecast ignores the prior
    for with_physics in (True, False):
        err, inside = [], []
        for now in times:
            prior = PhysicsPrior.from_obstacles(dynamic, targets[now]) if with_physics else None
            pred = predict_obstacles(
                obs_p[: now + 1], obs_v[: now + 1], 0.5, 10, prior, forecaster=fc,
                keys=dynamic.names, position_noise=0.2,
            )  # fmt: skip
            e = np.linalg.norm(pred.positions[-1] - positions[now + 10], axis=-1)
            err.append(e)
            inside.append(e < 2.8 * pred.position_std[-1])  # ~95 % radius of a 3-D Gaussian
        errors[with_physics] = np.mean(err)
        # Clearly below "it stays where it was seen" (measured: 0.39 and 0.44 of it) …
        assert errors[with_physics] < 0.6 * base, (with_physics, errors[with_physics], base)
        assert np.mean(inside) > 0.8  # … and the uncertainty is not overconfident
    assert errors[True] < 0.95 * errors[False]  # the physics prior helps (waypoints known)


def test_obstacle_gaps_are_bridged_by_the_prior():
    obstacles = DynamicObstacles(
        ["a", "b"], [1.0, 1.0], [[0, 0, 0], [5, 5, 0]], [[0.3, 0, 0], [0, 0.2, 0]],
        [np.array([[40.0, 0, 0]]), np.array([[5.0, 40, 0]])], QUIET, flat(), BOX,
    )  # fmt: skip
    track = obstacles.simulate(15.0, 0.5, np.random.default_rng(0))
    seen = track.positions.copy()
    seen[-3:, 1] = np.nan  # obstacle b lost for the last three rows
    prior = PhysicsPrior.from_obstacles(obstacles, [0, 0])
    pred = predict_obstacles(seen, None, 0.5, 5, prior, alpha=0.0)
    # b continues from its last valid state (row −4, velocity by backward difference).
    v_b = (track.positions[-4] - track.positions[-5]) / 0.5
    p_b, _ = prior.rollout(track.positions[-4], v_b, 0.5, 8)
    np.testing.assert_allclose(pred.positions[:, 1], p_b[3:, 1], atol=1e-9)
    assert np.all(np.isfinite(pred.positions))
    # A third obstacle never observed is NaN; the others are unaffected.
    unseen = np.concatenate([seen, np.full((len(seen), 1, 3), np.nan)], axis=1)
    pred3 = predict_obstacles(unseen, None, 0.5, 5)
    assert np.all(np.isnan(pred3.positions[:, 2])) and np.all(np.isnan(pred3.position_std[:, 2]))
    assert np.all(np.isfinite(pred3.positions[:, :2]))


# --- environment state --------------------------------------------------------------------
def test_environment_state_forecast_blends_with_the_last_observation(small_scenario_text):
    env = build_environment(parse_scenario(small_scenario_text).scenario)
    t = 0.5 * np.arange(80)
    point = np.array([40.0, 30.0, 30.0])
    history = environment_state(env, np.broadcast_to(point, (80, 3)), t)
    assert history.shape == (80, 3)
    np.testing.assert_allclose(history[:, 2], env.seabed(point))
    fc = ArimaForecaster()
    rng = np.random.default_rng(0)
    history = history + np.array([0.002, 0.003, 0.0]) * rng.standard_normal((80, 3))
    history[:, 0] = np.clip(history[:, 0], 0.0, 1.0)
    f = predict_environment_state(history, 10, alpha=0.7, forecaster=fc)
    assert f.methods[2] == "constant"  # the seabed under a fixed point does not change
    np.testing.assert_allclose(f.mean[:, 2], history[-1, 2])
    arima = fc.forecast(history, 10, key="environment").mean
    want = 0.7 * np.where(np.isfinite(arima), arima, history[-1]) + 0.3 * history[-1]
    want[:, 0] = np.clip(want[:, 0], 0, 1)
    np.testing.assert_allclose(f.mean, want)
    np.testing.assert_array_equal(f.last_observation, history[-1])
    assert np.all((f.mean[:, 0] >= 0) & (f.mean[:, 0] <= 1)) and np.all(f.mean[:, 1] >= 0)
    short = predict_environment_state(history[:3], 4)
    np.testing.assert_array_equal(short.mean, np.tile(history[2], (4, 1)))


# --- collision probability ----------------------------------------------------------------
def test_collision_probability_limits_and_monotonicity():
    auv = np.zeros(3)
    assert collision_probability([200.0, 0, 0], 2.0, auv, 5.0) < 1e-12
    assert collision_probability([0.1, 0, 0], 0.05, auv, 5.0) > 1 - 1e-12
    assert collision_probability([0.0, 0, 0], 0.5, auv, 5.0) > 1 - 1e-12
    d = np.linspace(0, 30, 301)
    mu = np.stack([d, np.zeros_like(d), np.zeros_like(d)], axis=-1)
    p = collision_probability(mu, 3.0, auv, 5.0)
    assert np.all(np.diff(p) <= 1e-15) and p[0] > 0.5 > p[-1]
    # σ = 0 is the indicator; probabilities stay in [0, 1]
    np.testing.assert_array_equal(collision_probability(mu[::50], 0.0, auv, 5.0), d[::50] <= 5)
    # Broadcasting: K candidate rollouts × steps × N obstacles.
    rng = np.random.default_rng(0)
    pred = rng.uniform(-10, 10, (10, 4, 3))
    std = rng.uniform(0.1, 3, (10, 4))
    cands = rng.uniform(-10, 10, (7, 10, 1, 3))
    out = collision_probability(pred, std, cands, 3.0)
    assert out.shape == (7, 10, 4)
    dist = np.linalg.norm(pred - cands, axis=-1)
    np.testing.assert_allclose(out, ncx2.cdf((3.0 / std) ** 2, 3, (dist / std) ** 2), atol=1e-12)


def test_collision_probability_matches_monte_carlo():
    rng = np.random.default_rng(42)
    auv = np.array([1.0, -2.0, 0.5])
    cases = [(0.0, 1.0, 2.0), (3.0, 1.5, 2.0), (6.0, 2.0, 5.0), (8.0, 4.0, 3.0), (1.0, 0.3, 1.2)]
    n = 200_000
    for dist, sigma, radius in cases:
        direction = rng.normal(size=3)
        mu = auv + dist * direction / np.linalg.norm(direction)
        samples = mu + sigma * rng.standard_normal((n, 3))
        mc = np.mean(np.linalg.norm(samples - auv, axis=1) <= radius)
        p = float(collision_probability(mu, sigma, auv, radius))
        assert abs(p - mc) < 0.02 * max(mc, 1e-2) + 3 * np.sqrt(mc * (1 - mc) / n), (p, mc)
        assert abs(p - mc) < 0.02


def test_joint_series_forecast_equals_one_series_per_obstacle():
    rng = np.random.default_rng(11)
    T, n = 80, 3
    v = np.cumsum(rng.normal(0.0, 0.05, (T, n, 3)), axis=0) + rng.normal(0.0, 0.5, (1, n, 3))
    v[30:45, 1] = np.nan  # one obstacle out of sight for a while
    p = np.cumsum(np.nan_to_num(v) * 0.5, axis=0)
    p[30:45, 1] = np.nan
    per = predict_obstacles(p, v, 0.5, 10, forecaster=ArimaForecaster(), alpha=1.0)
    joint = predict_obstacles(
        p, v, 0.5, 10, forecaster=ArimaForecaster(), alpha=1.0, joint_key="all"
    )
    np.testing.assert_allclose(joint.positions, per.positions, rtol=0, atol=1e-9)
    np.testing.assert_allclose(joint.position_std, per.position_std, rtol=0, atol=1e-9)
    assert joint.methods == per.methods


def test_non_stationary_hannan_rissanen_estimate_falls_back_to_the_mle():
    # Increments that grow by 5 % a step: Hannan–Rissanen estimates φ ≈ 1.05 and raises.
    y = np.cumsum(1.05 ** np.arange(40) + np.random.default_rng(0).normal(0, 0.01, 40))
    with pytest.raises(ValueError, match="stationary"), warnings.catch_warnings():
        warnings.simplefilter("ignore")
        ARIMA(y, order=(1, 1, 0), trend="n").fit(method="hannan_rissanen")
    fc = ArimaForecaster(fit_method="hannan_rissanen")
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        f = fc.forecast(y, 5)
    assert f.methods == ("arima",) and np.all(np.isfinite(f.mean))
    assert fc.n_failed_fits == 0

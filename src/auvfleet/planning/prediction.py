"""Prediction–correction: forecast moving obstacles and the environment state (§3.1.3, §4.3).

The paper corrects its plans with a *hybrid physical prior + data-driven correction*: an
ARIMA(p, d, q) forecast of what was observed, blended with a prior by a factor α
(Table 1: α = 0.7),

    x = α · x̂_ARIMA + (1 − α) · x_prior.

Two priors are used, as the paper's §3.1.3 and §4.3 write them:

- for a moving obstacle (§4.3) the prior is the noise-free Newtonian model of §2.2.2
  rolled forward from the last observed state (:func:`physics_rollout`), or constant
  velocity when the model is not known; the blended *velocity* is integrated to positions
  (:func:`predict_obstacles`);
- for the environment state E(t) = [ρ_obs, ‖c‖, H] (§3.1.3, used by IMOPSO's
  re-planning) the prior is the last observation x_obs
  (:func:`predict_environment_state`).

:class:`ArimaForecaster` does the ARIMA part with statsmodels, one component of a
multivariate series at a time. A full maximum-likelihood fit costs tens of milliseconds,
far too slow for every step of a simulation, so the forecaster refits only every
``refit_every`` observations and in between *applies* the fitted model to the new
observations with a compiled Kalman filter, which costs microseconds (see its Notes).
:func:`collision_probability` turns a predicted position and its standard deviation into
the probability that an obstacle comes within a given distance of an AUV (§4.3).

This module is core: no plotting, no file IO. statsmodels is imported on first use, so
importing the module stays cheap.

References
----------
.. [1] Sun, B. & Lv, Z. (2025). Multi-AUV dynamic cooperative path planning with hybrid
   particle swarm and dynamic window algorithm in three-dimensional terrain and ocean
   current environment. *Biomimetics* 10(8), 536, §3.1.3 and §4.3.
.. [2] Box, G. E. P., Jenkins, G. M., Reinsel, G. C. & Ljung, G. M. (2015). *Time Series
   Analysis: Forecasting and Control*, 5th ed. Wiley.
.. [3] Durbin, J. & Koopman, S. J. (2012). *Time Series Analysis by State Space Methods*,
   2nd ed. Oxford University Press, §4.3 (Kalman filter) and §4.11 (forecasting).
.. [4] Seabold, S. & Perktold, J. (2010). statsmodels: econometric and statistical
   modeling with Python. *Proc. 9th Python in Science Conf.*
.. [5] Johnson, N. L., Kotz, S. & Balakrishnan, N. (1995). *Continuous Univariate
   Distributions*, vol. 2, 2nd ed. Wiley, ch. 29 (non-central χ² and χ).
"""

from __future__ import annotations

import math
import time
import warnings
from collections.abc import Hashable, Sequence
from dataclasses import dataclass

import numba
import numpy as np

from auvfleet.environment.dynamic import DynamicModel, DynamicObstacles

__all__ = [
    "ArimaForecaster",
    "EnvironmentForecast",
    "Forecast",
    "ObstaclePrediction",
    "PhysicsPrior",
    "collision_probability",
    "environment_state",
    "physics_rollout",
    "predict_environment_state",
    "predict_obstacles",
]

#: How each component of a :class:`Forecast` was produced.
FORECAST_METHODS = ("arima", "constant", "short", "failed", "empty")

_UPDATES = ("filter", "append", "extend")

# statsmodels' note that a non-state-space estimator differenced the series first (d > 0):
# expected and harmless, silenced with the convergence warnings.
_DIFFERENCED = "has been differenced to eliminate integration"


# --------------------------------------------------------------------------------------
# ARIMA forecaster
# --------------------------------------------------------------------------------------
@dataclass(frozen=True)
class Forecast:
    """A forecast of an m-component series ``steps`` ahead.

    Attributes
    ----------
    mean : ndarray, shape (steps, m)
        Point forecast at t_last + h·Δt, h = 1 … steps, in the series' units.
    variance : ndarray, shape (steps, m)
        Forecast error variance of each step (statsmodels' ``var_pred_mean`` for an ARIMA
        component), in squared units.
    methods : tuple of str, length m
        How each component was forecast, one of :data:`FORECAST_METHODS`: ``"arima"``
        (the fitted model), ``"constant"`` (the series showed no variation), ``"short"``
        (fewer valid observations than ``min_obs``), ``"failed"`` (the fit failed and no
        earlier model exists) or ``"empty"`` (no valid observation: mean and variance NaN).
    """

    mean: np.ndarray
    variance: np.ndarray
    methods: tuple[str, ...]

    @property
    def std(self) -> np.ndarray:
        """Forecast standard error per step, shape (steps, m)."""
        return np.sqrt(self.variance)


def _state_space(results) -> dict | None:
    """Time-invariant state-space matrices of a fitted statsmodels model, or None.

    y_t = Z·a_t + d + ε_t, ε ~ N(0, H);  a_t+1 = T·a_t + c + R·η_t, η ~ N(0, Q); with the
    one-step-ahead predicted state ``a`` and covariance ``P`` after the last observation
    (statsmodels' ``predicted_state[:, -1]`` and ``predicted_state_cov[:, :, -1]``).
    """
    fr = results.filter_results
    mats = {}
    for name in (
        "design",
        "obs_intercept",
        "obs_cov",
        "transition",
        "state_intercept",
        "selection",
        "state_cov",
    ):
        m = np.asarray(getattr(fr, name))
        # A constant regression (ARIMA's trend "c") is stored per period; accept it when
        # every period holds the same value.
        if m.shape[-1] > 1 and not np.all(m == m[..., :1]):
            return None
        mats[name] = m[..., 0]
    if mats["design"].shape[0] != 1:
        return None
    R, Q = mats["selection"], mats["state_cov"]
    return {
        "Z": mats["design"][0],
        "d": float(mats["obs_intercept"][0]),
        "H": float(mats["obs_cov"][0, 0]),
        "T": mats["transition"],
        "c": mats["state_intercept"],
        "RQR": R @ Q @ R.T,
        "a": np.asarray(fr.predicted_state)[:, -1],
        "P": np.asarray(fr.predicted_state_cov)[:, :, -1],
    }


class _FilterBank:
    """The fitted ARIMA models of the m components of one series, filtered together.

    Row j holds component j's time-invariant state-space model (see :func:`_state_space`)
    and its predicted state; ``on[j]`` tells whether row j holds a model. The Kalman
    recursion and the forecast run on all rows at once (arrays (m, k) and (m, k, k)).
    """

    def __init__(self, m: int, k: int):
        self.k = k
        self.Z = np.zeros((m, k))
        self.d = np.zeros(m)
        self.H = np.zeros(m)
        self.T = np.zeros((m, k, k))
        self.c = np.zeros((m, k))
        self.RQR = np.zeros((m, k, k))
        self.a = np.zeros((m, k))
        self.P = np.zeros((m, k, k))
        self.on = np.zeros(m, dtype=bool)
        self._cache: dict[int, tuple[np.ndarray, np.ndarray, np.ndarray]] = {}

    def load(self, j: int, ss: dict) -> bool:
        """Put the model ``ss`` in row ``j``; False if its state size does not fit."""
        if ss["Z"].size != self.k:
            return False
        for name in ("Z", "d", "H", "T", "c", "RQR", "a", "P"):
            getattr(self, name)[j] = ss[name]
        self.on[j] = True
        self._cache.clear()
        return True

    def drop(self, j: int) -> None:
        """Empty row ``j``."""
        for name in ("Z", "d", "H", "T", "c", "RQR", "a", "P"):
            getattr(self, name)[j] = 0.0
        self.on[j] = False

    def update(self, rows: np.ndarray, mask: np.ndarray) -> None:
        """Kalman-filter the observations ``rows`` (n, m) (NaN = missing) into the rows in
        ``mask`` (m,): the recursion of Durbin & Koopman (2012) §4.3, as statsmodels runs it.
        """
        rows = np.ascontiguousarray(rows, dtype=np.float64)
        _kalman_update(self.Z, self.d, self.H, self.T, self.c, self.RQR, self.a, self.P, rows, mask)

    def forecast(self, steps: int) -> tuple[np.ndarray, np.ndarray]:
        """Mean and variance (steps, m) of every row's y over the next ``steps`` periods.

        With G_h = T^(h−1): mean_h = Z G_h a + Z Σ_(j<h−1) T^j c + d and
        var_h = Z G_h P G_hᵀ Zᵀ + Z (Σ_(j<h−1) T^j RQRᵀ T^jᵀ) Zᵀ + H (Durbin & Koopman
        §4.11); the terms without a, P are cached per horizon until a row changes.
        """
        if steps not in self._cache:
            m, k = self.Z.shape
            M = np.empty((m, steps, self.k))
            mean0 = np.empty((m, steps))
            var0 = np.empty((m, steps))
            G = np.broadcast_to(np.eye(k), (m, k, k)).copy()
            Sc, SQ = np.zeros((m, k)), np.zeros((m, k, k))
            Tt = self.T.transpose(0, 2, 1)
            for h in range(steps):
                M[:, h] = np.einsum("mk,mkl->ml", self.Z, G)
                mean0[:, h] = np.einsum("mk,mk->m", self.Z, Sc) + self.d
                var0[:, h] = np.einsum("mk,mkl,ml->m", self.Z, SQ, self.Z) + self.H
                Sc = np.einsum("mkl,ml->mk", self.T, Sc) + self.c
                SQ = self.T @ SQ @ Tt + self.RQR
                G = self.T @ G
            self._cache[steps] = (M, mean0, var0)
        M, mean0, var0 = self._cache[steps]
        mean = np.empty((steps, self.Z.shape[0]))
        var = np.empty_like(mean)
        _kalman_forecast(M, mean0, var0, self.a, self.P, mean, var)
        return mean, var


@numba.njit(cache=True)
def _kalman_update(Z, d, H, T, c, RQR, a, P, rows, mask):  # pragma: no cover - jit
    """In place on a (m, k), P (m, k, k): one filter step per row of ``rows`` (n, m).

    Observed: F = Z P Zᵀ + H, a ← a + P Zᵀ (y − Z a − d)/F, P ← P − P Zᵀ Z P/F; then
    predict a ← T a + c, P ← T P Tᵀ + RQRᵀ (symmetrised). A NaN y skips the update.
    """
    m, k = Z.shape
    pz = np.empty(k)
    af = np.empty(k)
    pf = np.empty((k, k))
    tp = np.empty((k, k))
    for r in range(rows.shape[0]):
        for j in range(m):
            if not mask[j]:
                continue
            y = rows[r, j]
            f = H[j]
            za = d[j]
            for i in range(k):
                s = 0.0
                for q in range(k):
                    s += P[j, i, q] * Z[j, q]
                pz[i] = s
                f += Z[j, i] * s
                za += Z[j, i] * a[j, i]
            if np.isfinite(y) and f > 0.0:
                gain = (y - za) / f
                for i in range(k):
                    af[i] = a[j, i] + pz[i] * gain
                    for q in range(k):
                        pf[i, q] = P[j, i, q] - pz[i] * pz[q] / f
            else:
                for i in range(k):
                    af[i] = a[j, i]
                    for q in range(k):
                        pf[i, q] = P[j, i, q]
            for i in range(k):
                s = c[j, i]
                for q in range(k):
                    s += T[j, i, q] * af[q]
                a[j, i] = s
                for q in range(k):
                    s = 0.0
                    for u in range(k):
                        s += T[j, i, u] * pf[u, q]
                    tp[i, q] = s
            for i in range(k):
                for q in range(i + 1):
                    s = RQR[j, i, q]
                    for u in range(k):
                        s += tp[i, u] * T[j, q, u]
                    s2 = RQR[j, q, i]
                    for u in range(k):
                        s2 += tp[q, u] * T[j, i, u]
                    s = 0.5 * (s + s2)
                    P[j, i, q] = s
                    P[j, q, i] = s


@numba.njit(cache=True)
def _kalman_forecast(M, mean0, var0, a, P, mean, var):  # pragma: no cover - jit
    """mean[h, j] = M[j, h]·a[j] + mean0[j, h]; var[h, j] = M[j, h] P[j] M[j, h]ᵀ + var0[j, h]."""
    m, steps, k = M.shape
    for j in range(m):
        for h in range(steps):
            mu = mean0[j, h]
            v = var0[j, h]
            for i in range(k):
                mi = M[j, h, i]
                mu += mi * a[j, i]
                for q in range(k):
                    v += mi * P[j, i, q] * M[j, h, q]
            mean[h, j] = mu
            var[h, j] = max(v, 0.0)


@dataclass
class _Component:
    """What the forecaster remembers about one component of one series."""

    results: object = None  # statsmodels results of the last fit (or append/extend)
    in_bank: bool = False  # the model lives in the series' filter bank (update "filter")
    params: np.ndarray | None = None  # last fitted parameters, for warm starts
    since_fit: int = 0  # rows seen since the last fit attempt
    failed: bool = False  # the last fit attempt failed


@dataclass
class _Series:
    n_seen: int
    last_row: np.ndarray
    components: list[_Component]
    bank: _FilterBank | None = None


class ArimaForecaster:
    """Forecast a multivariate series with per-component ARIMA(p, d, q), refitting rarely.

    The forecaster is stateful: it remembers, per ``key``, the fitted model of every
    component and how much of the series it has seen. Call :meth:`forecast` with the
    *whole* (append-only) history each time; it detects the new rows and either refits or
    applies the fitted model to them.

    Parameters
    ----------
    order : tuple of int, (p, d, q)
        ARIMA order. Default (1, 1, 0): an AR(1) on the increments (see Notes).
    refit_every : int
        Refit a component after this many new rows (time steps, NaN rows included) since
        its last fit attempt; in between, the fitted model is applied to the new rows.
    trend : {"n", "c"} or None
        Deterministic trend; None means "c" (a mean) when d = 0 and "n" otherwise
        (statsmodels rejects a constant with d > 0, where differencing removes it).
    min_obs : int or None
        Fewest valid (non-NaN) observations in the window before the first fit. None means
        d + max(10, 3·(p + q + k_trend + 1)), three observations per parameter.
    max_history : int
        Fits use at most the last ``max_history`` rows (leading NaN rows dropped), which
        bounds the cost of a refit on a long mission.
    update : {"filter", "append", "extend"}
        How the fitted model is applied to new rows between refits: ``"filter"`` runs the
        Kalman filter (compiled) on the fitted model's state-space matrices, continuing
        from its last predicted state; ``"append"`` calls statsmodels'
        ``results.append(new, refit=False)`` (re-filters the whole window); ``"extend"``
        calls ``results.extend(new)`` (filters the new rows only). All three give the same
        forecast (tested to 1e-8); see Notes for their costs.
    warm_start : bool
        Start a refit from the previous fit's parameters (state-space MLE only; see
        Notes).
    fit_method : str
        Estimation method of ``ARIMA.fit``: "statespace" (exact MLE, the default),
        "hannan_rissanen" (much faster for pure AR orders), "innovations_mle", ….
        Only "statespace" handles missing values, so a window containing NaN is always
        fitted with it.
    constant_tol : float
        A window whose range is at most ``constant_tol · max(1, max|x|)`` is constant.

    Attributes
    ----------
    n_fits : int
        statsmodels fits attempted so far.
    n_failed_fits : int
        Fits that raised ``LinAlgError`` or gave non-finite parameters or state.
    n_updates : int
        Component updates without a refit.
    n_silenced_warnings : int
        statsmodels warnings swallowed during fits (see Notes).
    fit_seconds : float
        Wall time spent in fits [s].
    last_error : str
        Message of the last failed fit ("" if none).

    Notes
    -----
    **Refit policy.** A component is fitted the first time its window holds ``min_obs``
    valid, non-constant observations, then again whenever ``refit_every`` rows have arrived
    since the last fit attempt (warm-started from the previous parameters). In between,
    the fitted parameters are kept and only the state is updated: statsmodels'
    ``results.append(new, refit=False)`` (or the cheaper, equivalent ``extend``) is the
    right call — ``results.apply`` re-filters a *different* data set from a diffuse start,
    which would forget the state at the end of the fit. The default ``update="filter"``
    does what ``extend`` does — the Kalman recursion (Durbin & Koopman 2012, §4.3) from the
    final predicted state of the fit — without building a statsmodels model each step, and
    forecasts with cached powers of the transition matrix (§4.11): mean
    Z(T^(h−1) a_1 + Σ_(j<h−1) T^j c) + d, variance Z P_h Zᵀ + H with
    P_h = T^(h−1) P_1 T^(h−1)ᵀ + Σ_(j<h−1) T^j RQRᵀ T^jᵀ — statsmodels' ``predicted_mean``
    and ``var_pred_mean``. On the default scenario's obstacle tracks the 10-step error of
    the blended prediction is the same for ``refit_every`` = 10, 20 and 50 (the velocity
    dynamics do not drift), so the default refits every 20 rows.

    **Order.** On those tracks, (1, 1, 0), (0, 1, 1), (2, 1, 0) and (1, 1, 1) give 10-step
    errors within 1 % of each other and (1, 0, 0) with a mean 5 % more (the mean velocity
    changes at each waypoint); (1, 1, 0) fits fastest and converges reliably.

    **Fallbacks**, reported in :attr:`Forecast.methods`:

    - ``"short"``: fewer than ``min_obs`` valid observations — the last valid value is
      carried forward (for a velocity series: constant velocity), with a random-walk
      variance h·s², s² the mean squared increment of the valid observations (0 when there
      is only one);
    - ``"constant"``: the window holds two or more valid values, all equal (to
      ``constant_tol``) — the value is carried forward with variance
      0 and no fit is attempted (ARIMA's likelihood is degenerate there: statsmodels warns
      and returns a meaningless variance); a model fitted earlier is dropped;
    - ``"failed"``: the fit raised ``numpy.linalg.LinAlgError`` or gave non-finite values
      (a ``ValueError`` of a non-state-space method — Hannan–Rissanen rejects
      non-stationary estimates and too-short windows — is first retried with the MLE) —
      as ``"short"`` (retried after ``refit_every`` rows); if an earlier fit exists, it is
      kept and applied instead, and the method is ``"arima"``;
    - ``"empty"``: no valid observation — mean and variance NaN.

    NaN observations are missing data: the state-space fit skips them and the update
    passes the state through them, so the forecast is always from the last row.

    **Warnings.** During a fit, statsmodels' ``ConvergenceWarning`` and
    ``EstimationWarning`` (poor starting values), expected on short noisy windows, and its
    note that a non-state-space estimator differenced the series, are counted in
    :attr:`n_silenced_warnings` and swallowed. Every other warning is re-emitted, and
    every exception other than ``LinAlgError`` propagates.

    **Cost**, measured on this machine (CPU time, one BLAS thread, a 100-row window, one
    new row, 10-step forecast): a state-space fit of (1, 1, 0) takes 10–16 ms per
    component ((1, 1, 1): ~50 ms; ``fit_method="hannan_rissanen"`` for (1, 1, 0): ~5 ms);
    applying the fitted model and forecasting takes ~4.5 ms per component with
    ``append``, ~3.9 ms with ``extend`` and ~13 µs with ``filter`` (39 µs for a
    3-component series). Warm starts do not pay for (1, 1, 0) — statsmodels' own
    Hannan–Rissanen starting values are better (30 vs 36 likelihood evaluations) — but
    save ~10–40 % for orders with an MA part, so ``warm_start`` is off by default.
    """

    def __init__(
        self,
        order: tuple[int, int, int] = (1, 1, 0),
        refit_every: int = 20,
        *,
        trend: str | None = None,
        min_obs: int | None = None,
        max_history: int = 100,
        update: str = "filter",
        warm_start: bool = False,
        fit_method: str = "statespace",
        constant_tol: float = 1e-10,
    ):
        p, d, q = (int(v) for v in order)
        if min(p, d, q) < 0:
            raise ValueError(f"order: (p, d, q) must be non-negative, got {order}")
        if refit_every < 1:
            raise ValueError(f"refit_every must be >= 1, got {refit_every}")
        if trend is None:
            trend = "c" if d == 0 else "n"
        if trend not in ("n", "c"):
            raise ValueError(f"trend must be 'n' or 'c', got {trend!r}")
        if trend == "c" and d > 0:
            raise ValueError("trend 'c' needs d = 0 (differencing removes a constant)")
        if update not in _UPDATES:
            raise ValueError(f"update must be one of {_UPDATES}, got {update!r}")
        k_trend = 1 if trend == "c" else 0
        if min_obs is None:
            min_obs = d + max(10, 3 * (p + q + k_trend + 1))
        if max_history < min_obs:
            raise ValueError(f"max_history ({max_history}) must be >= min_obs ({min_obs})")
        self.order = (p, d, q)
        self.refit_every = int(refit_every)
        self.trend = trend
        self.min_obs = int(min_obs)
        self.max_history = int(max_history)
        self.update = update
        self.warm_start = bool(warm_start)
        self.fit_method = fit_method
        self.constant_tol = float(constant_tol)
        self._series: dict[Hashable, _Series] = {}
        self.n_fits = 0
        self.n_failed_fits = 0
        self.n_updates = 0
        self.n_silenced_warnings = 0
        self.fit_seconds = 0.0
        self.last_error = ""

    # --- public -----------------------------------------------------------------------
    def forecast(self, series, steps: int, key: Hashable = None) -> Forecast:
        """Forecast every component of ``series`` ``steps`` rows ahead.

        Parameters
        ----------
        series : array_like, shape (T,) or (T, m)
            The whole history so far, one row per time step, oldest first; NaN marks a
            missing observation. Successive calls with the same ``key`` must pass the same
            rows plus new ones; otherwise the key's models are discarded and refitted.
        steps : int
            Forecast horizon in rows (≥ 1).
        key : hashable
            Identifies the series (e.g. an obstacle's name) across calls.

        Returns
        -------
        Forecast
            ``mean`` and ``variance`` of shape (steps, m) (m = 1 for a 1-D series).
        """
        y = np.asarray(series, dtype=np.float64)
        if y.ndim == 1:
            y = y[:, None]
        if y.ndim != 2:
            raise ValueError(f"series must have shape (T,) or (T, m), got {y.shape}")
        steps = int(steps)
        if steps < 1:
            raise ValueError(f"steps must be >= 1, got {steps}")
        n_rows, m = y.shape
        state = self._series.get(key)
        if (
            state is None
            or len(state.components) != m
            or n_rows < state.n_seen
            or (state.n_seen > 0 and not _same_row(y[state.n_seen - 1], state.last_row))
        ):
            state = _Series(0, np.full(m, np.nan), [_Component() for _ in range(m)])
            self._series[key] = state
        new = y[state.n_seen :]
        state.n_seen = n_rows
        if n_rows:
            state.last_row = y[-1].copy()

        # Per-column summaries of the fitting window (one compiled pass over it).
        window = y[-self.max_history :]
        count, constant = _window_summary(np.ascontiguousarray(window), self.constant_tol)

        mean = np.full((steps, m), np.nan)
        var = np.full((steps, m), np.nan)
        methods = [""] * m
        apply = [False] * m
        n_new = len(new)
        for j, comp in enumerate(state.components):
            comp.since_fit += n_new
            if count[j] == 0 or constant[j]:
                # Nothing to fit, or a constant window (ARIMA's likelihood is degenerate
                # there): forget any model.
                self._drop(state, j)
                if count[j]:
                    valid = _valid(window[:, j])
                    mean[:, j], var[:, j] = _carry(valid, steps, variance=False)
                methods[j] = "constant" if count[j] else "empty"
                continue
            if comp.results is None:
                # First fit once long enough; after a failed fit, retry every refit_every rows.
                due = count[j] >= self.min_obs and (
                    not comp.failed or comp.since_fit >= self.refit_every
                )
            else:
                due = comp.since_fit >= self.refit_every
            if due and self._fit(state, j, window[:, j]):
                methods[j] = "arima"
            elif comp.results is not None:  # apply the fitted (or, after a failure, earlier) model
                apply[j] = True
                methods[j] = "arima"
            else:
                valid = _valid(window[:, j])
                mean[:, j], var[:, j] = _carry(valid, steps)
                methods[j] = "failed" if comp.failed else "short"
        if n_new and any(apply):
            self._apply(state, new, apply)
        in_bank = [c.in_bank for c in state.components]
        if any(in_bank):
            bank_mean, bank_var = state.bank.forecast(steps)
            if all(in_bank):
                mean, var = bank_mean, bank_var
            else:
                mask = np.array(in_bank)
                mean[:, mask], var[:, mask] = bank_mean[:, mask], bank_var[:, mask]
        for j, comp in enumerate(state.components):
            if methods[j] == "arima" and not comp.in_bank:
                mean[:, j], var[:, j] = _sm_forecast(comp.results, steps)
        return Forecast(mean, var, tuple(methods))

    def reset(self, key: Hashable = None, *, all_keys: bool = False) -> None:
        """Forget the models of ``key`` (or of every key with ``all_keys=True``)."""
        if all_keys:
            self._series.clear()
        else:
            self._series.pop(key, None)

    @property
    def keys(self) -> tuple:
        """The series the forecaster currently remembers."""
        return tuple(self._series)

    # --- internals --------------------------------------------------------------------
    def _drop(self, state: _Series, j: int) -> None:
        comp = state.components[j]
        if comp.in_bank:
            state.bank.drop(j)
        comp.results, comp.in_bank = None, False

    def _fit(self, state: _Series, j: int, column: np.ndarray) -> bool:
        """Fit component ``j`` on ``column``; True on success (it then holds the new model)."""
        from statsmodels.tools.sm_exceptions import ConvergenceWarning, EstimationWarning
        from statsmodels.tsa.arima.model import ARIMA

        comp = state.components[j]
        comp.since_fit = 0
        self.n_fits += 1
        column = _trim_leading_nan(column)
        # Only the state-space MLE handles missing values (and takes starting values).
        method = "statespace" if np.isnan(column).any() else self.fit_method
        warm = self.warm_start and comp.params is not None and method == "statespace"
        kwargs = {"start_params": comp.params} if warm else {}
        t0 = time.perf_counter()
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always")
            try:
                model = ARIMA(column, order=self.order, trend=self.trend)
                try:
                    results = model.fit(method=method, **kwargs)
                except ValueError:
                    # Hannan–Rissanen & co. raise on estimates they cannot use (e.g.
                    # non-stationary ones); the state-space MLE enforces stationarity.
                    if method == "statespace":
                        raise
                    results = model.fit(method="statespace")
                fr = results.filter_results
                ok = bool(
                    np.isfinite(results.params).all()
                    and np.isfinite(fr.predicted_state[:, -1]).all()
                    and np.isfinite(fr.predicted_state_cov[:, :, -1]).all()
                )
                error = "" if ok else "non-finite parameters or state"
            except (np.linalg.LinAlgError, IndexError) as exc:
                # statsmodels indexes a 0-d array when a window is too short to difference
                # (an obstacle seen for one or two steps): no model, the prior stands in.
                ok, error = False, f"{type(exc).__name__}: {exc}"
        self.fit_seconds += time.perf_counter() - t0
        for w in caught:
            if issubclass(w.category, ConvergenceWarning | EstimationWarning) or (
                issubclass(w.category, UserWarning) and _DIFFERENCED in str(w.message)
            ):
                self.n_silenced_warnings += 1
            else:
                warnings.warn_explicit(w.message, w.category, w.filename, w.lineno)
        comp.failed = not ok
        if not ok:
            self.n_failed_fits += 1
            self.last_error = error
            return False
        self._drop(state, j)
        comp.results, comp.params = results, np.asarray(results.params)
        if self.update == "filter":
            ss = _state_space(results)
            if ss is not None:
                if state.bank is None:
                    state.bank = _FilterBank(len(state.components), ss["Z"].size)
                comp.in_bank = state.bank.load(j, ss)
        return True

    def _apply(self, state: _Series, new: np.ndarray, apply: list[bool]) -> None:
        """Apply the fitted models of the components in ``apply`` to the rows ``new``."""
        self.n_updates += sum(apply)
        in_bank = [a and c.in_bank for a, c in zip(apply, state.components, strict=True)]
        if any(in_bank):
            state.bank.update(new, np.array(in_bank))
        for j, comp in enumerate(state.components):
            if apply[j] and not in_bank[j]:
                if self.update == "extend":
                    comp.results = comp.results.extend(new[:, j])
                else:  # "append", or "filter" with a model that is not time-invariant
                    comp.results = comp.results.append(new[:, j], refit=False)


def _sm_forecast(results, steps: int) -> tuple[np.ndarray, np.ndarray]:
    f = results.get_forecast(steps)
    return np.asarray(f.predicted_mean, dtype=np.float64), np.asarray(
        f.var_pred_mean, dtype=np.float64
    )


def _carry(valid: np.ndarray, steps: int, variance: bool = True):
    """Last value carried forward; variance h·s² of a random walk (or 0)."""
    mean = np.full(steps, valid[-1])
    if not variance or valid.size < 2:
        return mean, np.zeros(steps)
    s2 = float(np.mean(np.diff(valid) ** 2))
    return mean, s2 * np.arange(1, steps + 1)


@numba.njit(cache=True)
def _window_summary(window, tol):  # pragma: no cover - jit
    """Per column of ``window`` (n, m): number of finite values, and whether there are at
    least two and they are constant (range <= tol·max(1, max|x|))."""
    n, m = window.shape
    count = np.zeros(m, dtype=np.int64)
    constant = np.zeros(m, dtype=np.bool_)
    for j in range(m):
        lo = np.inf
        hi = -np.inf
        for i in range(n):
            x = window[i, j]
            if np.isfinite(x):
                count[j] += 1
                lo = min(lo, x)
                hi = max(hi, x)
        if count[j] > 1:
            constant[j] = hi - lo <= tol * max(1.0, abs(hi), abs(lo))
    return count, constant


def _valid(y: np.ndarray) -> np.ndarray:
    return y[np.isfinite(y)]


def _trim_leading_nan(y: np.ndarray) -> np.ndarray:
    finite = np.flatnonzero(np.isfinite(y))
    return y[finite[0] :] if finite.size else y[:0]


def _same_row(a: np.ndarray, b: np.ndarray) -> bool:
    """Bitwise equality (NaN equals the NaN it was copied from)."""
    return a.tobytes() == b.tobytes()


# --------------------------------------------------------------------------------------
# Physics prior (§2.2.2, noise-free)
# --------------------------------------------------------------------------------------
@dataclass(frozen=True)
class PhysicsPrior:
    """What the noise-free obstacle model of §2.2.2 needs to roll observed obstacles on.

    Parameters
    ----------
    model : DynamicModel
        Tendency gain κ, damping γ and damping law (the noise terms are ignored).
    waypoints : ndarray, shape (N, 3) or (N, K, 3)
        Each obstacle's current goal [m], or its whole waypoint list.
    targets : ndarray of int, shape (N,), optional
        Index of the current waypoint in each list (with (N, K, 3) waypoints; default 0).
    waypoint_counts : ndarray of int, shape (N,), optional
        Length of each list (lists are padded to K; default K).
    radii : ndarray, shape (N,), optional
        Obstacle radii [m]. When given, an obstacle that comes within its radius of its
        goal takes the next waypoint, cyclically, as in :meth:`DynamicObstacles.step`.
    """

    model: DynamicModel
    waypoints: np.ndarray
    targets: np.ndarray | None = None
    waypoint_counts: np.ndarray | None = None
    radii: np.ndarray | None = None

    @classmethod
    def from_obstacles(
        cls, obstacles: DynamicObstacles, targets, index: Sequence[int] | None = None
    ) -> PhysicsPrior:
        """The prior of ``obstacles`` with current waypoint indices ``targets`` (N_all,).

        ``index`` selects the observed obstacles (in the order of the histories).
        """
        sel = np.arange(len(obstacles)) if index is None else np.asarray(index, dtype=int)
        return cls(
            obstacles.model,
            obstacles.waypoints[sel],
            np.asarray(targets, dtype=np.int64)[sel],
            obstacles.waypoint_counts[sel],
            obstacles.radii[sel],
        )

    def rollout(self, positions, velocities, dt: float, steps: int):
        """:func:`physics_rollout` of this prior from ``positions``, ``velocities`` (N, 3)."""
        return physics_rollout(
            positions,
            velocities,
            self.model,
            self.waypoints,
            dt,
            steps,
            targets=self.targets,
            waypoint_counts=self.waypoint_counts,
            radii=self.radii,
        )


def physics_rollout(
    positions,
    velocities,
    model: DynamicModel,
    waypoints,
    dt: float,
    steps: int,
    *,
    targets=None,
    waypoint_counts=None,
    radii=None,
) -> tuple[np.ndarray, np.ndarray]:
    """Roll the noise-free obstacle model of §2.2.2 forward, vectorised over obstacles.

    With every noise term zero::

        a       = κ·(p_end − p)/‖p_end − p‖ − damping(v)
        v(t+Δt) = v + a·Δt
        p(t+Δt) = p + v·Δt + ½·a·Δt²

    damping(v) = γ·v (linear) or γ·‖v‖·v (quadratic), as :class:`DynamicObstacles`.

    Parameters
    ----------
    positions, velocities : array_like, shape (N, 3)
        Last observed state [m], [m/s].
    model : DynamicModel
    waypoints : array_like, shape (N, 3) or (N, K, 3)
        Current goal of each obstacle, or each obstacle's waypoint list [m].
    dt : float
        Step [s].
    steps : int
        Number of steps.
    targets, waypoint_counts, radii : array_like, shape (N,), optional
        See :class:`PhysicsPrior`; without ``radii`` the goal never changes.

    Returns
    -------
    positions, velocities : ndarray, shape (steps, N, 3)
        State after 1 … ``steps`` steps.

    Notes
    -----
    The terrain, surface and box clamps of :class:`DynamicObstacles` are not applied: the
    prior is a forecast, and an obstacle steering for a waypoint in open water rarely
    meets them within a horizon of a few seconds.
    """
    p = np.asarray(positions, dtype=np.float64).reshape(-1, 3).copy()
    v = np.asarray(velocities, dtype=np.float64).reshape(-1, 3).copy()
    n = p.shape[0]
    wps = np.asarray(waypoints, dtype=np.float64)
    if wps.ndim == 2:
        wps = wps[:, None, :]
    if wps.shape != (n, wps.shape[1], 3):
        raise ValueError(f"waypoints: expected (N, 3) or (N, K, 3) with N = {n}, got {wps.shape}")
    k = wps.shape[1]
    tgt = np.zeros(n, np.int64) if targets is None else np.asarray(targets, np.int64).copy()
    counts = np.full(n, k) if waypoint_counts is None else np.asarray(waypoint_counts, np.int64)
    r = np.full(n, -np.inf) if radii is None else np.asarray(radii, np.float64).reshape(n)
    if model.damping_model not in ("linear", "quadratic"):
        raise ValueError(f"damping_model: unknown model {model.damping_model!r}")
    out_p = np.empty((steps, n, 3))
    out_v = np.empty((steps, n, 3))
    _physics_rollout_kernel(
        p,
        v,
        np.ascontiguousarray(wps),
        tgt,
        np.ascontiguousarray(counts, dtype=np.int64),
        r,
        float(model.tendency_gain),
        float(model.damping),
        model.damping_model == "quadratic",
        float(dt),
        out_p,
        out_v,
    )
    return out_p, out_v


@numba.njit(cache=True)
def _physics_rollout_kernel(
    p, v, wps, tgt, counts, radii, gain, damping, quadratic, dt, out_p, out_v
):  # pragma: no cover - jit
    # The arithmetic of model_acceleration and DynamicObstacles.step without noise, one
    # compiled loop (the numpy version cost ~0.5 ms per call in the mission loop).
    steps, n = out_p.shape[0], out_p.shape[1]
    for i in range(n):
        px, py, pz = p[i, 0], p[i, 1], p[i, 2]
        vx, vy, vz = v[i, 0], v[i, 1], v[i, 2]
        k = tgt[i]
        for s in range(steps):
            gx, gy, gz = wps[i, k, 0], wps[i, k, 1], wps[i, k, 2]
            dx, dy, dz = gx - px, gy - py, gz - pz
            inv = 1.0 / max(math.sqrt(dx * dx + dy * dy + dz * dz), 1e-12)
            scale = damping * math.sqrt(vx * vx + vy * vy + vz * vz) if quadratic else damping
            ax = gain * dx * inv - scale * vx
            ay = gain * dy * inv - scale * vy
            az = gain * dz * inv - scale * vz
            px = px + vx * dt + 0.5 * ax * dt * dt
            py = py + vy * dt + 0.5 * ay * dt * dt
            pz = pz + vz * dt + 0.5 * az * dt * dt
            vx = vx + ax * dt
            vy = vy + ay * dt
            vz = vz + az * dt
            ex, ey, ez = gx - px, gy - py, gz - pz
            if math.sqrt(ex * ex + ey * ey + ez * ez) < radii[i]:
                k = (k + 1) % counts[i]
            out_p[s, i, 0], out_p[s, i, 1], out_p[s, i, 2] = px, py, pz
            out_v[s, i, 0], out_v[s, i, 1], out_v[s, i, 2] = vx, vy, vz


# --------------------------------------------------------------------------------------
# Obstacles
# --------------------------------------------------------------------------------------
@dataclass(frozen=True)
class ObstaclePrediction:
    """Predicted obstacle motion over the horizon t_last + h·Δt, h = 1 … steps.

    Attributes
    ----------
    t : ndarray, shape (steps,)
        Time after the last history row [s].
    positions, velocities : ndarray, shape (steps, N, 3)
        Blended prediction [m], [m/s].
    position_std : ndarray, shape (steps, N)
        Standard deviation σ [m] of an isotropic Gaussian position error, per axis.
    velocity_std : ndarray, shape (steps, N, 3)
        ARIMA forecast standard error of each velocity component [m/s].
    methods : tuple of tuple of str
        Per obstacle, how each velocity component was forecast (:data:`FORECAST_METHODS`).
    """

    t: np.ndarray
    positions: np.ndarray
    velocities: np.ndarray
    position_std: np.ndarray
    velocity_std: np.ndarray
    methods: tuple[tuple[str, ...], ...]


def predict_obstacles(
    history_positions,
    history_velocities,
    dt: float,
    steps: int,
    physics_model: PhysicsPrior | None = None,
    alpha: float = 0.7,
    forecaster: ArimaForecaster | None = None,
    *,
    keys: Sequence[Hashable] | None = None,
    position_noise: float = 0.0,
    joint_key: Hashable | None = None,
    max_gap: int | None = None,
) -> ObstaclePrediction:
    """Predict observed moving obstacles ``steps`` steps ahead (§4.3).

    Each obstacle's velocity is forecast with ARIMA, blended with the prior,

        v_h = α · v̂_ARIMA,h + (1 − α) · v_prior,h      (Table 1: α = 0.7),

    and integrated from the last observed position with the trapezoidal rule
    p_h = p_h−1 + ½·(v_h−1 + v_h)·Δt (v_0 the last observed velocity), which is exact for
    the model of §2.2.2: with α = 0 the positions are those of :func:`physics_rollout`.

    Parameters
    ----------
    history_positions : array_like, shape (T, N, 3)
        Observed positions [m] at a fixed step ``dt``, oldest first; NaN where an obstacle
        was not observed.
    history_velocities : array_like, shape (T, N, 3), or None
        Observed velocities [m/s]; None derives them from the positions by backward
        differences.
    dt : float
        Step of the history and of the prediction [s].
    steps : int
        Horizon in steps (Table 1: T_p = 10).
    physics_model : PhysicsPrior, optional
        The noise-free model and waypoints of the N observed obstacles; None means a
        constant-velocity prior (the last observed velocity).
    alpha : float
        Weight α ∈ [0, 1] of the ARIMA forecast.
    forecaster : ArimaForecaster, optional
        Reuse one forecaster across calls (with the growing histories) to benefit from its
        refit policy; None fits a fresh one (a full fit per component).
    keys : sequence of hashable, optional
        Obstacle identities for the forecaster (default 0 … N−1).
    position_noise : float
        Standard deviation of the last observed position [m] (sensor noise), added in
        quadrature to ``position_std``.
    joint_key : hashable, optional
        Forecast all obstacles' velocity components as ONE series of 3·N columns under this
        key (``keys`` is then unused): each column keeps its own model and the forecasts
        are the same, but one forecaster call replaces N — the cheap way for a simulator
        that observes the same N obstacles every step (NaN where one is out of sight).
    max_gap : int, optional
        An obstacle whose last valid row is more than ``max_gap`` rows old is treated as
        never observed (NaN prediction) instead of being bridged by the prior.

    Returns
    -------
    ObstaclePrediction

    Notes
    -----
    *Uncertainty.* With σ_j the ARIMA standard error of a velocity component at step j,
    the position error of that component after h steps is Δt·(Σ_{j<h} e_j + ½ e_h), which
    has standard deviation at most Δt·(Σ_{j<h} σ_j + ½ σ_h) whatever the correlation of the
    e_j (Minkowski's inequality); forecast errors of an integrated model are strongly
    positively correlated, so the bound is close. The prior has no error model of its own;
    taking its error as large as ARIMA's, the blend's error is again bounded by
    α·σ + (1 − α)·σ = σ, so ``position_std`` uses σ as is. The three components are
    combined into one isotropic σ by their root mean square, which keeps E‖e‖².
    A component without an ARIMA forecast ("empty") uses the prior alone, with σ = 0.

    *Gaps.* An obstacle whose last rows are NaN is bridged from its last valid state with
    the prior (without extra uncertainty), then predicted as above; an obstacle never
    observed gets NaN.
    """
    if not 0.0 <= alpha <= 1.0:
        raise ValueError(f"alpha must be in [0, 1], got {alpha}")
    P = np.asarray(history_positions, dtype=np.float64)
    if P.ndim != 3 or P.shape[2] != 3:
        raise ValueError(f"history_positions must have shape (T, N, 3), got {P.shape}")
    n = P.shape[1]
    if history_velocities is None:
        V = np.full_like(P, np.nan)
        V[1:] = np.diff(P, axis=0) / dt
    else:
        V = np.asarray(history_velocities, dtype=np.float64)
        if V.shape != P.shape:
            raise ValueError(f"history_velocities shape {V.shape} != positions {P.shape}")
    keys = list(range(n)) if keys is None else list(keys)
    if len(keys) != n:
        raise ValueError(f"keys: expected {n}, got {len(keys)}")
    fc = ArimaForecaster() if forecaster is None else forecaster

    # Last valid state and the gap (rows after it) of each obstacle.
    p_last, gap_p = _last_valid(P)
    if max_gap is not None:
        stale = gap_p > max_gap
        gap_p = np.where(stale, -1, gap_p)
        p_last[stale] = np.nan
    v_last, _ = _last_valid(V)
    v_last = np.where(np.isfinite(v_last), v_last, 0.0)
    gap = np.where(gap_p < 0, 0, gap_p)
    if np.any(gap > 0):  # bridge missing trailing rows with the prior
        g_max = int(gap.max())
        bp, bv = _prior(physics_model, p_last, v_last, dt, g_max)
        rows = np.flatnonzero(gap > 0)
        p_last[rows] = bp[gap[rows] - 1, rows]
        v_last[rows] = bv[gap[rows] - 1, rows]
        physics_model = _advance_targets(physics_model, bp, rows, gap)

    # ARIMA forecast of every velocity component.
    arima = np.empty((steps, n, 3))
    arima_var = np.empty((steps, n, 3))
    methods = []
    if joint_key is not None:
        f = fc.forecast(V.reshape(V.shape[0], 3 * n), steps, key=joint_key)
        arima[:], arima_var[:] = f.mean.reshape(steps, n, 3), f.variance.reshape(steps, n, 3)
        methods = [tuple(f.methods[3 * i : 3 * i + 3]) for i in range(n)]
    for i in range(n if joint_key is None else 0):
        f = fc.forecast(V[:, i, :], steps, key=keys[i])
        arima[:, i], arima_var[:, i] = f.mean, f.variance
        methods.append(f.methods)
    _, v_prior = _prior(physics_model, p_last, v_last, dt, steps)
    # The blend and its integration (compiled: ~15 array passes in numpy): a component
    # without an ARIMA forecast takes the prior; v = α·v_ARIMA + (1 − α)·v_prior; positions
    # by the trapezoidal rule from the last state; σ per component integrated as above.
    v = np.empty((steps, n, 3))
    sigma = np.empty((steps, n, 3))
    positions = np.empty((steps, n, 3))
    position_std = np.empty((steps, n))
    _blend_kernel(
        arima, arima_var, v_prior, v_last, p_last, alpha, dt, position_noise,
        v, sigma, positions, position_std,
    )  # fmt: skip
    never = gap_p < 0
    positions[:, never] = np.nan
    position_std[:, never] = np.nan
    return ObstaclePrediction(
        t=dt * np.arange(1, steps + 1),
        positions=positions,
        velocities=v,
        position_std=position_std,
        velocity_std=sigma,
        methods=tuple(methods),
    )


@numba.njit(cache=True)
def _blend_kernel(
    arima, arima_var, v_prior, v_last, p_last, alpha, dt, noise, v, sigma, pos, pos_std
):  # pragma: no cover - jit
    steps, n = arima.shape[0], arima.shape[1]
    for i in range(n):
        for c in range(3):
            p = p_last[i, c]
            prev = v_last[i, c]
            sum_sig = 0.0
            for h in range(steps):
                a = arima[h, i, c]
                missing = not np.isfinite(a)
                va = v_prior[h, i, c] if missing else a
                var = arima_var[h, i, c]
                sg = 0.0 if (missing or not np.isfinite(var)) else math.sqrt(abs(var))
                vh = alpha * va + (1.0 - alpha) * v_prior[h, i, c]
                p = p + dt * (0.5 * (prev + vh))
                prev = vh
                sum_sig += sg
                v[h, i, c] = vh
                sigma[h, i, c] = sg
                pos[h, i, c] = p
                comp = dt * (sum_sig - 0.5 * sg)
                # The mean of comp² over the 3 components, accumulated.
                pos_std[h, i] = (pos_std[h, i] if c > 0 else 0.0) + comp * comp / 3.0
        for h in range(steps):
            pos_std[h, i] = math.sqrt(noise * noise + pos_std[h, i])


def _last_valid(x: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Last row (N, 3) where each obstacle's 3 values are finite, and how many rows after it.

    The gap is −1 (and the row NaN) for an obstacle with no valid row. Scans back from the
    end (compiled), so the cost is the gap, not the history's length.
    """
    x = np.ascontiguousarray(x, dtype=np.float64)
    out = np.full((x.shape[1], 3), np.nan)
    gap = np.full(x.shape[1], -1, dtype=np.int64)
    _last_valid_kernel(x, out, gap)
    return out, gap


@numba.njit(cache=True)
def _last_valid_kernel(x, out, gap):  # pragma: no cover - jit
    n_rows, n = x.shape[0], x.shape[1]
    for i in range(n):
        for r in range(n_rows - 1, -1, -1):
            if np.isfinite(x[r, i, 0]) and np.isfinite(x[r, i, 1]) and np.isfinite(x[r, i, 2]):
                out[i, 0], out[i, 1], out[i, 2] = x[r, i, 0], x[r, i, 1], x[r, i, 2]
                gap[i] = n_rows - 1 - r
                break


def _prior(prior: PhysicsPrior | None, p, v, dt: float, steps: int):
    """Prior rollout (steps, N, 3): physics, or constant velocity when ``prior`` is None."""
    if prior is not None:
        return prior.rollout(p, v, dt, steps)
    h = dt * np.arange(1, steps + 1)[:, None, None]
    return p[None] + h * v[None], np.broadcast_to(v, (steps, *v.shape)).copy()


def _advance_targets(prior: PhysicsPrior | None, bridge_p, rows, gap) -> PhysicsPrior | None:
    """The prior with waypoint indices advanced along a bridged gap."""
    if prior is None or prior.radii is None:
        return prior
    wps = np.asarray(prior.waypoints)
    if wps.ndim == 2:
        return prior
    n, k = wps.shape[:2]
    tgt = np.zeros(n, np.int64) if prior.targets is None else np.array(prior.targets, np.int64)
    counts = np.full(n, k) if prior.waypoint_counts is None else prior.waypoint_counts
    radii = np.asarray(prior.radii)
    for i in rows:  # few obstacles, short gaps: replay the switching rule
        for s in range(gap[i]):
            if np.linalg.norm(wps[i, tgt[i]] - bridge_p[s, i]) < radii[i]:
                tgt[i] = (tgt[i] + 1) % counts[i]
    return PhysicsPrior(prior.model, wps, tgt, prior.waypoint_counts, prior.radii)


# --------------------------------------------------------------------------------------
# Environment state
# --------------------------------------------------------------------------------------
@dataclass(frozen=True)
class EnvironmentForecast:
    """Forecast of the environment state E = [ρ_obs, ‖c‖, H] (§3.1.3).

    Attributes
    ----------
    mean : ndarray, shape (steps, 3)
        Blended forecast α·x̂ + (1 − α)·x_obs: density [–], current speed [m/s], seabed
        height [m]; ρ_obs is clipped to [0, 1] and ‖c‖ to ≥ 0.
    std : ndarray, shape (steps, 3)
        ARIMA forecast standard error (the bound argued in :func:`predict_obstacles`).
    arima : ndarray, shape (steps, 3)
        The ARIMA forecast x̂ alone.
    last_observation : ndarray, shape (3,)
        x_obs, the last valid value of each component.
    methods : tuple of str
        How each component was forecast (:data:`FORECAST_METHODS`).
    """

    mean: np.ndarray
    std: np.ndarray
    arima: np.ndarray
    last_observation: np.ndarray
    methods: tuple[str, ...]


def environment_state(environment, points, t=0.0, dynamic_positions=None) -> np.ndarray:
    """E = [ρ_obs, ‖c‖, H] at ``points`` (..., 3) and time(s) ``t`` [s], shape (..., 3).

    ρ_obs is the local density defined in docs/model.md (with the moving obstacles at
    ``dynamic_positions`` (N, 3) when given), ‖c‖ the current speed [m/s] and H the seabed
    height [m] below each point. ``environment`` is an
    :class:`auvfleet.environment.environment.Environment`.
    """
    p = np.asarray(points, dtype=np.float64)
    rho = environment.density(p, dynamic_positions)
    speed = np.linalg.norm(environment.current(p, t), axis=-1)
    return np.stack([rho, speed, environment.seabed(p)], axis=-1)


def predict_environment_state(
    history,
    steps: int,
    alpha: float = 0.7,
    forecaster: ArimaForecaster | None = None,
    *,
    key: Hashable = "environment",
) -> EnvironmentForecast:
    """Forecast E(t) = [ρ_obs, ‖c‖, H] and correct it towards the last observation.

    x_h = α · x̂_h + (1 − α) · x_obs (§3.1.3, Table 1: α = 0.7), where x̂ is the
    ARIMA forecast of each component and x_obs its last valid observation.

    Parameters
    ----------
    history : array_like, shape (T, 3)
        E sampled at a fixed step along a path or at a point over time (see
        :func:`environment_state`), oldest first; NaN = missing.
    steps : int
        Horizon in samples (Table 1: T_p = 10).
    alpha : float
        Weight of the ARIMA forecast, in [0, 1].
    forecaster : ArimaForecaster, optional
        Reuse across calls for its refit policy; None fits a fresh one.
    key : hashable
        The forecaster key of this series.

    Returns
    -------
    EnvironmentForecast
    """
    if not 0.0 <= alpha <= 1.0:
        raise ValueError(f"alpha must be in [0, 1], got {alpha}")
    x = np.asarray(history, dtype=np.float64)
    if x.ndim != 2 or x.shape[1] != 3:
        raise ValueError(f"history must have shape (T, 3), got {x.shape}")
    fc = ArimaForecaster() if forecaster is None else forecaster
    f = fc.forecast(x, steps, key=key)
    last = np.full(3, np.nan)
    for j in range(3):
        valid = x[np.isfinite(x[:, j]), j]
        if valid.size:
            last[j] = valid[-1]
    arima = np.where(np.isfinite(f.mean), f.mean, last)
    mean = alpha * arima + (1.0 - alpha) * last
    mean[:, 0] = np.clip(mean[:, 0], 0.0, 1.0)
    mean[:, 1] = np.maximum(mean[:, 1], 0.0)
    return EnvironmentForecast(mean, f.std, f.mean, last, f.methods)


# --------------------------------------------------------------------------------------
# Collision probability
# --------------------------------------------------------------------------------------
def collision_probability(pred_positions, pred_std, auv_positions, radius_sum) -> np.ndarray:
    """Probability that an obstacle comes within ``radius_sum`` of an AUV (§4.3).

    The obstacle's centre is X ~ N(μ, σ²·I₃) (isotropic Gaussian, σ per axis); the AUV is
    at a. With δ = ‖μ − a‖/σ and ρ = r/σ, ‖X − a‖/σ follows the non-central chi
    distribution with 3 degrees of freedom, whose CDF has the closed form

        P(‖X − a‖ ≤ r) = Φ(ρ − δ) − Φ(−ρ − δ) − [φ(ρ − δ) − φ(ρ + δ)] / δ,

    equal to ``scipy.stats.ncx2.cdf(ρ², 3, δ²)`` (Johnson, Kotz & Balakrishnan 1995,
    ch. 29) but cheaper to evaluate; at δ → 0 it tends to
    2Φ(ρ) − 1 − 2ρφ(ρ) (the central chi CDF), used for δ < 1e−6; at σ = 0 it is the
    indicator of ‖μ − a‖ ≤ r; where δ − ρ > 9 it is below Φ(−9) ≈ 1e−19 and returned as
    0. One compiled pass per element (a numba ufunc).

    Parameters
    ----------
    pred_positions : array_like, shape (..., 3)
        Predicted obstacle centres μ [m], e.g. (steps, N, 3).
    pred_std : array_like
        σ [m], broadcastable to ``pred_positions.shape[:-1]``, e.g. (steps, N).
    auv_positions : array_like, shape (..., 3)
        AUV positions a [m], broadcastable against ``pred_positions`` — e.g. (steps, 1, 3)
        for one AUV's rollout, or (K, steps, 1, 3) for K candidate rollouts.
    radius_sum : float or array_like
        Collision distance r [m] (obstacle radius + AUV radius, plus any margin),
        broadcastable against the result.

    Returns
    -------
    ndarray
        Probabilities in [0, 1] of the broadcast shape (a scalar for scalar inputs); NaN
        where an input is NaN.
    """
    mu = np.asarray(pred_positions, dtype=np.float64)
    a = np.asarray(auv_positions, dtype=np.float64)
    dist = np.sqrt(np.sum((mu - a) ** 2, axis=-1))
    return _noncentral_chi3_cdf(dist, np.asarray(pred_std, np.float64), radius_sum)


_SQRT_HALF = math.sqrt(0.5)
_INV_SQRT_2PI = 1.0 / math.sqrt(2.0 * math.pi)


@numba.vectorize(["float64(float64, float64, float64)"], cache=True)
def _noncentral_chi3_cdf(dist, sigma, r):  # pragma: no cover - jit
    """P(‖X − a‖ ≤ r) for X ~ N(μ, σ² I₃), ‖μ − a‖ = dist: the closed form above."""
    if math.isnan(dist) or math.isnan(sigma) or math.isnan(r):
        return math.nan
    if sigma <= 0.0:
        return 1.0 if dist <= r else 0.0
    delta = dist / sigma
    rho = r / sigma
    if delta - rho > 9.0:  # p <= Φ(ρ − δ) < 1.2e−19: far away, skip the special functions
        return 0.0
    if delta < 1e-6:  # central chi: 2Φ(ρ) − 1 − 2ρφ(ρ)
        p = math.erf(rho * _SQRT_HALF) - 2.0 * rho * _INV_SQRT_2PI * math.exp(-0.5 * rho * rho)
    else:
        lo = rho - delta
        hi = rho + delta
        p = (
            0.5 * math.erfc(-lo * _SQRT_HALF)
            - 0.5 * math.erfc(hi * _SQRT_HALF)
            - _INV_SQRT_2PI * (math.exp(-0.5 * lo * lo) - math.exp(-0.5 * hi * hi)) / delta
        )
    return min(max(p, 0.0), 1.0)

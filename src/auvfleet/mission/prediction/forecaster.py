"""The ARIMA forecaster of the prediction–correction (§3.1.3, §4.3).

:class:`ArimaForecaster` forecasts a multivariate series with an ARIMA(p, d, q) per
component (statsmodels). A full maximum-likelihood fit costs tens of milliseconds, far too
slow for every step of a simulation, so the forecaster refits only every ``refit_every``
observations and in between *applies* the fitted model to the new observations with a
compiled Kalman filter (:class:`_FilterBank`), which costs microseconds (see its Notes).

Core: no plotting, no file IO. statsmodels is imported on first use, so importing the
module stays cheap.

References
----------
.. [1] Box, G. E. P., Jenkins, G. M., Reinsel, G. C. & Ljung, G. M. (2015). *Time Series
   Analysis: Forecasting and Control*, 5th ed. Wiley.
.. [2] Durbin, J. & Koopman, S. J. (2012). *Time Series Analysis by State Space Methods*,
   2nd ed. Oxford University Press, §4.3 (Kalman filter) and §4.11 (forecasting).
.. [3] Seabold, S. & Perktold, J. (2010). statsmodels: econometric and statistical
   modeling with Python. *Proc. 9th Python in Science Conf.*
"""

from __future__ import annotations

import time
import warnings
from collections.abc import Hashable
from dataclasses import dataclass

import numba
import numpy as np

__all__ = ["ArimaForecaster", "Forecast"]

#: How each component of a :class:`Forecast` was produced.
FORECAST_METHODS = ("arima", "constant", "short", "failed", "empty")

_UPDATES = ("filter", "append", "extend")

# statsmodels' note that a non-state-space estimator differenced the series first (d > 0):
# expected and harmless, silenced with the convergence warnings.
_DIFFERENCED = "has been differenced to eliminate integration"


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

"""Prediction–correction: forecast moving obstacles and the environment state (§3.1.3, §4.3).

The paper corrects its plans with a *hybrid physical prior + data-driven correction*: an
ARIMA(p, d, q) forecast of what was observed, blended with a prior by a factor α
(Table 1: α = 0.7),

    x = α · x̂_ARIMA + (1 − α) · x_prior.

One module per job:

- :mod:`~auvfleet.mission.prediction.forecaster` — :class:`ArimaForecaster`, the ARIMA
  part (statsmodels fits, refitted rarely, applied in between by a compiled Kalman
  filter);
- :mod:`~auvfleet.mission.prediction.physics` — :class:`PhysicsPrior` and
  :func:`physics_rollout`, the noise-free obstacle model of §2.2.2;
- :mod:`~auvfleet.mission.prediction.blend` — :func:`predict_obstacles` (blended
  velocities integrated to positions, with their uncertainty) and
  :func:`predict_environment_state` (E = [ρ_obs, ‖c‖, H] corrected towards the last
  observation);
- :mod:`~auvfleet.mission.prediction.risk` — :func:`collision_probability`, the odds that
  a predicted obstacle comes within a given distance of an AUV.

Core: no plotting, no file IO.

References
----------
.. [1] Sun, B. & Lv, Z. (2025). Multi-AUV dynamic cooperative path planning with hybrid
   particle swarm and dynamic window algorithm in three-dimensional terrain and ocean
   current environment. *Biomimetics* 10(8), 536, §3.1.3 and §4.3.
"""

from auvfleet.mission.prediction.blend import (
    EnvironmentForecast,
    ObstaclePrediction,
    environment_state,
    predict_environment_state,
    predict_obstacles,
)
from auvfleet.mission.prediction.forecaster import ArimaForecaster, Forecast
from auvfleet.mission.prediction.physics import PhysicsPrior, physics_rollout
from auvfleet.mission.prediction.risk import collision_probability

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

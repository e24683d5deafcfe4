"""The fleet mission (Sun & Lv 2025 §5, Algorithm 1): fly the global plan in simulated time.

:func:`run_mission` flies a feasible global plan at Δt to the end and judges it: it is
the loop over :meth:`FleetSimulation.step <auvfleet.mission.fleet.FleetSimulation.step>`
(sense, decide, act, re-plan, record — see :mod:`auvfleet.mission.fleet`), then
:meth:`~auvfleet.mission.fleet.FleetSimulation.result`, the independent validator's
verdict on the executed trajectories. To watch or steer a mission between control
periods, step a :class:`~auvfleet.mission.fleet.FleetSimulation` directly.
"""

from __future__ import annotations

from collections.abc import Callable

from auvfleet.mission.fleet import FleetSimulation
from auvfleet.mission.result import MissionResult
from auvfleet.planning.plan import PlanResult
from auvfleet.scenario.model import Scenario

__all__ = ["run_mission"]


def run_mission(
    scenario: Scenario,
    env,
    plan: PlanResult,
    *,
    seed: int = 0,
    algorithm: str = "imopso",
    progress: Callable[[float, float, int, int], None] | None = None,
    initial_headings=None,
) -> MissionResult:
    """Fly ``plan`` in ``env`` and judge the executed trajectories independently.

    Parameters
    ----------
    scenario : Scenario
    env : Environment
    plan : PlanResult
        The fleet's global plan (its paths and timing).
    seed : int
        Seeds obstacle motion, sensor noise and re-planning.
    algorithm : str
        Global planner used for re-planning.
    progress : callable, optional
        ``progress(sim_time, max_time, arrived, fleet_size)`` after every step.
    initial_headings : array_like, shape (M,), optional
        Yaw of each AUV at the start [rad]; by default along its reference path.

    Returns
    -------
    MissionResult
    """
    simulation = FleetSimulation(
        scenario, env, plan, seed=seed, algorithm=algorithm, initial_headings=initial_headings
    )
    while not simulation.done:
        simulation.step()
        if progress is not None:
            progress(simulation.t, simulation.t_max, simulation.arrived, simulation.fleet_size)
    return simulation.result()

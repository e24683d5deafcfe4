"""The dynamic missions (paper Figs 21–25): each global planner's plan flown by the fleet
with the improved DWA among moving obstacles, over the seeds.

The median missions and the planners' cost curves are drawn by
:func:`auvfleet.reproduce.figures.draw_dynamic_mission` and
:func:`~auvfleet.reproduce.figures.draw_dynamic_curves`.
"""

from __future__ import annotations

import numpy as np

from ..sections import Section, Table, fmt, pm
from ..stats import mean_std
from .base import ALGORITHMS, NAMES, Experiment

__all__ = ["DYNAMIC_FIELDS", "DynamicExperiment"]

DYNAMIC_FIELDS = (
    ("success", "missions where every AUV arrived without collision"),
    ("collisions", "collisions"),
    ("min_separation", "least AUV separation [m]"),
    ("min_obstacle_distance", "least distance to a moving obstacle [m]"),
    ("max_deviation", "largest deviation from the global path [m]"),
    ("mean_deviation", "mean deviation [m]"),
    ("energy", "energy"),
    ("replans", "re-plans"),
    ("recoveries", "recoveries"),
    ("sim_time", "mission time [s]"),
    ("deviation_markers", "deviation markers"),
)


class DynamicExperiment(Experiment):
    name = "dynamic"
    title = "Global planners followed by the DWA mission (paper Figs 21–25)"

    def specs(self, setup):
        return [
            setup.spec("mission", a, s, setup.budget()) for a in ALGORITHMS for s in setup.seeds
        ]

    def _runs(self, setup, results):
        return {
            a: [results[setup.spec("mission", a, s, setup.budget())].result for s in setup.seeds]
            for a in ALGORITHMS
        }

    def summarise(self, setup, results):
        runs = self._runs(setup, results)
        numeric = [k for k, _ in DYNAMIC_FIELDS if k not in ("success",)]
        cols = [
            "algorithm",
            "n",
            "plan_feasible_share",
            "success_share",
            "reached_share",
            "collisions_total",
        ]
        for k in numeric:
            if k != "collisions":
                cols += [f"{k}_mean", f"{k}_std"]
        cols += ["min_separation_min"]
        rows, shown, per_run = [], [], []
        for a, rs in runs.items():
            ms = [r["mission"] for r in rs]
            feasible = float(np.mean([r["plan"]["feasible"] for r in rs]))
            success = float(np.mean([m["success"] for m in ms]))
            reached = sum(m["reached"] for m in ms) / sum(m["fleet"] for m in ms)
            coll = int(sum(m["collisions"] for m in ms))
            row = [a, len(ms), feasible, success, reached, coll]
            stats_ = {}
            for k in numeric:
                if k == "collisions":
                    continue
                stats_[k] = mean_std([m[k] for m in ms])
                row += list(stats_[k])
            row.append(float(min(m["min_separation"] for m in ms)))
            rows.append(row)
            shown.append(
                [
                    NAMES[a],
                    f"{sum(r['plan']['feasible'] for r in rs)}/{len(rs)}",
                    f"{sum(m['success'] for m in ms)}/{len(ms)}",
                    str(coll),
                    f"{pm(*stats_['min_separation'], 1)} (least {fmt(row[-1], 1)})",
                    pm(*stats_["max_deviation"], 1),
                    pm(*stats_["energy"], 0),
                    pm(*stats_["replans"], 1),
                    pm(*stats_["sim_time"], 0),
                ]
            )
            per_run += [
                [
                    a,
                    s,
                    r["plan"]["feasible"],
                    r["plan"]["total_fitness"],
                    *(m[k] for k, _ in DYNAMIC_FIELDS),
                    m["reached"],
                    m["fleet"],
                ]
                for s, r, m in zip(setup.seeds, rs, ms, strict=True)
            ]
        table = Table(
            "dynamic",
            "Missions in the dynamic scene: mean ± std over seeds",
            cols,
            rows,
            [
                "global planner",
                "plan feasible",
                "mission success",
                "collisions",
                "AUV separation [m]",
                "max deviation [m]",
                "energy",
                "re-plans",
                "mission time [s]",
            ],
            shown,
            note=(
                "Each run plans globally with the named algorithm (same seed and budget as "
                "in the comparison), then flies the fleet with the improved DWA among the "
                "moving obstacles and the current, re-planning with IMOPSO's re-planner when "
                "the path is blocked. Success: every AUV reached its goal and the independent "
                "check of the executed tracks found no collision with terrain, solids, "
                "moving obstacles or another AUV. A global plan the validator rejects is "
                "flown all the same, as in the paper: the DWA and re-planning must repair "
                "it. The paper gives pictures and cost curves only (no numbers)."
            ),
        )
        total_coll = sum(r[5] for r in rows)
        findings = [
            f"Collisions over all {sum(len(rs) for rs in runs.values())} missions: {total_coll}.",
            "Missions completed (every AUV at its goal, no collision): "
            + ", ".join(
                f"{NAMES[a]} {sum(r['mission']['success'] for r in rs)}/{len(rs)}"
                for a, rs in runs.items()
            )
            + ".",
            "Mean mission energy (lowest first): "
            + ", ".join(
                f"{NAMES[a]} {fmt(mean_std([r['mission']['energy'] for r in runs[a]])[0], 0)}"
                for a in sorted(
                    ALGORITHMS, key=lambda a: mean_std([r["mission"]["energy"] for r in runs[a]])[0]
                )
            )
            + ".",
        ]
        return Section(
            self.name,
            self.title,
            question=(
                "When the fleet flies each planner's global paths among moving obstacles, "
                "in the current, with the improved DWA as the local planner, do the AUVs "
                "reach their goals safely, how far do they depart from the global paths, "
                "and what does each planner's start cost in energy and re-planning?"
            ),
            method=f"Plan with each algorithm, then fly the mission; {setup.describe()}.",
            tables=[table],
            data_tables=[
                Table(
                    "dynamic_runs",
                    "Per seed",
                    [
                        "algorithm",
                        "seed",
                        "plan_feasible",
                        "plan_total_fitness",
                        *(k for k, _ in DYNAMIC_FIELDS),
                        "reached",
                        "fleet",
                    ],
                    per_run,
                    [],
                    [],
                ),
            ],
            findings=findings,
            headline=(0, 1),
            data={"runs": runs},
        )

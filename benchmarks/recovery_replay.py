"""Replay a mission and look at one AUV's local decisions beside a moving obstacle.

    python benchmarks/recovery_replay.py SCENARIO --seed S --auv auv-3 --from 44 --to 56

The mission is planned and flown twice with the same seed (so identically): the first
flight records the moving obstacles' true track; in the second, at each of the AUV's DWA
decisions between ``--from`` and ``--to`` [s], it prints

- the decision: speed, recovery or not, admissible candidates, the control chosen;
- the nearest obstacle in sight: the gap to its surface now [m], and how far its predicted
  centre is from where it truly is 1, ⌈T_p/2⌉ and T_p steps ahead [m], against the
  prediction's σ per axis there [m] (the 3-D error of an isotropic Gaussian is about 1.6 σ);
- an oracle: a grid of targets (v, ω, w) held over ``--steps`` steps and rolled out as the
  DWA rolls its candidates, against the obstacles' *true* track (σ = 0): the best least gap
  to contact any of them keeps (solids, the band's floor, walls, the obstacles' surfaces),
  and the share that keeps out of contact — whether an escape existed with perfect
  knowledge of the obstacles.

The oracle ignores the neighbours (their rollouts are the DWA's own announcements, not a
truth). SCENARIO is a built-in name or a scenario file; ``--algorithm`` and ``--param`` as
for ``auvfleet run``. Nothing is written.
"""

from __future__ import annotations

import argparse
import math

import numpy as np

from auvfleet.environment.build import build_loaded
from auvfleet.mission import dwa
from auvfleet.mission.dwa_candidates import dynamic_window
from auvfleet.mission.fleet import FleetSimulation
from auvfleet.mission.slack import contact_slack
from auvfleet.planning.plan import plan_fleet
from auvfleet.scenario.load import load_scenario


def fly(scenario, env, plan, seed, algorithm, on_decision=None):
    """Fly the mission; the obstacles' true centres after each step, (steps + 1, N, 3)."""
    sim = FleetSimulation(scenario, env, plan, seed=seed, algorithm=algorithm)
    sim.on_decision = on_decision
    truth = [np.array(sim.obstacles.positions, dtype=np.float64)]
    while not sim.done:
        sim.step()
        truth.append(np.array(sim.obstacles.positions, dtype=np.float64))
    return sim, np.stack(truth)


def oracle(sim, state, limits, hazards, truth, k0, steps):
    """Best least gap to contact [m] over a grid of held targets against the true track,
    the share of targets out of contact, and the best target."""
    cfg, dt = sim.config, sim.dt
    future = truth[k0 + 1 : k0 + 1 + steps]
    if future.shape[0] < steps:  # the mission ended before: hold the last state
        future = np.concatenate([future, np.repeat(future[-1:], steps - future.shape[0], 0)])
    true = dwa.Hazards(future, np.zeros(future.shape[:2]), hazards.radii, truth[k0])
    lo, hi = dynamic_window(state, limits, dt, steps)
    grid = np.meshgrid(
        np.linspace(lo[0], hi[0], 9),
        np.linspace(lo[1], hi[1], 15),
        np.linspace(lo[2], hi[2], 5),
        indexing="ij",
    )
    targets = np.stack([g.ravel() for g in grid], axis=1)
    r = dwa._roll(sim.env, sim.t, state, limits, targets, dt, steps, cfg, true)
    contact = contact_slack(sim.env, state, r, true, [], sim.safety, limits)
    best = int(np.argmax(contact))
    return float(contact[best]), float(np.mean(contact > 0.0)), targets[best]


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("scenario")
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--auv", required=True, help="the AUV's name")
    ap.add_argument("--from", dest="t0", type=float, default=0.0, help="[s]")
    ap.add_argument("--to", dest="t1", type=float, default=math.inf, help="[s]")
    ap.add_argument("--steps", type=int, default=15, help="the oracle's horizon [steps]")
    ap.add_argument("--algorithm", default="imopso")
    args = ap.parse_args(argv)

    loaded = load_scenario(args.scenario)
    scenario = loaded.scenario
    names = [a.name for a in scenario.auvs]
    if args.auv not in names:
        ap.error(f"--auv: no AUV named {args.auv!r} (the scenario has {', '.join(names)})")
    who = names.index(args.auv)
    env = build_loaded(loaded)
    plan = plan_fleet(scenario, env, algorithm=args.algorithm, seed=args.seed)
    first, truth = fly(scenario, env, plan, args.seed, args.algorithm)
    print(f"first flight: {first.arrived}/{first.fleet_size} arrived, t = {first.t:.1f} s")

    def watch(sim, m, state, hazards, decision):
        if m != who or not args.t0 <= sim.t <= args.t1:
            return
        k0 = sim.steps  # truth[k0] is the obstacles' state this decision saw
        line = (
            f"t={sim.t:8.1f} v={state.speed:.2f} "
            f"{'RECOVERY' if decision.recovery else 'ok      '} "
            f"adm={decision.admissible:3d} control={np.round(decision.control, 2)}"
        )
        seen = np.flatnonzero(hazards.seen)
        if seen.size:
            gaps = np.linalg.norm(hazards.now[seen] - state.position, axis=1) - hazards.radii[seen]
            i = int(np.argmin(gaps))
            j, gap = int(seen[i]), float(gaps[i])
            T = hazards.positions.shape[0]
            ks = sorted({0, (T - 1) // 2, T - 1})
            later = truth[np.minimum(k0 + 1 + np.array(ks), len(truth) - 1), j]
            err = np.linalg.norm(hazards.positions[ks, j] - later, axis=1)
            line += (
                f" | obstacle {j} gap {gap:.1f} m, prediction error "
                f"{'/'.join(f'{e:.1f}' for e in err)} m vs σ "
                f"{'/'.join(f'{s:.1f}' for s in hazards.std[ks, j])} m"
            )
        best, share, target = oracle(sim, state, sim.auvs[m].limits, hazards, truth, k0,
                                     args.steps)  # fmt: skip
        line += f" | oracle: best {best:.2f} m, {share:.0%} free, target {np.round(target, 2)}"
        print(line, flush=True)

    second, _ = fly(scenario, env, plan, args.seed, args.algorithm, watch)
    result = second.result()
    print(f"second flight: {second.arrived}/{second.fleet_size} arrived, "
          f"collisions {[(c.auv, c.with_, round(c.t, 1)) for c in result.collisions]}")  # fmt: skip
    return 0


if __name__ == "__main__":
    raise SystemExit(main())

"""Random scenarios: seamount fields, island mazes, canyons and windows of the real Salish Sea.

:func:`random_scenario` draws a whole scenario — terrain, solids, moving obstacles, a frozen
layered current and a fleet of 2–10 AUVs — from a seed, and returns its TOML text and the
terrain file it names; :func:`write_random_scenario` writes them into a folder
(``auvfleet scenario random``). The scene is one of four kinds:

- ``seamounts``: the procedural terrain of the paper's §2.1 with a field of Gaussian seamounts,
  sonar cylinders and reef cuboids;
- ``islands``: an island maze, a height grid (``terrain.npy``) whose islands rise to the sea
  surface, with channels between them;
- ``canyon``: a height grid of a plateau — land, or water too shallow to fly over — cut by
  a winding deep canyon;
- ``real``: a geo scenario on a window of the real Salish Sea bathymetry that ships with
  matplotlib (``topobathy.npz``), written beside the scenario as a GEBCO-layout NetCDF file.

Every AUV's straight start–goal line is blocked — it runs at least the altitude band's
lower edge ``altitude[0]`` deep into the seabed, land, or a solid — and this is checked on
the scene's terrain heights and solids (for ``real``, on a resampling of the file within
millimetres of the loader's), every draw being retried until it holds. Starts and goals
lie in the water with room: 2·altitude[0] + the planner's altitude margin above the highest
seabed within d_safe, within the altitude band, at least max(altitude[0], 5 % of the depth)
below the surface, d_safe clear of the solids' threat band, away from the domain's faces;
at least 2·d_safe from each other; a goal's depth within a tenth of its horizontal
distance of its start's; and (in the grid kinds) in one connected body of navigable
water. Moving obstacles cross the straight lines where the water has room for them,
their tracks kept clear of the seabed, the surface and the solids.
The current's layers have backgrounds up to half the cruise speed, to which vortices add;
``max_current`` caps the whole field at a fraction of the cruise speed (scaling it after
every draw, so the rest of the scene is unchanged).

Every length of the scene follows its size: between the default scenario's 200 m box and
salish-sea's 30 km, a quantity q is interpolated log-linearly,
q(L) = q_200·(L / 200 m)^k with k = ln(q_30km / q_200) / ln(150), and extrapolated by the
same law outside that range.

Every random draw comes from one :class:`numpy.random.Generator` seeded from
``numpy.random.SeedSequence([seed, kind_index])``, passed down to each step. When no kind is
given it is a function of the seed alone (a hash by ``SeedSequence(seed)``, not a draw), and
the fleet size is always drawn first, so ``random_scenario(s)`` is the same scene as
``random_scenario(s, kind, auvs)`` with the kind and count it chose.

The generator writes scenario files, but it lives in the environment package, not in
:mod:`auvfleet.scenario`: every draw is checked on the scene's
:class:`~auvfleet.environment.terrain.Terrain` and
:class:`~auvfleet.environment.obstacles.StaticObstacles`, and the scenario package comes
before the environment in the data flow (it imports nothing of it).
"""

from auvfleet.environment.random_scenes.generate import (
    random_scenario,
    write_random_scenario,
    write_scene,
)
from auvfleet.environment.random_scenes.scene import (
    DEFAULT_SIZE,
    KINDS,
    SCENARIO_FILE,
    SIZE_LIMITS,
    RandomScene,
    RandomSceneError,
)

__all__ = [
    "DEFAULT_SIZE",
    "KINDS",
    "SCENARIO_FILE",
    "SIZE_LIMITS",
    "RandomScene",
    "RandomSceneError",
    "random_scenario",
    "write_random_scenario",
    "write_scene",
]

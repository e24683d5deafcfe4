"""Tests of the layered current fields and their interpolation."""

import numpy as np
import pytest
from scipy.interpolate import RegularGridInterpolator

from auvfleet.environment import current_kernels
from auvfleet.environment.currents import LayeredCurrent, Vortex
from auvfleet.environment.frozen_current import FrozenLambOseenCurrent
from auvfleet.environment.navier_stokes import lamb_oseen_velocity, lamb_oseen_vorticity


@pytest.fixture(scope="module")
def field():
    """A small random field on an uneven layer and time grid (x, y must be uniform)."""
    rng = np.random.default_rng(7)
    x = np.linspace(-10.0, 50.0, 7)
    y = np.linspace(5.0, 25.0, 5)
    z = np.array([10.0, 22.0, 60.0])
    t = np.array([0.0, 5.0, 10.0, 17.5])
    shape = (t.size, z.size, y.size, x.size)
    return LayeredCurrent(x, y, z, t, rng.normal(size=shape), rng.normal(size=shape))


def _reference(cur, points, t):
    return current_kernels._velocity_reference(
        cur.x, cur.y, cur.layers_z, cur.t, cur.u, cur.v, points, t
    )


def _random_queries(cur, n, rng, spill=0.0):
    """Points and times inside the grid, or spilling out by `spill` of each range."""
    lo = np.array([cur.x[0], cur.y[0], cur.layers_z[0], cur.t[0]])
    hi = np.array([cur.x[-1], cur.y[-1], cur.layers_z[-1], cur.t[-1]])
    pad = spill * (hi - lo)
    q = rng.uniform(lo - pad, hi + pad, (n, 4))
    return q[:, :3], q[:, 3]


# --- interpolation -----------------------------------------------------------------------


def test_interpolation_is_exact_on_every_node(field):
    tt, zz, yy, xx = np.meshgrid(field.t, field.layers_z, field.y, field.x, indexing="ij")
    points = np.stack([xx, yy, zz], axis=-1)
    out = field.velocity(points, tt)
    np.testing.assert_allclose(out[..., 0], field.u, rtol=0, atol=1e-13)
    np.testing.assert_allclose(out[..., 1], field.v, rtol=0, atol=1e-13)
    assert np.all(out[..., 2] == 0.0)


@pytest.mark.parametrize("axis", ["x", "y", "z", "t"])
def test_midpoint_is_the_mean_of_its_two_neighbours(field, axis):
    i_t, i_z, i_y, i_x = 1, 1, 2, 3
    base = {"x": field.x[i_x], "y": field.y[i_y], "z": field.layers_z[i_z], "t": field.t[i_t]}
    nodes = {"x": field.x, "y": field.y, "z": field.layers_z, "t": field.t}[axis]
    index = {"x": i_x, "y": i_y, "z": i_z, "t": i_t}[axis]
    base[axis] = 0.5 * (nodes[index] + nodes[index + 1])
    out = field.velocity([base["x"], base["y"], base["z"]], base["t"])
    pos = {"t": 0, "z": 1, "y": 2, "x": 3}[axis]
    lower = [i_t, i_z, i_y, i_x]
    upper = list(lower)
    upper[pos] += 1
    for comp, values in enumerate((field.u, field.v)):
        assert out[comp] == pytest.approx(0.5 * (values[tuple(lower)] + values[tuple(upper)]))


def test_cell_centre_is_the_mean_of_its_sixteen_corners(field):
    point = [0.5 * (field.x[2] + field.x[3]), 0.5 * (field.y[0] + field.y[1]), 41.0]
    out = field.velocity(point, 7.5)
    corners = np.s_[1:3, 1:3, 0:2, 2:4]
    assert out[0] == pytest.approx(field.u[corners].mean())
    assert out[1] == pytest.approx(field.v[corners].mean())


def test_random_points_agree_with_scipy_regular_grid_interpolator(field):
    rng = np.random.default_rng(11)
    points, t = _random_queries(field, 500, rng)
    out = field.velocity(points, t)
    axes = (field.t, field.layers_z, field.y, field.x)
    query = np.column_stack([t, points[:, 2], points[:, 1], points[:, 0]])
    for comp, values in enumerate((field.u, field.v)):
        expected = RegularGridInterpolator(axes, values, method="linear")(query)
        np.testing.assert_allclose(out[:, comp], expected, rtol=1e-12, atol=1e-12)


def test_kernel_matches_numpy_reference_inside_and_outside_the_grid(field):
    rng = np.random.default_rng(5)
    # 40 % spill on every side: about half the points clamp in at least one of x, y, z, t.
    points, t = _random_queries(field, 20_000, rng, spill=0.4)
    out = field.velocity(points, t)
    np.testing.assert_allclose(out, _reference(field, points, t), rtol=1e-12, atol=1e-13)
    outside = (points[:, 0] < field.x[0]) | (t > field.t[-1]) | (points[:, 2] < field.layers_z[0])
    assert outside.mean() > 0.3
    # Scalar time, shared by every point, goes through the same kernel.
    np.testing.assert_allclose(
        field.velocity(points, 30.0), _reference(field, points, 30.0), rtol=1e-12, atol=1e-13
    )


def test_kernel_finds_cells_of_very_uneven_layers_and_snapshots():
    # The kernel guesses a cell from the mean spacing and walks from there; here the guess
    # is several cells off for most queries.
    rng = np.random.default_rng(13)
    x, y = np.linspace(0.0, 30.0, 4), np.linspace(0.0, 20.0, 3)
    z = np.array([0.0, 0.5, 1.0, 2.0, 50.0, 51.0, 100.0])
    t = np.array([0.0, 0.1, 0.2, 90.0, 95.0, 400.0])
    shape = (t.size, z.size, y.size, x.size)
    cur = LayeredCurrent(x, y, z, t, rng.normal(size=shape), rng.normal(size=shape))
    points = rng.uniform([-5.0, -5.0, -10.0], [35.0, 25.0, 110.0], (20_000, 3))
    times = rng.uniform(-10.0, 410.0, 20_000)
    np.testing.assert_allclose(
        cur.velocity(points, times), _reference(cur, points, times), rtol=1e-12, atol=1e-13
    )


def test_serial_and_parallel_kernels_are_bitwise_equal(field):
    rng = np.random.default_rng(8)
    points, t = _random_queries(field, 5000, rng, spill=0.2)
    args = (points, t, field._geometry, field.layers_z, field.t, field._uv)
    serial, parallel = np.empty((5000, 3)), np.empty((5000, 3))
    current_kernels.velocity_range(0, 5000, *args, serial)
    current_kernels.velocity_parallel(*args, parallel)
    np.testing.assert_array_equal(serial, parallel)


def test_values_hold_beyond_the_grid_layers_and_snapshots(field):
    x_far, y_in = field.x[-1] + 100.0, field.y[2]
    np.testing.assert_array_equal(
        field.velocity([x_far, y_in, 22.0], 5.0), field.velocity([field.x[-1], y_in, 22.0], 5.0)
    )
    below = field.velocity([field.x[1], field.y[1], -500.0], -3.0)
    assert below[0] == pytest.approx(field.u[0, 0, 1, 1])
    above = field.velocity([field.x[1], field.y[1], 1e4], 1e6)
    assert above[1] == pytest.approx(field.v[-1, -1, 1, 1])


def test_nan_queries_give_nan(field):
    out = field.velocity([[np.nan, 10.0, 20.0], [0.0, 10.0, 20.0]], [1.0, 1.0])
    assert np.all(np.isnan(out[0])) and np.all(np.isfinite(out[1]))
    assert np.all(np.isnan(field.velocity([0.0, 10.0, 20.0], np.nan)))
    assert np.array_equal(
        np.isnan(_reference(field, [[np.nan, 10.0, 20.0], [0.0, 10.0, 20.0]], 1.0)),
        np.isnan(out),
    )


def test_leading_shapes_and_time_broadcasting(field):
    rng = np.random.default_rng(2)
    p, m, s = 4, 3, 6
    points, _ = _random_queries(field, p * m * s, rng, spill=0.1)
    grid_points = points.reshape(p, m, s, 3)
    t_ms = rng.uniform(-2.0, 20.0, (m, s))
    out = field.velocity(grid_points, t_ms)
    assert out.shape == (p, m, s, 3)
    flat_t = np.broadcast_to(t_ms, (p, m, s)).reshape(-1)
    np.testing.assert_array_equal(out.reshape(-1, 3), field.velocity(points, flat_t))
    assert field.velocity(points, 3.0).shape == (p * m * s, 3)
    single = field.velocity(points[0], 3.0)
    assert single.shape == (3,)
    np.testing.assert_array_equal(single, field.velocity(points[:1], [3.0])[0])
    assert field.velocity(np.empty((0, 3)), 1.0).shape == (0, 3)
    with pytest.raises(ValueError, match="broadcast"):
        field.velocity(grid_points, np.zeros(m))
    with pytest.raises(ValueError, match=r"\(\.\.\., 3\)"):
        field.velocity(np.zeros((5, 2)), 0.0)


def test_max_speed_bounds_every_query(field):
    brute = np.sqrt(field.u**2 + field.v**2).max()
    assert field.max_speed == pytest.approx(brute, rel=1e-15)
    rng = np.random.default_rng(4)
    points, t = _random_queries(field, 10_000, rng, spill=0.2)
    assert np.linalg.norm(field.velocity(points, t), axis=-1).max() <= field.max_speed


def test_snapshots_round_trip(field):
    snap = field.snapshots()
    assert set(snap) == {"x", "y", "layers_z", "t", "u", "v"}
    assert snap["u"].shape == field.u.shape and snap["u"].flags.c_contiguous
    snap["u"][...] = 0.0  # a copy: the field itself must not change
    assert np.any(field.u != 0.0)
    rebuilt = LayeredCurrent(**field.snapshots())
    rng = np.random.default_rng(9)
    points, t = _random_queries(field, 1000, rng, spill=0.2)
    np.testing.assert_array_equal(rebuilt.velocity(points, t), field.velocity(points, t))
    assert rebuilt.snapshot_dt == field.t[1] - field.t[0]


def test_stored_field_is_read_only(field):
    with pytest.raises(ValueError):
        field.u[0, 0, 0, 0] = 1.0


def test_constructor_rejects_inconsistent_grids():
    x, y = np.linspace(0, 10, 4), np.linspace(0, 10, 3)
    good = np.zeros((2, 1, 3, 4))
    with pytest.raises(ValueError, match="shape"):
        LayeredCurrent(x, y, [0.0], [0.0, 1.0], good[:, :, :, :3], good[:, :, :, :3])
    with pytest.raises(ValueError, match="uniformly"):
        LayeredCurrent([0.0, 1.0, 3.0, 4.0], y, [0.0], [0.0, 1.0], good, good)
    with pytest.raises(ValueError, match="increasing"):
        LayeredCurrent(x, y, [0.0], [1.0, 0.0], good, good)


# --- the Navier–Stokes build -------------------------------------------------------------


def _ns_kwargs(**changes):
    kwargs = dict(
        layers_z=[20.0, 45.0, 70.0],
        backgrounds=[(0.0, 0.0), (0.10, 0.04), (0.2, -0.05)],
        vortices=[
            Vortex((60.0, 50.0), 40.0, 15.0, layers=(1, 2)),
            Vortex((110.0, 90.0), -30.0, 12.0, layers=(0,)),
        ],
        nu=0.5,
        domain_x=(0.0, 150.0),
        domain_y=(10.0, 130.0),
        margin=20.0,
        grid=64,
        duration=40.0,
        snapshot_dt=10.0,
    )
    kwargs.update(changes)
    return kwargs


@pytest.fixture(scope="module")
def ns_field():
    return LayeredCurrent.from_navier_stokes(**_ns_kwargs())


def test_navier_stokes_build_covers_the_box_and_keeps_the_layout(ns_field):
    cur = ns_field
    spacing = (150.0 + 2 * 20.0) / 64
    np.testing.assert_allclose(np.diff(cur.x), spacing)
    np.testing.assert_allclose(np.diff(cur.y), spacing)
    assert cur.x[0] < 0.0 and cur.x[1] <= 0.0 + 1e-9
    assert cur.x[-1] > 150.0 and cur.x[-2] >= 150.0 - 1e-9
    assert cur.y[0] < 10.0 and cur.y[-1] > 130.0
    np.testing.assert_array_equal(cur.t, [0.0, 10.0, 20.0, 30.0, 40.0])
    assert cur.u.shape == (5, 3, cur.y.size, cur.x.size)
    assert cur.snapshot_dt == 10.0


def test_navier_stokes_layers_get_their_vortices_and_backgrounds(ns_field):
    cur = ns_field
    gx, gy = np.meshgrid(cur.x, cur.y)
    h = cur.x[1] - cur.x[0]
    side = 64 * h

    def d(f, axis):  # fourth-order central difference, valid on [2:-2]
        f = np.moveaxis(f, axis, 0)
        out = (8 * (f[3:-1] - f[1:-3]) - (f[4:] - f[:-4])) / (12 * h)
        return np.moveaxis(out, 0, axis)

    def curl(u, v):
        return d(v, 1)[2:-2, :] - d(u, 0)[:, 2:-2]

    # Layers 1 and 2 hold the +40 vortex, layer 0 the −30 one; the background adds no
    # vorticity, and the periodic square removes each layer's mean Γ/side² (§2.3 of the paper).
    plus = lamb_oseen_vorticity(gx, gy, 0.0, (60.0, 50.0), 40.0, 15.0, 0.5) - 40.0 / side**2
    minus = lamb_oseen_vorticity(gx, gy, 0.0, (110.0, 90.0), -30.0, 12.0, 0.5) + 30.0 / side**2
    for layer, expected in enumerate((minus, plus, plus)):
        omega = curl(cur.u[0, layer], cur.v[0, layer])
        # Differences on a 3 m grid against cores of 12–15 m: error ~ (h/r_c)⁴ ≲ 4e-3 of
        # the peak; a vortex in the wrong layer or place would be off by the whole peak.
        peak = np.abs(expected).max()
        np.testing.assert_allclose(omega, expected[2:-2, 2:-2], atol=0.005 * peak)
    # The spatial mean of the vortex-induced velocity of a periodic square is zero, so the
    # mean over the stored window is close to the background (exact without vortices).
    for layer, background in enumerate(((0.0, 0.0), (0.10, 0.04), (0.2, -0.05))):
        mean = cur.u[:, layer].mean(), cur.v[:, layer].mean()
        np.testing.assert_allclose(mean, background, atol=0.02)


def test_navier_stokes_layer_without_vortices_is_its_background_exactly():
    cur = LayeredCurrent.from_navier_stokes(
        **_ns_kwargs(vortices=[Vortex((60.0, 50.0), 40.0, 15.0, layers=(0,))])
    )
    np.testing.assert_array_equal(cur.u[:, 2], 0.2)
    np.testing.assert_array_equal(cur.v[:, 1], 0.04)
    assert np.abs(cur.u[:, 0]).max() > 0.1


def test_navier_stokes_vortex_drifts_with_its_layer(ns_field):
    # The +40 vortex in layer 2 drifts with (0.2, −0.05) m/s: after 40 s by (8, −2) m.
    cur = ns_field
    h = cur.x[1] - cur.x[0]
    omega = np.gradient(cur.v[-1, 2], h, axis=1) - np.gradient(cur.u[-1, 2], h, axis=0)
    weight = np.clip(omega, 0.0, None) ** 2  # the core only, not the uniform −Γ/side²
    gx, gy = np.meshgrid(cur.x, cur.y)
    centre = (np.sum(weight * gx) / weight.sum(), np.sum(weight * gy) / weight.sum())
    np.testing.assert_allclose(centre, (68.0, 48.0), atol=0.05)


def test_navier_stokes_build_is_deterministic(ns_field):
    again = LayeredCurrent.from_navier_stokes(**_ns_kwargs())
    for key, value in ns_field.snapshots().items():
        np.testing.assert_array_equal(again.snapshots()[key], value, err_msg=key)


def test_navier_stokes_build_with_zero_margin_wraps_periodically():
    cur = LayeredCurrent.from_navier_stokes(**_ns_kwargs(margin=0.0, duration=10.0))
    assert cur.x[0] < 0.0 and cur.x[-1] > 150.0
    # Nodes one period apart are the same node of the periodic square.
    period = round(150.0 / (cur.x[1] - cur.x[0]))
    np.testing.assert_array_equal(cur.u[..., 0], cur.u[..., period])


def test_vortex_layer_indices_are_checked():
    with pytest.raises(ValueError, match="layer index 3"):
        LayeredCurrent.from_navier_stokes(
            **_ns_kwargs(vortices=[Vortex((0.0, 0.0), 1.0, 5.0, layers=(3,))])
        )
    with pytest.raises(ValueError, match="core radius"):
        Vortex((0.0, 0.0), 1.0, 0.0)
    assert Vortex([1, 2], 3, 4, layers=[0, 1]) == Vortex((1.0, 2.0), 3.0, 4.0, (0, 1))


# --- the frozen analytic mode ------------------------------------------------------------


def _frozen(**changes):
    kwargs = _ns_kwargs(**changes)
    for solver_only in ("margin", "grid"):
        kwargs.pop(solver_only)
    return FrozenLambOseenCurrent(**kwargs, spacing=5.0)


def test_frozen_at_t0_without_background_is_the_lamb_oseen_sum():
    vortices = [Vortex((40.0, 60.0), 50.0, 15.0), Vortex((100.0, 80.0), -35.0, 20.0)]
    cur = _frozen(backgrounds=np.zeros((3, 2)), vortices=vortices)
    rng = np.random.default_rng(1)
    points = rng.uniform([-20.0, 0.0, 0.0], [170.0, 140.0, 90.0], (2000, 3))
    out = cur.velocity(points, 0.0)
    u, v = lamb_oseen_velocity(
        points[:, 0],
        points[:, 1],
        0.0,
        [(40.0, 60.0), (100.0, 80.0)],
        [50.0, -35.0],
        [15.0, 20.0],
        0.5,
    )
    np.testing.assert_allclose(out[:, 0], u, rtol=1e-12, atol=1e-15)
    np.testing.assert_allclose(out[:, 1], v, rtol=1e-12, atol=1e-15)
    assert np.all(out[:, 2] == 0.0)


def test_frozen_vortices_drift_and_spread_and_blend_linearly_in_z():
    cur = _frozen()
    t = 30.0
    x, y = np.meshgrid(np.linspace(0, 150, 31), np.linspace(10, 130, 25))
    for layer, z in enumerate(cur.layers_z):
        ubg, vbg = cur.backgrounds[layer]
        u_exp, v_exp = np.full(x.shape, ubg), np.full(x.shape, vbg)
        for vortex in cur.vortices:
            if layer in vortex.layers:
                c = np.array(vortex.center) + np.array([ubg, vbg]) * t
                du, dv = lamb_oseen_velocity(
                    x, y, t, c, vortex.circulation, vortex.core_radius, cur.nu
                )
                u_exp, v_exp = u_exp + du, v_exp + dv
        out = cur.velocity(np.stack([x, y, np.full(x.shape, z)], axis=-1), t)
        np.testing.assert_allclose(out[..., 0], u_exp, rtol=1e-12, atol=1e-15)
        np.testing.assert_allclose(out[..., 1], v_exp, rtol=1e-12, atol=1e-15)
    pts = np.stack([x, y], axis=-1)

    def at(z):
        return cur.velocity(np.concatenate([pts, np.full((*x.shape, 1), z)], axis=-1), t)

    np.testing.assert_allclose(at(0.4 * 20.0 + 0.6 * 45.0), 0.4 * at(20.0) + 0.6 * at(45.0))
    np.testing.assert_array_equal(at(-100.0), at(20.0))
    np.testing.assert_array_equal(at(500.0), at(70.0))
    # Time is held outside [0, duration], as for the stored field.
    p = np.array([70.0, 60.0, 45.0])
    np.testing.assert_array_equal(cur.velocity(p, -10.0), cur.velocity(p, 0.0))
    np.testing.assert_array_equal(cur.velocity(p, 1e4), cur.velocity(p, cur.duration))


def test_frozen_max_speed_is_a_tight_bound():
    vortex = Vortex((75.0, 70.0), 60.0, 15.0)
    cur = _frozen(backgrounds=[(0.1, 0.0)] * 3, vortices=[vortex], duration=20.0)
    fine = FrozenLambOseenCurrent(
        cur.layers_z,
        cur.backgrounds,
        cur.vortices,
        cur.nu,
        cur.domain_x,
        cur.domain_y,
        cur.duration,
        cur.snapshot_dt,
        spacing=0.5,
    )
    snap = fine.snapshots()
    sampled = np.sqrt(snap["u"] ** 2 + snap["v"] ** 2).max()
    assert sampled <= cur.max_speed <= 1.01 * sampled


def test_frozen_snapshots_have_the_stored_layout_and_interpolate_back():
    cur = _frozen()
    snap = cur.snapshots()
    assert set(snap) == {"x", "y", "layers_z", "t", "u", "v"}
    assert snap["x"][0] == 0.0 and snap["x"][-1] == 150.0 and np.diff(snap["x"]).max() <= 5.0
    np.testing.assert_array_equal(snap["t"], [0.0, 10.0, 20.0, 30.0, 40.0])
    shape = (5, 3, snap["y"].size, snap["x"].size)
    assert snap["u"].shape == shape and snap["v"].shape == shape
    stored = LayeredCurrent(**snap)
    tt, zz, yy, xx = np.meshgrid(snap["t"], snap["layers_z"], snap["y"], snap["x"], indexing="ij")
    nodes = np.stack([xx, yy, zz], axis=-1)
    np.testing.assert_allclose(stored.velocity(nodes, tt), cur.velocity(nodes, tt), atol=1e-13)


def test_frozen_handles_all_leading_shapes():
    cur = _frozen()
    rng = np.random.default_rng(6)
    points = rng.uniform([0.0, 10.0, 0.0], [150.0, 130.0, 80.0], (2, 3, 4, 3))
    t = rng.uniform(0.0, 40.0, (3, 4))
    out = cur.velocity(points, t)
    assert out.shape == (2, 3, 4, 3)
    flat_t = np.broadcast_to(t, (2, 3, 4)).reshape(-1)
    np.testing.assert_array_equal(out.reshape(-1, 3), cur.velocity(points.reshape(-1, 3), flat_t))
    assert cur.velocity(points[0, 0, 0], 3.0).shape == (3,)


def test_frozen_and_solved_fields_agree_for_one_small_vortex():
    # A single vortex is an exact solution, drifting with the background, so the two modes
    # differ only by the periodic square's removed circulation (a solid-body correction of
    # Γr/(2·side²) ≈ 7 mm/s at r = 50 m, side = 270 m) and by interpolation: measured max
    # 1.7 % and rms 0.7 % of max_speed (0.34 m/s).
    kwargs = _ns_kwargs(vortices=[Vortex((75.0, 70.0), 20.0, 15.0)], grid=96, margin=60.0)
    solved = LayeredCurrent.from_navier_stokes(**kwargs)
    frozen = _frozen(vortices=[Vortex((75.0, 70.0), 20.0, 15.0)])
    rng = np.random.default_rng(12)
    points = rng.uniform([40.0, 35.0, 0.0], [110.0, 105.0, 80.0], (3000, 3))
    t = rng.uniform(0.0, 40.0, 3000)
    diff = solved.velocity(points, t) - frozen.velocity(points, t)
    assert np.abs(diff).max() <= 0.04 * frozen.max_speed
    assert np.sqrt(np.mean(diff**2)) <= 0.015 * frozen.max_speed


@pytest.mark.parametrize(
    "key, value, match",
    [
        ("layers_z", [45.0, 20.0, 70.0], "increasing"),
        ("backgrounds", [(0.0, 0.0)], "shape"),
        ("domain_x", (10.0, 0.0), "domain_x"),
    ],
)
def test_frozen_rejects_bad_setup(key, value, match):
    with pytest.raises(ValueError, match=match):
        _frozen(**{key: value})


def test_reference_weights_are_a_partition_of_unity(field):
    # The reference sums 16 corner terms; their weights must add up to 1 anywhere.
    rng = np.random.default_rng(0)
    points, t = _random_queries(field, 200, rng, spill=0.3)
    ones = np.ones_like(field.u)
    const = current_kernels._velocity_reference(
        field.x, field.y, field.layers_z, field.t, ones, 2 * ones, points, t
    )
    np.testing.assert_allclose(const[:, 0], 1.0, rtol=1e-14)
    np.testing.assert_allclose(const[:, 1], 2.0, rtol=1e-14)

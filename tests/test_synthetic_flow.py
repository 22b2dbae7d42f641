"""Known-answer tests of the synthetic survey's flow field, geometry and options (no rendering)."""

import math

import numpy as np
import pytest

from riverflow.engine.errors import RiverFlowError
from riverflow.engine.synthetic import build_world, resolve_parameters


@pytest.fixture(scope="module")
def moderate():
    return build_world("moderate", seed=3, with_renderer=False)


def _open_water_points(world, n=4000, seed=0, clearance=0.05):
    """Random points in open water at least ``clearance`` m from banks and rocks."""
    rng = np.random.default_rng(seed)
    reach = world.reach
    x = rng.uniform(-0.8, 0.8, n) * reach.half_length
    eta = rng.uniform(-1, 1, n)
    y = reach.centreline(x) + eta * 0.5 * reach.width(x)
    X, Y = reach.to_map(x, y)
    keep = (np.abs(eta) < 1 - 2 * clearance / world.params.width) & \
        ~reach.in_emergent_boulder(X, Y, margin=clearance)
    return X[keep], Y[keep]


def test_velocity_is_divergence_free_to_discretisation_error(moderate):
    X, Y = _open_water_points(moderate)
    p = moderate.params
    # velocity gradients are of order mean_speed / (width / 2); compare the divergence with it
    scale = p.mean_speed / (0.5 * p.width)
    div_coarse = np.abs(moderate.flow.divergence(X, Y, 0.02))
    div_fine = np.abs(moderate.flow.divergence(X, Y, 0.01))
    assert np.mean(div_coarse) / scale < 1e-3
    # central differences: halving the step divides the error by ~4 (second order), down to round-off
    assert np.mean(div_fine) < 0.4 * np.mean(div_coarse) or np.mean(div_fine) / scale < 1e-6
    # the strain itself is not small: the divergence is not zero because the field is uniform
    ue, _ = moderate.flow.velocity(X + 0.01, Y)
    uw, _ = moderate.flow.velocity(X - 0.01, Y)
    assert np.mean(np.abs(ue - uw) / 0.02) > 100 * np.mean(div_fine)


def test_speed_vanishes_at_banks_and_inside_emergent_boulders_and_peaks_on_thalweg(moderate):
    reach, flow, p = moderate.reach, moderate.flow, moderate.params
    right, left, _ = reach.bank_lines(step=0.5)
    # 5 mm inside the water: the profile (1 - zeta^4) takes the speed to 0 at the shoreline
    x = np.linspace(-0.8, 0.8, 200) * reach.half_length
    for side in (-1, 1):
        y = reach.centreline(x) + side * (0.5 * reach.width(x) - 0.005)
        u, v = flow.velocity(*reach.to_map(x, y))
        assert np.max(np.hypot(u, v)) < 0.02 * p.mean_speed
    emergent = [b for b in reach.boulders if b.emergent]
    assert emergent, "moderate has emergent boulders"
    for b in emergent:
        ang = np.linspace(0, 2 * math.pi, 50)
        rr = np.linspace(0, 0.98, 5)[:, None] * b.radius
        u, v = flow.velocity(b.x + rr * np.cos(ang), b.y + rr * np.sin(ang))
        assert np.max(np.hypot(u, v)) == 0.0
        # not just masked: the stream function itself is constant over the rock (no flow through it)
        psi = flow.psi(b.x + rr * np.cos(ang), b.y + rr * np.sin(ang))
        assert np.ptp(psi) / (0.5 * b.radius) < 1e-6   # m/s: any flow through the rock is below 1e-6 m/s
        # no slip on the rock: 1 cm outside the rim the water is still nearly still
        u, v = flow.velocity(b.x + (b.radius + 0.01) * np.cos(ang), b.y + (b.radius + 0.01) * np.sin(ang))
        assert np.max(np.hypot(u, v)) < 0.05 * p.mean_speed
    # a section far from every boulder: mean speed Q / W within 2 %, maximum on the thalweg (zeta = 0)
    outer = np.linspace(12, 0.95 * reach.half_length, 60)
    cand = np.concatenate([outer, -outer])
    far = [x for x in cand if min(abs(x - reach.to_local(b.x, b.y)[0]) for b in reach.boulders) > 4.0]
    xs = max(far, key=lambda x: abs(reach.thalweg_offset(x)))   # a bend apex, far from every boulder
    eta = np.linspace(-1, 1, 2001)[1:-1]
    y = reach.centreline(xs) + eta * 0.5 * reach.width(xs)
    X, Y = reach.to_map(np.full_like(y, xs), y)
    u, v = flow.velocity(X, Y)
    speed = np.hypot(u, v)
    # flux through the section = psi(left bank) - psi(right bank) = Q: the mean of the component
    # along the reach axis over the section width is Q / W(x)
    along = u * reach.axis[0] + v * reach.axis[1]
    expected_mean = p.mean_speed * p.width / reach.width(xs)
    assert abs(np.mean(along) - expected_mean) / expected_mean < 0.005
    # the fastest line lies on the thalweg, moved towards the outer bank of the bend (eta = s)
    eta_max = eta[np.argmax(along)]
    c = reach.skew(xs)
    assert abs(c) > 0.1 and np.sign(eta_max) == np.sign(c)
    # (1 - eta^4)(1 + c eta) peaks where 4 eta^3 (1 + c eta) = c (1 - eta^4)
    e = eta[np.argmin(np.abs(4 * eta ** 3 * (1 + c * eta) - c * (1 - eta ** 4)))]
    assert abs(eta_max - e) < 0.01
    # G'(0) = 1 / 1.6 per half width: about 1.25 x the section mean over the thalweg
    assert 1.2 < along.max() / expected_mean < 1.7
    assert speed.max() < 1.05 * along.max()


def test_submerged_boulder_slows_the_surface_over_its_crest(moderate):
    from riverflow.engine.synthetic.flow_field import SurfaceFlow

    reach, flow = moderate.reach, moderate.flow
    submerged = [b for b in reach.boulders if not b.emergent]
    assert submerged
    for i, (b, *_rest) in enumerate(flow._perturbations):
        if b.emergent:
            continue
        before = SurfaceFlow(reach)   # the same field up to, not including, this boulder
        before._perturbations = flow._perturbations[:i]
        u, v = flow.velocity(np.array([b.x]), np.array([b.y]))
        u0, v0 = before.velocity(np.array([b.x]), np.array([b.y]))
        ratio = math.hypot(u[0], v[0]) / math.hypot(u0[0], v0[0])
        # psi + alpha (psi_B - psi) exp(-(r/L)^2): at the crest psi = psi_B and the speed is (1 - alpha) x
        # (later boulders may still add up to 1e-4 of their own weight there)
        assert abs(ratio - (1 - b.strength)) < 2e-3


def test_preset_speeds_span_slow_to_fast_reaches():
    means = {}
    for name in ("calm", "moderate", "fast"):
        w = build_world(name, seed=1, with_renderer=False)
        X, Y = _open_water_points(w, n=3000)
        u, v = w.flow.velocity(X, Y)
        means[name] = float(np.mean(np.hypot(u, v)))
    assert 0.1 <= means["calm"] <= 0.3
    assert 0.35 <= means["moderate"] <= 0.7
    assert 0.7 <= means["fast"] <= 1.5


def test_same_seed_same_world_other_seed_other_world():
    a = build_world("small", seed=7, with_renderer=False)
    b = build_world("small", seed=7, with_renderer=False)
    c = build_world("small", seed=8, with_renderer=False)
    assert a.reach.boulders == b.reach.boulders
    np.testing.assert_array_equal(a.gcps.pixels, b.gcps.pixels)
    assert a.reach.boulders != c.reach.boulders


def test_rk4_advection_matches_a_finer_integration(moderate):
    X, Y = _open_water_points(moderate, n=500, clearance=0.3)
    X1, Y1 = moderate.flow.advect(X, Y, 1 / 30)
    X2, Y2 = moderate.flow.advect(X, Y, 1 / 30, substeps=16)
    assert np.max(np.hypot(X1 - X2, Y1 - Y2)) < 1e-6   # metres: far below a pixel (0.015 m)


def test_unknown_or_invalid_options_are_refused_with_the_valid_ones_named():
    with pytest.raises(RiverFlowError, match="Valid options:.*noise_sigma"):
        resolve_parameters("small", nosie_sigma=3)
    with pytest.raises(RiverFlowError, match="Choose one of: calm, moderate"):
        resolve_parameters("tsunami")
    with pytest.raises(RiverFlowError, match="tilt=80.0 is outside"):
        resolve_parameters("small", tilt=80)
    assert resolve_parameters("small", texture_style="foam", tracer_size=(0.02, 0.05)).tracer_size == (0.02, 0.05)


def test_randomised_appearance_is_valid_seeded_and_varied():
    from riverflow.engine.synthetic import randomised_appearance

    looks = [randomised_appearance(s) for s in range(12)]
    assert randomised_appearance(3) == looks[3]
    for look in looks:
        p = resolve_parameters("moderate", **look)   # every drawn value is accepted
        assert p.mean_speed == 0.5 and p.width == 9.0   # the river itself is untouched
    assert len({look["texture_style"] for look in looks}) >= 3
    gsds = [look["gsd"] for look in looks]
    assert max(gsds) / min(gsds) > 1.5
    # a randomised small survey still fits its GCPs and boulders
    world = build_world("small", seed=9, with_renderer=False, **randomised_appearance(9, "small"))
    assert len(world.gcps.ids) >= 4


def test_fem_model_error_is_smooth_bounded_and_switchable():
    from riverflow.engine.synthetic.fem_model import build_fem_mesh

    world = build_world("small", seed=2, with_renderer=False)
    p = world.params
    exact = build_fem_mesh(world.reach, world.flow, resolve_parameters("small", fem_error=False),
                           np.random.default_rng(0))
    assert np.array_equal(exact.u, exact.u_true) and np.array_equal(exact.v, exact.v_true)
    mesh = build_fem_mesh(world.reach, world.flow, p, np.random.default_rng(0))
    moving = np.hypot(mesh.u_true, mesh.v_true) > 0.05
    ratio = np.hypot(mesh.u, mesh.v)[moving] / np.hypot(mesh.u_true, mesh.v_true)[moving]
    turn = np.degrees(np.angle((mesh.u + 1j * mesh.v)[moving] / (mesh.u_true + 1j * mesh.v_true)[moving]))
    assert 1 + 0.2 * p.fem_bias - 1e-9 <= ratio.min() and ratio.max() <= 1 + p.fem_bias + 1e-9
    assert np.max(np.abs(turn)) <= p.fem_rotation + 1e-9 and np.std(turn) > 0.2 * p.fem_rotation
    # smooth: neighbouring nodes (one triangle edge apart) differ by a small fraction of the amplitude
    e = mesh.triangles[:, :2]
    assert np.max(np.abs(mesh.rotation[e[:, 0]] - mesh.rotation[e[:, 1]])) < 0.25 * p.fem_rotation

"""Set-up 2, the fender: its mesh, the plane through its markers, the scenario and a short run."""

import dataclasses
import math

import numpy as np
import pytest

from drake_contact.law.surfaces import FENDER, FenderSurface, fender_gradient, fender_height
from drake_contact.resources import FENDER_MESH, models_dir
from drake_contact.scenario import (
    apply_fender_plane,
    dump_scenario,
    load_setup,
    measured_markers,
    true_surface,
    validate_scenario,
)
from drake_contact.scenario.fender import (
    chord_error_bound,
    fender_obj_text,
    plane_through_points,
)


def load_scenario(*args, **kwargs):
    return load_setup(*args, **kwargs).scenario


def _read_obj(text):
    vertices = np.array(
        [[float(x) for x in line.split()[1:]] for line in text.splitlines() if line[:2] == "v "]
    )
    faces = np.array(
        [[int(i) - 1 for i in line.split()[1:]] for line in text.splitlines() if line[:2] == "f "]
    )
    return vertices, faces


@pytest.fixture(scope="module")
def mesh():
    return _read_obj((models_dir() / FENDER_MESH).read_text())


def test_committed_mesh_is_the_generators_output():
    # Regenerating gives the committed file byte for byte (python -m drake_contact.scenario.fender).
    assert (models_dir() / FENDER_MESH).read_text() == fender_obj_text()


def test_mesh_vertices_lie_on_the_surface_and_the_bumps_have_amplitude_A(mesh):
    vertices, _ = mesh
    top = vertices[vertices[:, 2] > FENDER.bottom]
    # On the smooth surface to the file's 9 decimals.
    np.testing.assert_allclose(top[:, 2], fender_height(top[:, 0], top[:, 1]), atol=1e-9)
    crown = -(FENDER.radius - np.sqrt(FENDER.radius**2 - top[:, 1] ** 2))
    bumps = top[:, 2] - crown
    # |A sin sin| <= A; the 10 x 5 mm grid samples the peaks within (1 - cos(k h / 2))^2 of A.
    assert np.abs(bumps).max() <= FENDER.amplitude + 1e-9
    assert np.abs(bumps).max() >= FENDER.amplitude * 0.99


def test_mesh_is_closed_and_outward(mesh):
    vertices, faces = mesh
    edges = {}
    for a, b, c in faces:
        for e in ((a, b), (b, c), (c, a)):
            edges[e] = edges.get(e, 0) + 1
    # Watertight and consistently oriented: every directed edge once, its reverse once.
    assert all(n == 1 for n in edges.values())
    assert all((b, a) in edges for a, b in edges)
    p0, p1, p2 = (vertices[faces[:, i]] for i in range(3))
    volume = np.einsum("ni,ni->n", p0, np.cross(p1, p2)).sum() / 6.0
    # Outward faces give a positive volume: the slab's, within the chord error over its area.
    u = np.linspace(*FENDER.u_range, 601)
    v = np.linspace(*FENDER.v_range, 2001)
    U, V = np.meshgrid(u, v, indexing="ij")
    area = np.ptp(u) * np.ptp(v)
    expected = (fender_height(U, V) - FENDER.bottom).mean() * area
    assert volume == pytest.approx(expected, abs=chord_error_bound() * area + 1e-6)


def test_top_triangles_face_along_the_surface_normal(mesh):
    vertices, faces = mesh
    p0, p1, p2 = (vertices[faces[:, i]] for i in range(3))
    top = (p0[:, 2] > FENDER.bottom) & (p1[:, 2] > FENDER.bottom) & (p2[:, 2] > FENDER.bottom)
    n = np.cross(p1[top] - p0[top], p2[top] - p0[top])
    n /= np.linalg.norm(n, axis=1, keepdims=True)
    c = (p0[top] + p1[top] + p2[top]) / 3
    smooth = FenderSurface((0.0, 0.0, 0.0)).normal_at_uv(c[:, 0], c[:, 1])
    # A flat triangle's normal is the smooth normal somewhere on it: they differ by at most the
    # normal's turn over one cell diagonal (curvature bound times its length).
    kappa = (
        1.0 / FENDER.radius
        + FENDER.amplitude * sum((2 * math.pi / w) ** 2 for w in FENDER.wavelength) * 2
    )
    diagonal = math.hypot(*FENDER.step)
    angle = np.arccos(np.clip(np.einsum("ni,ni->n", n, smooth), -1, 1))
    assert angle.max() <= kappa * diagonal


def test_normal_is_the_gradients_and_the_distance_is_along_it():
    surface = FenderSurface((0.45, 0.125, 0.3))
    rng = np.random.default_rng(3)
    uv = rng.uniform([-0.12, -0.4], [0.12, 0.4], (50, 2))
    gu, gv = fender_gradient(uv[:, 0], uv[:, 1])
    eps = 1e-6
    fd_u = (fender_height(uv[:, 0] + eps, uv[:, 1]) - fender_height(uv[:, 0] - eps, uv[:, 1])) / (
        2 * eps
    )
    np.testing.assert_allclose(gu, fd_u, atol=1e-8)
    s = np.c_[uv, fender_height(uv[:, 0], uv[:, 1])] + np.array(surface.origin)
    n = surface.normal_at_uv(uv[:, 0], uv[:, 1])
    np.testing.assert_allclose(
        n, np.c_[-gu, -gv, np.ones(50)] / np.sqrt(1 + gu**2 + gv**2)[:, None]
    )
    # A point d along the normal from s is d from the surface, while d is below the surface's
    # smallest radius of curvature (here 1 / kappa > 0.03 m).
    for d in (-0.004, 0.0, 0.002, 0.02):
        xn, Q = surface.local_frame(s + d * n)
        np.testing.assert_allclose(xn, d, atol=1e-9)
        np.testing.assert_allclose(Q[:, :, 0], n, atol=1e-7)


def test_plane_through_three_points_on_a_known_plane():
    a, b, c = 0.1, -0.2, 0.3  # z = a x + b y + c
    xy = np.array([[0.0, 0.0], [1.0, 0.2], [0.3, 0.9]])
    P = np.c_[xy, a * xy[:, 0] + b * xy[:, 1] + c]
    normal, point = plane_through_points(P[::-1])  # any order: the normal faces +z
    np.testing.assert_allclose(normal, np.array([-a, -b, 1.0]) / math.sqrt(1 + a * a + b * b))
    np.testing.assert_allclose(point, P.mean(axis=0))
    with pytest.raises(ValueError, match="fender.markers"):
        plane_through_points([[0, 0, 0], [1, 1, 1], [2, 2, 2]])


def test_fender_scenario_plane_is_the_markers_plane():
    scenario = load_scenario("fender")
    normal, point = plane_through_points(measured_markers(scenario))
    np.testing.assert_allclose(scenario.surface.normal, normal)
    np.testing.assert_allclose(scenario.surface.point, point)
    # The markers are on the panel, and so are x^c and x^l (the law's plane misses them).
    panel = true_surface(scenario)
    for p in scenario.fender.markers + [scenario.contact_point, scenario.leave_point]:
        assert abs(panel.distance(np.array(p))) < 1e-9
    # Without noise the plane passes through the markers themselves.
    exact = load_scenario("fender", overrides=["fender.marker_noise=0"])
    n, p = np.array(exact.surface.normal), np.array(exact.surface.point)
    np.testing.assert_allclose((np.array(exact.fender.markers) - p) @ n, 0.0, atol=1e-15)
    # The noise comes from the seed: the same seed the same plane, another seed another one.
    again = apply_fender_plane(dataclasses.replace(scenario, surface=exact.surface))
    assert again.surface == scenario.surface
    other = load_scenario("fender", overrides=["seed=1"])
    assert other.surface.normal != scenario.surface.normal


def test_fender_scenario_dump_reloads_to_the_same_plane(tmp_path):
    scenario = load_scenario("fender")
    dump_scenario(scenario, tmp_path / "scenario.yaml")
    again = load_scenario(scenario_file=tmp_path / "scenario.yaml")
    assert again.surface == scenario.surface


@pytest.mark.parametrize(
    "override, field",
    [
        ("fender.markers=[[0.35,-0.05,0.3],[0.55,-0.05,0.2934339437895155],[0.45,0.3,0.2947]]",
         "fender.markers\\[0\\]"),
        ("fender.marker_noise=-0.001", "fender.marker_noise"),
        ("surface.collision_geometry=halfspace", "surface.collision_geometry"),
        ("surface_offset=0.01", "surface_offset"),
        ("tilt_deg=5", "tilt_deg"),
        ("contact_point=[0.45,0.0,0.3]", "contact_point"),
    ],
)  # fmt: skip
def test_fender_scenario_rejects_bad_fields(override, field):
    with pytest.raises(ValueError, match=field):
        load_scenario("fender", overrides=[override])


def test_campaign_trials_measure_the_markers_again():
    from drake_contact.studies.trials import trial_setup, trial_specs

    specs = trial_specs(load_setup("fender"), 2, seed=0, baseline="identity")
    trials = [trial_setup(spec).scenario for spec in specs]  # each validated when resolved
    planes = [trial.surface for trial in trials]
    assert planes[0] == planes[1]  # paired: the law and M = I see the same plane
    assert planes[0] != planes[2]  # another trial, other measurements
    for trial in trials:
        validate_scenario(trial)


def test_short_run_touches_the_panel_not_the_plane():
    from drake_contact.law import Phase
    from drake_contact.metrics.analysis import contact_intervals
    from drake_contact.run import RunScenario
    from drake_contact.scenario import make_law

    # 3 mm above the panel near x^c, moving at delta: the run ends after the touch, before the
    # departure switch.
    setup = load_setup(
        "fender",
        overrides=[
            "initial_position=[0.5,-0.01,0.1005]",
            "initial_velocity=[0.0,0.0,-0.001]",
            "duration=5.0",
        ],
    )
    scenario = setup.scenario
    logs = RunScenario(setup).logs
    intervals = contact_intervals(logs.f_normal_plant, 1e-12)
    assert intervals, "the tool never touched the fender"
    k = intervals[0][0]
    p = logs.p_WT_plant[k]
    panel = true_surface(scenario)
    plane = make_law(scenario).surface
    # The tip point is the sphere's lowest along the plane's normal; where the panel's normal is
    # theta from it, the sphere touches when the tip point is R (1 - cos theta) above the panel's
    # tangent plane; the mesh lies within chord_error_bound of the smooth panel; one plant step
    # moves the tool at most |delta| dt.
    _, Q = panel.local_frame(p)
    theta = math.acos(float(Q[0, :, 0] @ np.asarray(scenario.surface.normal)))
    speed = abs(scenario.modulation.delta)
    bound = 0.02 * (1 - math.cos(theta)) + chord_error_bound() + speed * scenario.plant.time_step
    assert abs(logs.xn_plant[k]) <= bound
    # Where it touches, the panel lies above the law's plane: the law still believes the tool
    # that far up, so the position latch could not see the contact; fender's force latch
    # (contact_detection = force) enters CONTACT when the filtered reading reaches the detection
    # level: after the touch by about the time the tip takes to carry it at |delta| (the flat
    # press curve's depth; the crowned panel's patch is smaller), the sensor's delay and a tick,
    # and the filter's lag (2 / w for w^2 / (s + w)^2); a regression guard at twice that.
    below = np.array([p[0], p[1], float(panel.height(p))])
    gap = float(plane.distance(below))
    assert gap > 1e-3
    assert float(plane.distance(p)) == pytest.approx(gap, abs=bound)
    phase = logs.phase.ravel()
    assert phase.max() == Phase.CONTACT
    latched = logs.t[np.argmax(phase >= Phase.CONTACT)]
    m = scenario.modulation
    press = setup.station.press_curve(scenario.contact)
    lag = press.depth(m.contact_detection_force) / speed + scenario.sensing.force_delay
    lag += scenario.controller.period + 2.0 / m.force_filter_bandwidth
    assert 0.0 <= latched - logs.t_plant[k] <= 2.0 * lag
    assert float(plane.distance(logs.p_WT[np.argmax(phase >= Phase.CONTACT)])) > 1e-3


def test_tip_on_the_panel_makes_a_hydroelastic_contact_surface():
    from pydrake.geometry import HydroelasticContactRepresentation
    from pydrake.systems.framework import DiagramBuilder

    from drake_contact.stations.arm import AddArmPlant, PlantBlocks, SolveToolNormalIK
    from drake_contact.stations.iiwa import IIWA, MakeIiwaControlPlant

    setup = load_setup("fender")
    scenario = setup.scenario
    builder = DiagramBuilder()
    plant, scene_graph, arm, _ = AddArmPlant(builder, IIWA, **PlantBlocks(setup))
    plant.Finalize()
    diagram = builder.Build()
    context = diagram.CreateDefaultContext()
    # The tip 0.5 mm into the panel at x^c (along z, about its normal there).
    p = np.array(scenario.contact_point) - [0.0, 0.0, 5e-4]
    q = SolveToolNormalIK(
        MakeIiwaControlPlant(gravity=scenario.gravity), IIWA, p, scenario.surface.normal
    )
    plant.SetPositions(plant.GetMyMutableContextFromRoot(context), arm, q)
    query = scene_graph.get_query_output_port().Eval(scene_graph.GetMyContextFromRoot(context))
    surfaces, points = query.ComputeContactSurfacesWithFallback(
        HydroelasticContactRepresentation.kPolygon
    )
    # The rigid mesh meets the compliant tip as hydroelastic contact, no point-contact fallback.
    assert len(surfaces) == 1 and surfaces[0].num_faces() > 0
    assert points == []


def test_fender_model_uses_only_its_own_mesh():
    text = (models_dir() / "fender.sdf").read_text()
    import re

    assert set(re.findall(r"<uri>([^<]*)</uri>", text)) == {FENDER_MESH}

"""The iiwa 14 on tilted tables, a rigid sphere and a rigid cylinder: the tool is held along the
(local) normal, the law touches once and leaves at x^l; M = I bounces.

Runs: tilted leave at 20 and 45 deg, leave at 45 deg with M = I, the sphere and the cylinder with
the law and with M = I (their full runs are marked ``slow``).

The 3-D tilt is about the world x axis (``_tilt_about_x``): leave's task runs along +y, and the
tilt about the world y axis through the table's centre takes the task out of the arm's reach
already at 20 deg (a positive angle lifts the start out of reach, a negative one sinks x^c below
what the arm reaches with the tool along -n). See the report for the ``apply_tilt`` change.
"""

import numpy as np
import pytest
from pydrake.geometry import Cylinder, Role, Sphere
from pydrake.math import RotationMatrix
from pydrake.systems.analysis import Simulator

from drake_contact.law import CurvedSurface, Phase
from drake_contact.run import RunScenario, without_modulation
from drake_contact.scenario import load_setup, make_surface
from drake_contact.stations.arm import TIP_FRAME, SetArmInitialState, tool_orientation
from drake_contact.stations.iiwa import IIWA, NOMINAL_POSTURE, MakeIiwaStation
from drake_contact.systems.tool_pose_command import ToolPoseCommand

#: Every test here is slow (full runs, builds, browsers): the fast subset is ``-m "not slow"``.
pytestmark = pytest.mark.slow

TILTS = (20.0, 45.0)
CURVED = ("sphere", "cylinder")
#: m/s: |vn| at the first touch may exceed |delta| = 0.01 m/s by 1 mm/s (the servo's lag).
PRE_CONTACT_SPEED = 0.011
#: m: Objectives 2 and 3 (the departure latches on the first 5 ms tick past x^l, so the leave
#: error includes up to a tick of sliding).
POSITION_ERROR = 0.005
#: m: the curved-surface contact error, a regression guard (a limit a little above what
#: `drake-contact run sphere` and `cylinder` give today; the brief's objective is 10 mm): Eq 16 at the entry
#: touches sooner than a fixed omega did, with less time for Eq 6 to bring the tool over x^c.
CURVED_CONTACT_ERROR = 3e-3


def tilted_leave(angle, overrides=()):
    """``leave`` with ``tilt_deg = angle``: the task rotated about the world x axis through the
    surface point (+angle turns the table toward the start, and the slide climbs)."""
    return load_setup("leave", overrides=[f"tilt_deg={angle}", *overrides])


def tool_axis_errors(setup, logs) -> np.ndarray:
    """Per tick: the angle (rad) between the tool's +z and -n, n the (local) outward normal of the
    surface at the logged tool tip."""
    scenario = setup.scenario
    plant = MakeIiwaStation(setup).plant
    context = plant.CreateDefaultContext()
    tip = plant.GetFrameByName(TIP_FRAME)
    surface = make_surface(scenario.surface)
    if isinstance(surface, CurvedSurface):
        normals = surface.normal_at(logs.p_WT)
    else:
        normals = np.broadcast_to(surface.normal, logs.p_WT.shape)
    angles = []
    for q, n in zip(logs.state[:, :7], normals, strict=True):
        plant.SetPositions(context, q)
        z = tip.CalcPoseInWorld(context).rotation().matrix()[:, 2]
        angles.append(np.arccos(np.clip(-z @ n, -1.0, 1.0)))
    return np.array(angles)


# -- fixtures: each run once per module ---------------------------------------------------------


@pytest.fixture(scope="module")
def tilted():
    # Long enough past the departure on every tilt to show the latch and the lift-off.
    return {a: RunScenario(tilted_leave(a, ["duration=8.5"])) for a in TILTS}


@pytest.fixture(scope="module")
def tilted_identity():
    # Long enough for the unmodulated impact's rebound to land again.
    return RunScenario(without_modulation(tilted_leave(45.0, ["duration=6.5"])))


@pytest.fixture(scope="module")
def curved():
    return {name: RunScenario(load_setup(name)) for name in CURVED}


@pytest.fixture(scope="module")
def curved_identity():
    # Long enough for the unmodulated impact and its first bounce.
    return {
        name: RunScenario(without_modulation(load_setup(name, overrides=["duration=2.5"])))
        for name in CURVED
    }


# -- tilted tables ------------------------------------------------------------------------------


def test_tool_orientation_points_the_tool_along_minus_any_normal():
    plant = MakeIiwaStation(load_setup("leave")).plant
    tip = plant.GetFrameByName(TIP_FRAME)
    context = plant.CreateDefaultContext()
    plant.SetPositions(context, NOMINAL_POSTURE)
    R_nominal = tip.CalcPoseInWorld(context).rotation()
    rng = np.random.default_rng(0)
    normals = [*np.eye(3), -np.eye(3)[0], [0.0, 0.0, -1.0], *rng.normal(size=(50, 3))]
    for normal in normals:
        n = np.asarray(normal) / np.linalg.norm(normal)
        R = tool_orientation(plant, IIWA, tip, normal)
        np.testing.assert_allclose(R.col(2), -n, atol=1e-12)
        # The smallest turn from the nominal orientation: as large as the tool axis' own turn.
        turn = (R @ R_nominal.inverse()).ToAngleAxis().angle()
        assert turn == pytest.approx(np.arccos(np.clip(R_nominal.col(2) @ -n, -1, 1)), abs=1e-9)


@pytest.mark.parametrize("angle", TILTS)
def test_tilted_table_is_welded_along_the_tilted_normal(angle):
    setup = tilted_leave(angle)
    scenario = setup.scenario
    a = np.radians(angle)
    np.testing.assert_allclose(scenario.surface.normal, [0.0, -np.sin(a), np.cos(a)], atol=1e-12)
    # The task turns with the table: x^c is on it, the start 0.3 m above it.
    surface = make_surface(scenario.surface)
    assert surface.distance(scenario.contact_point) == pytest.approx(0.0, abs=1e-12)
    assert surface.distance(scenario.initial_position) == pytest.approx(0.3, abs=1e-12)
    plant = MakeIiwaStation(setup).plant
    X_WS = plant.GetBodyByName("surface").EvalPoseInWorld(plant.CreateDefaultContext())
    np.testing.assert_allclose(X_WS.rotation().matrix()[:, 2], scenario.surface.normal, atol=1e-12)
    np.testing.assert_allclose(X_WS.translation(), scenario.surface.point, atol=1e-12)


@pytest.mark.parametrize("angle", TILTS)
def test_tilted_leave_touches_once_slowly_at_xc_and_leaves_at_xl(tilted, angle):
    m = tilted[angle].metrics
    assert m.impacts == 1 and m.stable
    assert -PRE_CONTACT_SPEED <= m.pre_contact_velocity <= 0.0
    assert m.pre_transition_velocity < -0.15  # the approach is leave's
    assert m.contact_error <= POSITION_ERROR
    assert m.leave_error <= POSITION_ERROR
    assert tilted[angle].logs.phase[-1] == Phase.DEPARTED


@pytest.mark.parametrize("angle", TILTS)
def test_tool_stays_normal_to_the_tilted_table(tilted, angle):
    result = tilted[angle]
    # The start's IK meets the orientation to 1e-3 rad; DiffIK then holds it (a regression guard:
    # a limit a little above today's error, which even an unmodulated impact stays under).
    errors = tool_axis_errors(result.setup, result.logs)
    assert errors.max() < np.radians(0.05)


def test_tilted_leave_without_modulation_bounces(tilted, tilted_identity):
    m, modulated = tilted_identity.metrics, tilted[45.0].metrics
    # The unmodulated tool hits at the nominal DS's speed and bounces.
    assert m.impacts >= 1 and not m.stable and m.liftoff_point is not None
    assert m.pre_contact_velocity < -0.1
    assert m.peak_normal_force > 100 * modulated.peak_normal_force


# -- curved surfaces ----------------------------------------------------------------------------


def test_tool_pose_command_aims_the_tool_along_the_local_normal_of_the_commanded_point():
    setup = load_setup("sphere")
    scenario = setup.scenario
    plant = MakeIiwaStation(setup).plant
    tip = plant.GetFrameByName(TIP_FRAME)
    surface = make_surface(scenario.surface)
    R_ref = RotationMatrix.MakeXRotation(np.pi)  # the tool pointing down
    command = ToolPoseCommand(plant, tip, R_ref, 0.005, surface=surface)
    fixed = ToolPoseCommand(plant, tip, R_ref, 0.005)
    state = np.concatenate([NOMINAL_POSTURE, 0.1 * np.ones(7)])

    def pose(system, v_cmd):
        context = system.CreateDefaultContext()
        system.GetInputPort("x_cmd").FixValue(context, np.concatenate([np.zeros(3), v_cmd]))
        system.GetInputPort("state").FixValue(context, state)
        return system.GetOutputPort("X_WE_desired").Eval(context)

    X = pose(command, [0.3, -0.2, 0.1])
    np.testing.assert_allclose(
        X.rotation().matrix()[:, 2], -surface.normal_at(X.translation()), atol=1e-12
    )
    np.testing.assert_array_equal(X.GetAsMatrix4(), pose(command, [0.3, -0.2, 0.1]).GetAsMatrix4())
    # The same position as the fixed-orientation command: only the rotation follows the surface.
    X_fixed = pose(fixed, [0.3, -0.2, 0.1])
    np.testing.assert_array_equal(X.translation(), X_fixed.translation())
    np.testing.assert_array_equal(X_fixed.rotation().matrix(), R_ref.matrix())
    # Smooth in the point: 1 mm along the surface turns the tool by ~1 mm / r, no spin is added.
    X2 = pose(command, [0.3, -0.2 + 0.2, 0.1])  # p_cmd moves 1 mm (h = 5 ms, 0.2 m/s)
    turn = (X2.rotation() @ X.rotation().inverse()).ToAngleAxis().angle()
    n1, n2 = surface.normal_at(X.translation()), surface.normal_at(X2.translation())
    assert turn == pytest.approx(np.arccos(n1 @ n2), rel=0.05)
    assert 0.0 < turn < 1.1e-3 / scenario.surface.radius


@pytest.mark.parametrize("name", CURVED)
def test_station_welds_a_rigid_curved_surface_of_the_scenario_radius(name):
    setup = load_setup(name)
    scenario = setup.scenario
    station = MakeIiwaStation(setup)
    plant = station.plant
    inspector = station.diagram.GetSubsystemByName("scene_graph").model_inspector()
    body = plant.GetBodyByName("surface")
    (geometry,) = plant.GetCollisionGeometriesForBody(body)
    shape = inspector.GetShape(geometry)
    assert isinstance(shape, Sphere if name == "sphere" else Cylinder)
    assert shape.radius() == scenario.surface.radius
    props = inspector.GetProximityProperties(geometry)
    # Rigid hydroelastic, its surface mesh sized by the scenario's resolution hint.
    assert props.HasProperty("hydroelastic", "compliance_type")
    assert not props.HasProperty("hydroelastic", "hydroelastic_modulus")
    hint = props.GetProperty("hydroelastic", "resolution_hint")
    assert hint == scenario.contact.resolution_hint
    frame_id = inspector.GetFrameId(geometry)
    assert len(inspector.GetGeometries(frame_id, Role.kIllustration)) == 1
    X_WS = body.EvalPoseInWorld(plant.CreateDefaultContext())
    np.testing.assert_allclose(X_WS.translation(), scenario.surface.point, atol=1e-12)
    if name == "cylinder":  # a Cylinder's axis is its frame's z
        np.testing.assert_allclose(
            X_WS.rotation().matrix()[:, 2], scenario.surface.axis, atol=1e-12
        )
    # The task is on the surface, the start outside the transition region.
    surface = make_surface(scenario.surface)
    for point in (scenario.contact_point, scenario.leave_point):
        assert surface.distance(point) == pytest.approx(0.0, abs=1e-12)
    assert surface.distance(scenario.initial_position) > scenario.modulation.rho


@pytest.mark.parametrize("name", CURVED)
def test_start_is_the_tool_along_the_local_normal_at_rest(name):
    setup = load_setup(name)
    scenario = setup.scenario
    station = MakeIiwaStation(setup)
    simulator = Simulator(station.diagram)
    context = simulator.get_mutable_context()
    SetArmInitialState(station, context, setup)
    plant = station.plant
    X = plant.GetFrameByName(TIP_FRAME).CalcPoseInWorld(plant.GetMyContextFromRoot(context))
    n = make_surface(scenario.surface).normal_at(scenario.initial_position)
    assert np.arccos(-X.rotation().matrix()[:, 2] @ n) < 1e-3  # the IK's orientation tolerance
    np.testing.assert_allclose(X.translation(), scenario.initial_position, atol=1e-6)
    # Not vacuous: the local normal at the start is far from the vertical.
    assert np.degrees(np.arccos(n[2])) > 25.0


@pytest.mark.parametrize("name", CURVED)
def test_curved_leave_touches_once_slowly_at_xc_and_leaves_at_xl(curved, name):
    result = curved[name]
    m, p = result.metrics, result.scenario.modulation
    assert m.impacts == 1 and m.stable
    assert p.delta - 1e-3 <= m.pre_contact_velocity <= 0.0
    # The entry is fast but below Proposition 1's rho omega = vn_max, so Eq 26 holds.
    assert -p.rho * p.omega < m.pre_transition_velocity < -0.15
    assert m.objective1_condition
    assert m.contact_error <= CURVED_CONTACT_ERROR
    assert m.leave_error <= POSITION_ERROR  # at the physical lift-off
    # The touch is a tap and the slide holds the preload (M = I: hundreds of newtons).
    assert m.peak_normal_force < 1.0
    assert result.logs.phase[-1] == Phase.DEPARTED


@pytest.mark.parametrize("name", CURVED)
def test_tool_follows_the_local_normal_every_tick(curved, name):
    result = curved[name]
    logs = result.logs
    errors = tool_axis_errors(result.setup, logs)
    # DiffIK is aimed at the normal of the commanded point: the tool axis stays close to the local
    # normal, so the tool_tip frame is the tip sphere's point nearest the surface (a regression
    # guard: a limit a little above today's error). Aimed at the measured point's normal, it lags
    # a tick behind (the slide's travel in a tick over the surface's radius).
    assert errors.max() < np.radians(0.05)
    # Not vacuous: the normal under the tool turns far over the top during the slide.
    n = logs.n_W
    touching = np.flatnonzero(logs.phase == Phase.CONTACT)
    swing = np.degrees(np.arccos(np.clip(n[touching[0]] @ n[touching[-1]], -1, 1)))
    assert swing > 40.0


@pytest.mark.parametrize("name", CURVED)
def test_curved_without_modulation_bounces_with_a_large_force(curved, curved_identity, name):
    m, modulated = curved_identity[name].metrics, curved[name].metrics
    # The unmodulated tool hits the flank before x^c, fast, and bounces.
    assert m.impacts >= 2 and not m.stable
    assert m.pre_contact_velocity < -0.05
    assert m.peak_normal_force > 100.0
    assert m.peak_normal_force > 100 * modulated.peak_normal_force


def test_surface_tilt_is_rejected_for_curved_surfaces():
    with pytest.raises(ValueError, match="tilt_deg"):
        load_setup("sphere", overrides=["tilt_deg=10"])


def test_station_command_and_start_use_the_same_turn():
    """The initial IK and the station's per-tick command hold the tool the same way at the start:
    no jump of the tool's spin at the first tick."""
    setup = load_setup("cylinder")
    scenario = setup.scenario
    station = MakeIiwaStation(setup)
    plant = station.plant
    command = station.control_loop.controller.tick
    assert command.surface is not None
    n = make_surface(scenario.surface).normal_at(scenario.initial_position)
    R_start = tool_orientation(plant, IIWA, plant.GetFrameByName(TIP_FRAME), n)
    R_command = command.orientation_at(np.asarray(scenario.initial_position))
    np.testing.assert_allclose(R_command.matrix(), R_start.matrix(), atol=1e-12)

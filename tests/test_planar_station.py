"""The paper's 2-D example (Fig. 2) in closed loop: the law touches once, M = I bounces."""

import numpy as np
import pytest

from drake_contact.metrics import signals
from drake_contact.metrics.records import reproduced
from drake_contact.run import RunScenario, without_modulation
from drake_contact.scenario import load_setup, make_law, make_nominal
from drake_contact.stations.planar import MakePlanarStation

#: Every test here is slow (full runs, builds, browsers): the fast subset is ``-m "not slow"``.
pytestmark = pytest.mark.slow


@pytest.fixture(scope="module")
def setup():
    return load_setup("planar")


@pytest.fixture(scope="module")
def scenario(setup):
    return setup.scenario


@pytest.fixture(scope="module")
def modulated(setup):
    return RunScenario(setup)


@pytest.fixture(scope="module")
def identity(setup):
    return RunScenario(without_modulation(setup))


def test_station_exports_named_ports(setup):
    station = MakePlanarStation(setup)
    diagram = station.diagram
    names = {diagram.get_output_port(i).get_name() for i in range(diagram.num_output_ports())}
    logged = signals.logged()
    assert set(logged.values()) <= names
    # One logger a logged signal, each the station's handle on the Diagram's named system.
    assert set(station.loggers) == set(logged)
    for name, logger in station.loggers.items():
        assert diagram.GetSubsystemByName(f"logger.{name}") is logger


def test_modulated_touches_once_slowly_at_the_contact_point(modulated, scenario):
    m = modulated.metrics
    assert m.impacts == 1 and m.hops == 0
    # Theorem 2: delta <= vn <= 0 at impact, at the plant step before the touch. The servo lags the
    # DS by about one period, which here costs nothing measurable: no margin is allowed.
    assert scenario.modulation.delta <= m.pre_contact_velocity <= 0.0
    # Objective 2 as a regression guard: a limit a little above what `drake-contact run planar`
    # gives today at the plant step (its metrics.json).
    assert m.contact_error <= 1e-3


def test_modulated_keeps_contact_until_it_leaves_at_the_leave_point(modulated):
    m = modulated.metrics
    assert m.stable
    # Objective 3.a at the physical lift-off: the departing tool unloads through the force row.
    assert m.leave_error <= 0.02


@pytest.mark.xfail(
    reason="Fig. 2's nominal target lies below the surface (ERRATA item 5): once the tool has lifted "
    "off at x^l, Fig. 2's nominal DS drives it back into the plane: 4 more impacts, up to 870 N "
    "(measured, `drake-contact run planar`)",
    strict=True,
)
def test_after_the_departure_the_tool_stays_off_the_plane(modulated):
    f = modulated.logs.f_normal_plant
    last_touch = np.flatnonzero(f > 1e-12)[-1]
    lift = modulated.metrics.liftoff_point
    assert lift is not None
    np.testing.assert_allclose(modulated.logs.p_WT_plant[last_touch + 1], lift)


def test_plant_step_force_matches_the_contact_results(modulated, identity, scenario):
    """The force rebuilt from the plant-step generalized contact forces is the contact results'
    force at every controller tick, to round-off."""
    for logs in (modulated.logs, identity.logs):
        tp, t = logs.t_plant, logs.t
        k = np.searchsorted(tp, t - 1e-9)
        np.testing.assert_array_equal(tp[k], t)
        np.testing.assert_allclose(logs.F_T_W_plant[k], logs.F_T_W, rtol=0, atol=1e-9)
        np.testing.assert_array_equal(logs.p_WT_plant[k], logs.p_WT)
        assert len(tp) == round(scenario.duration / scenario.plant.time_step) + 1
        # A hydroelastic force needs overlap: the step's force comes from the state before it.
        f, xn = logs.f_normal_plant, logs.xn_plant
        touching = np.flatnonzero(f[1:] > 1e-12)
        assert touching.size > 100 and (xn[touching] < 0.0).all()
    assert identity.logs.f_normal_plant.max() > 100.0  # not vacuous: a hard impact


def test_identity_bounces_with_a_large_force(modulated, identity):
    m = identity.metrics
    assert m.impacts >= 2 and not m.stable
    # The unmodulated tool arrives at the nominal DS's speed, the modulated within |delta|.
    assert m.peak_normal_force > 50 * modulated.metrics.peak_normal_force
    assert abs(m.pre_contact_velocity) > 20 * abs(modulated.metrics.pre_contact_velocity)


def test_logged_command_obeys_the_law(scenario):
    """Row k of the DS's logs is what tick k computed from the state it measured. With
    ``use_sampled_output_ports: false`` that state is the one logged at t_k (with Drake's default
    the controllers measure x(t_k + time_step), which no tick logger samples)."""
    setup = load_setup("planar", overrides=["plant.use_sampled_output_ports=false", "duration=3.0"])
    scenario = setup.scenario
    logs = RunScenario(setup).logs
    assert (logs.phase > 0).any()  # the transition region is reached: the law is exercised
    law, f = make_law(scenario), make_nominal(scenario)
    F = np.array([f(x, v) for x, v in zip(logs.p_WT, logs.v_WT, strict=True)])
    # The law's contact row tracks contact_force from the force the DS read (its sensor's).
    f_measured = logs.F_T_W_sensed[:, :2] @ law.surface.normal
    phases = logs.phase.astype(int)
    expected = law.evaluate(logs.p_WT, logs.v_WT, F, phases, f_measured=f_measured)
    np.testing.assert_allclose(logs.a_cmd, expected.acceleration, rtol=1e-9, atol=1e-12)
    np.testing.assert_allclose(logs.gamma, expected.gamma, rtol=1e-12, atol=1e-15)
    h = scenario.controller.period
    p, v, a = logs.p_WT, logs.v_WT, logs.a_cmd
    np.testing.assert_allclose(
        logs.x_cmd, np.hstack([p + h * v + 0.5 * h * h * a, v + h * a]), rtol=1e-12, atol=1e-15
    )


def test_servo_tracks_the_commanded_acceleration_in_free_motion(modulated, scenario):
    """The servo realises the DS: in free flight the measured velocity follows the integral of a_cmd."""
    logs, h = modulated.logs, scenario.controller.period
    free = (logs.phase == 0) & (logs.f_normal == 0.0)
    k = np.flatnonzero(free)[-1]  # the last tick before the transition region
    v_integral = h * logs.a_cmd[:k].sum(axis=0)
    # The plant applies each command one plant step (1 ms of the 5 ms period) late and the 100 rad/s
    # servo lags a little more. A regression guard: a limit a little above today's lag behind the
    # integral.
    np.testing.assert_allclose(logs.v_WT[k], v_integral, rtol=0.15)


def test_same_scenario_same_numbers(modulated, setup):
    again = RunScenario(setup)
    for key in reproduced():
        assert getattr(again.metrics, key) == getattr(modulated.metrics, key), key
    np.testing.assert_array_equal(again.logs.p_WT, modulated.logs.p_WT)


@pytest.mark.parametrize("tilt", [20.0, 45.0])
def test_tilted_surface_reaches_its_objectives(tilt):
    setup = load_setup("planar", overrides=[f"tilt_deg={tilt}"])
    scenario = setup.scenario
    n = np.asarray(scenario.surface.normal)
    assert n @ [0.0, 1.0] == pytest.approx(np.cos(np.radians(tilt)))
    m = RunScenario(setup).metrics
    assert m.impacts == 1 and m.hops == 0
    # The tool point is the sphere's point nearest the plane, so the law sees the tilted contact.
    assert scenario.modulation.delta <= m.pre_contact_velocity <= 0.0
    # A regression guard: a limit a little above what `drake-contact run planar --set
    # tilt_deg=20` (and 45) gives today at the plant step.
    assert m.contact_error <= 1e-3
    # Objective 3.a at the physical lift-off, as on the flat plane (after it, the flat plane's
    # known limit: Fig. 2's nominal DS drives the tool back into the plane, ERRATA item 5).
    assert m.stable and m.leave_error <= 0.02


def test_speed_cap_baseline_touches_slower_than_identity_but_misses_the_contact_point(
    modulated, identity, setup, scenario
):
    slow = RunScenario(without_modulation(setup, "slowdown")).metrics
    assert slow.law == "slowdown"
    # Braking the speed alone helps the impact ...
    assert abs(identity.metrics.pre_contact_velocity) > 3 * abs(slow.pre_contact_velocity)
    # ... but without the law's direction control it neither meets delta nor x^c.
    assert abs(slow.pre_contact_velocity) > abs(scenario.modulation.delta)
    assert slow.contact_error > 10 * modulated.metrics.contact_error


def test_curved_surface_touches_once_holds_and_leaves_at_xl_and_identity_bounces():
    setup = load_setup("planar_circle")
    scenario = setup.scenario
    result = RunScenario(setup)
    m = result.metrics
    assert m.impacts == 1 and m.hops == 0 and m.stable
    assert scenario.modulation.delta <= m.pre_contact_velocity <= 0.0
    # x^c and x^l on the circle (the task's 5 mm; Table I reports errors of a few mm).
    assert m.contact_error <= 5e-3 and m.leave_error <= 5e-3
    # Held: the force within 20 % of the preload at every plant step from the contact loaded to
    # the departure, and its peak within the design's bound (issue 26's bars).
    F = scenario.modulation.contact_force
    assert 0.8 * F <= m.held_force_min <= m.held_force_max <= 1.2 * F
    assert m.peak_normal_force <= scenario.force_design.peak_ratio * F
    identity = RunScenario(without_modulation(setup)).metrics
    # M = I hits far harder and loses the contact: it rebounds off the circle.
    assert not identity.stable and identity.peak_normal_force > 10 * m.peak_normal_force

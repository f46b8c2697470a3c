"""Section IV on the iiwa 14: the law touches the table once and leaves or stops; M = I bounces.

The full runs simulate leave, stop and leave with M = I to their task's end (marked ``slow``).
"""

import numpy as np
import pytest

import drake_contact.run.simulate as run_module
from drake_contact.law import Phase
from drake_contact.metrics import signals
from drake_contact.metrics.analysis import contact_intervals
from drake_contact.run import RunScenario, without_modulation
from drake_contact.scenario import load_setup
from drake_contact.stations.iiwa import MakeIiwaStation

#: Every test here is slow (full runs, builds, browsers): the fast subset is ``-m "not slow"``.
pytestmark = pytest.mark.slow

LOGGED = signals.logged()

#: m/s: |vn| at the first touch may exceed |delta| = 0.01 m/s by 1 mm/s, the 10 % the servo's lag
#: may cost.
PRE_CONTACT_SPEED = 0.011
#: m: Objectives 2 and 3 (Table I reports errors of a few mm on the real robot; the departure
#: latches on the first tick past x^l, so the leave error includes up to a tick of sliding).
POSITION_ERROR = 0.005

SMOKE_YAML = """
name: smoke
station: iiwa
modulation: {rho: 0.2, sigma: 0.01, omega: 1.4, v: 0.01, delta: -0.01}
surface: {normal: [0.0, 0.0, 1.0], point: [0.8, 0.0, 0.35]}
nominal:
  D: [[8.0, 0.0, 0.0], [0.0, 8.0, 0.0], [0.0, 0.0, 8.0]]
  K: [[2.0, 0.0, 0.0], [0.0, 2.0, 0.0], [-6.0, 0.0, 2.0]]
  target: [0.5, 0.1, 0.45]
initial_position: [0.4, 0.1, 0.6]
contact_point: [0.5, 0.1, 0.35]
duration: 0.5
plant:
  time_step: 0.001
  discrete_contact_approximation: lagged
  contact_model: hydroelastic_with_fallback
gravity: [0.0, 0.0, -9.81]
contact: {preset: elastic}
controller: {period: 0.005, servo_bandwidth: 100.0}
"""


@pytest.fixture(scope="module")
def smoke(tmp_path_factory):
    path = tmp_path_factory.mktemp("iiwa") / "smoke.yaml"
    path.write_text(SMOKE_YAML)
    setup = load_setup(scenario_file=path)
    return setup, RunScenario(setup)


@pytest.fixture(scope="module")
def leave():
    return RunScenario(load_setup("leave"))


@pytest.fixture(scope="module")
def stop():
    return RunScenario(load_setup("stop"))


@pytest.fixture(scope="module")
def leave_identity():
    # The unmodulated impact rebounds the tool and the underdamped nominal DS brings it down again
    # within the 6.5 s run.
    return RunScenario(without_modulation(load_setup("leave", overrides=["duration=6.5"])))


def test_station_builds_with_named_ports_and_loggers(smoke):
    setup, _ = smoke
    station = MakeIiwaStation(setup)
    diagram = station.diagram
    names = {diagram.get_output_port(i).get_name() for i in range(diagram.num_output_ports())}
    assert set(LOGGED.values()) | {"plant.contact_results", "diff_ik.joint_positions"} <= names
    assert set(station.loggers) == set(LOGGED)
    for name, logger in station.loggers.items():
        assert diagram.GetSubsystemByName(f"logger.{name}") is logger


def test_logs_have_one_row_per_controller_tick(smoke):
    scenario, logs = smoke[0].scenario, smoke[1].logs
    h = scenario.controller.period
    # t = 0, h, ..., duration - h: the tick at t = duration computes nothing that acts in the run.
    ticks = round(scenario.duration / h)
    assert len(logs.t) == ticks
    np.testing.assert_allclose(np.diff(logs.t), h, rtol=1e-9)
    for name in LOGGED:
        assert getattr(logs, name).shape[0] == ticks
    assert logs.state.shape[1] == 14  # [q, v] of the 7 joints: everything else is welded


def test_initial_state_is_the_requested_tool_pose_at_rest(smoke):
    scenario, result = smoke[0].scenario, smoke[1]
    logs = result.logs
    # The initial-state IK is solved to SNOPT's tolerance; 1 um is far below anything the law
    # resolves.
    np.testing.assert_allclose(logs.p_WT[0], scenario.initial_position, atol=1e-6)
    np.testing.assert_array_equal(logs.v_WT[0], np.zeros(3))


def test_tool_velocity_follows_the_integral_of_the_commanded_acceleration(smoke):
    """In free motion the arm realises the DS: v(t_k+1) = v + h a of tick k, the velocity one period
    ahead, not the period's mean (which would realise only half of each tick's acceleration)."""
    scenario, result = smoke[0].scenario, smoke[1]
    logs, h = result.logs, scenario.controller.period
    assert (logs.f_normal == 0.0).all()  # 0.5 s of free motion
    v, x_cmd, a = logs.v_WT, logs.x_cmd, logs.a_cmd
    # Per tick: the first command (from rest) reaches the plant one 1 ms plant step late; after
    # that the servo lands on v + h a closely. 2 mm/s is about half of the largest h a here: a
    # servo realising only part of each tick's acceleration would fail it.
    np.testing.assert_allclose(v[1:], x_cmd[:-1, 3:], atol=2e-3)
    # The velocity is the integral of the commands. Realising only v + h a / 2 would leave it at
    # half the integral, far beyond the tolerance.
    v_integral = h * np.cumsum(a[:-1], axis=0)
    np.testing.assert_allclose(v[1:], v_integral, atol=5e-3)
    assert np.linalg.norm(v, axis=1).max() > 0.08  # the checks above are not vacuous


def test_leave_touches_once_slowly_at_xc(leave):
    m = leave.metrics
    assert m.impacts == 1 and m.hops == 0
    assert -PRE_CONTACT_SPEED <= m.pre_contact_velocity <= 0.0
    # The nominal DS enters the transition region fast but below Proposition 1's vn_max = 0.214
    # m/s (rho omega), so Eq 26 holds (Table I: 0.24 +- 0.04).
    assert -0.2144 < m.pre_transition_velocity < -0.15
    assert m.objective1_condition
    assert m.contact_error <= POSITION_ERROR


def test_leave_keeps_contact_and_lifts_off_at_xl(leave):
    """The held contact (leave's defaults: approach_depth, contact_force, departure_lead): one
    contact interval from the touch to a physical lift-off at x^l (a little off it along the
    line: the arm gives way under the preload), carrying the preload all along."""
    m = leave.metrics
    assert m.stable and m.slide_contact_fraction == 1.0
    assert m.leave_error <= POSITION_ERROR
    F_d = leave.scenario.modulation.contact_force
    # The force row's droop: F_d m* g / (1 + m* g) < F_d (the mean includes the unloading after
    # the switch).
    assert 0.8 * F_d <= m.slide_force_mean < F_d
    # Touch speed in [0.5 |delta|, |delta|] (ideally |delta| D / (D + v/omega)).
    delta = leave.scenario.modulation.delta
    assert -abs(delta) * (1 + 0.1) <= m.pre_contact_velocity <= 0.5 * delta


def test_plant_step_force_matches_the_contact_results(leave, leave_identity):
    """The force rebuilt from the 7 joints' generalized contact forces (tau_c = J^T W, least
    squares over the 6 wrench components) is the contact results' force at every controller tick,
    to round-off relative to the largest force of the run."""
    for logs in (leave.logs, leave_identity.logs):
        tp, t = logs.t_plant, logs.t
        k = np.searchsorted(tp, t - 1e-9)
        np.testing.assert_array_equal(tp[k], t)
        scale = np.abs(logs.F_T_W).max()
        np.testing.assert_allclose(
            logs.F_T_W_plant[k], logs.F_T_W, rtol=0, atol=1e-12 * max(scale, 1.0)
        )
        # A hydroelastic force needs overlap: the step's force comes from the state before it.
        f, xn = logs.f_normal_plant, logs.xn_plant
        touching = np.flatnonzero(f[1:] > 1e-12)
        assert touching.size > 50 and (xn[touching] < 0.0).all()
    assert leave_identity.logs.f_normal_plant.max() > 100.0  # not vacuous


def test_after_leaving_the_nominal_ds_lifts_the_tool_away(leave):
    logs = leave.logs
    t, xn, phase = logs.t, logs.xn, logs.phase.astype(int)
    departed = np.flatnonzero(phase == Phase.DEPARTED)[0]
    # The coupling pulls up at x^l; the run ends once the nominal DS's free path from the tool's
    # state stays clear of the table (``run.ending``), higher than where it left.
    assert leave.metrics.end_reason == "departed_clear"
    assert xn[-1] > xn[departed]
    # No new contact after the departure: the last contact interval is the slide itself.
    intervals = contact_intervals(logs.f_normal_plant, 1e-12)
    assert all(logs.t_plant[start] < t[departed] for start, _ in intervals)


def test_stop_touches_once_slowly_at_xc_and_stops_at_xs(stop):
    m = stop.metrics
    assert m.impacts >= 1
    assert -PRE_CONTACT_SPEED <= m.pre_contact_velocity <= 0.0
    assert m.contact_error <= POSITION_ERROR
    assert m.stop_error <= POSITION_ERROR


def test_stop_latches_stopped_at_xs_and_holds_the_preload(stop):
    # The law latched STOPPED: within stop_tolerance (2 mm) of x^s, slower than 5 mm/s. The held
    # force enters the feed-forward, so the arm does not give way under it.
    m, p = stop.metrics, stop.scenario.modulation
    assert stop.logs.phase[-1] == Phase.STOPPED and m.stopped
    assert m.stop_error <= p.stop_tolerance
    # From the latch to the end of the run the force row holds contact_force at every plant step.
    assert 0.8 * p.contact_force <= m.stop_force_min <= m.stop_force_max <= 1.2 * p.contact_force


def test_stop_keeps_one_contact_to_the_end(stop):
    m = stop.metrics
    assert m.impacts == 1 and m.stable


def test_without_modulation_the_tool_bounces_with_a_large_force(leave, leave_identity):
    m, modulated = leave_identity.metrics, leave.metrics
    # Contact is lost after the first touch (the tool rebounds off the table).
    assert m.impacts >= 1 and not m.stable and m.liftoff_point is not None
    # The unmodulated tool hits at the nominal DS's speed, the modulated near delta.
    assert m.pre_contact_velocity < -0.1
    assert m.peak_normal_force > 100.0
    assert m.peak_normal_force > 100 * modulated.peak_normal_force


def test_unreachable_start_is_rejected_before_any_simulation(monkeypatch):
    setup = load_setup("leave", overrides=["initial_position=[1.5, 0.0, 0.6]"])
    simulated = []

    class Simulator(run_module.Simulator):
        def Initialize(self, *args):
            simulated.append("Initialize")
            return super().Initialize(*args)

        def AdvanceTo(self, *args):
            simulated.append("AdvanceTo")
            return super().AdvanceTo(*args)

    monkeypatch.setattr(run_module, "Simulator", Simulator)
    with pytest.raises(ValueError, match=r"^initial_position = \[1\.5, 0\.0?, 0\.6\]") as error:
        RunScenario(setup)
    assert "a point the arm reaches with the tool normal to the surface" in str(error.value)
    assert simulated == []  # rejected while setting the initial state, before Initialize

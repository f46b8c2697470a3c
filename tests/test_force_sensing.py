"""The measured contact force: a ForceSensor's sampling, delay and noise, and its wiring to the DS."""

import numpy as np
import pytest
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import LogVectorOutput, TrajectorySource
from pydrake.trajectories import PiecewisePolynomial

from drake_contact.run import RunScenario, without_modulation
from drake_contact.scenario import load_setup, validate_scenario
from drake_contact.systems import ForceSensor

H = 0.005  # s, the sensor's period


def sensed_ramp(delay=0.0, noise=0.0, seed=0, duration=1.0):
    """The sensor reading F(t) = [1 + t, 2 + 2t, -1 - t] N, logged at its own ticks: (times, readings)."""
    builder = DiagramBuilder()
    ramp = PiecewisePolynomial.FirstOrderHold([0.0, 10.0], np.array([[1, 11], [2, 22], [-1, -11]]))
    source = builder.AddSystem(TrajectorySource(ramp))
    sensor = builder.AddSystem(ForceSensor(period=H, delay=delay, noise=noise, seed=seed))
    builder.Connect(source.get_output_port(), sensor.get_input_port())
    logger = LogVectorOutput(sensor.get_output_port(), builder, publish_period=H)
    diagram = builder.Build()
    simulator = Simulator(diagram)
    simulator.AdvanceTo(duration)
    log = logger.FindLog(simulator.get_context())
    return log.sample_times(), log.data().T


@pytest.mark.parametrize("ticks", [0, 1, 3])
def test_force_sensor_reports_the_sample_of_delay_ago(ticks):
    t, F = sensed_ramp(delay=ticks * H)
    # A consumer updating at tick k reads the sample of tick k - ticks (the first sample until it
    # exists). Drake publishes a tick's log before that tick's updates: the log at tick k shows
    # what the consumers read at tick k - 1.
    k = np.arange(len(t))
    t_sample = np.maximum(k - 1 - ticks, 0) * H
    np.testing.assert_allclose(F, np.outer(1.0 + t_sample, [1.0, 2.0, -1.0]), atol=1e-12)


def test_force_sensor_noise_has_its_standard_deviation_and_is_seeded():
    t, F = sensed_ramp(noise=0.5, seed=3, duration=5.0)
    t_sample = np.maximum(t - H, 0.0)  # the log's one-tick lag (above)
    error = F - np.outer(1.0 + t_sample, [1.0, 2.0, -1.0])
    # 1001 x 3 Gaussian samples: the sample std is within 5 % of 0.5 N with probability > 0.999.
    assert abs(error.std() - 0.5) < 0.025
    assert abs(error.mean()) < 0.05
    # Independent samples: the lag-one correlation of white noise is ~1/sqrt(N) = 0.02.
    e = error[:, 0]
    assert abs(np.corrcoef(e[1:], e[:-1])[0, 1]) < 0.15
    np.testing.assert_array_equal(F, sensed_ramp(noise=0.5, seed=3, duration=5.0)[1])
    assert not np.array_equal(F, sensed_ramp(noise=0.5, seed=4, duration=5.0)[1])


@pytest.mark.parametrize(
    "override, message",
    [
        ("sensing.force_noise=-0.1", "sensing.force_noise = -0.1 is invalid"),
        ("sensing.force_delay=-0.005", "sensing.force_delay = -0.005 is invalid"),
        ("sensing.force_delay=0.003", "sensing.force_delay = 0.003 is invalid"),
    ],
)
def test_bad_force_sensing_is_rejected(override, message):
    with pytest.raises(ValueError, match=message):
        validate_scenario(load_setup("planar", overrides=[override]).scenario)


@pytest.fixture(scope="module")
def pressed():
    """The planar tool under M = I, started 1 cm above the surface: it hits it and is pushed into
    it by the nominal DS (whose target is below the surface), so the force is large and varies."""
    overrides = ["initial_position=[-0.3, 0.01]", "duration=0.5", "sensing.force_delay=0.01"]
    return RunScenario(without_modulation(load_setup("planar", overrides=overrides)))


def test_the_ds_reads_the_true_contact_force_through_the_sensor(pressed):
    logs = pressed.logs
    assert logs.f_normal.max() > 1.0  # the tool is pressed on the surface
    # Row k of the logs is tick k: the true force the tick saw, and the sensor's reading the DS
    # used at that tick (a latched signal, realigned by collect_logs): two ticks (0.01 s) old.
    lag = 2
    np.testing.assert_allclose(logs.F_T_W_sensed[lag:], logs.F_T_W[:-lag], atol=1e-9)


@pytest.mark.parametrize("name", ["planar", "leave"])
def test_the_ds_law_sees_the_sensed_normal_force(name):
    """Both stations: the DS's f_measured is the sensor's reading projected on the law's normal."""
    from drake_contact.stations.station import MakeStation, SetInitialState

    # 2 N of noise to see it in free flight: too much for a force latch (validated), so the
    # position latch, and more than a 0.5 N row can be designed for: gains by hand.
    overrides = [
        "duration=0.05",
        "sensing.force_noise=2.0",
        "modulation.contact_detection=position",
        "force_design=null",
        "modulation.force_gain=0.4",
        "modulation.force_damping=200",
    ]
    setup = load_setup(name, overrides=overrides)
    station = MakeStation(setup)
    diagram = station.diagram
    simulator = Simulator(diagram)
    context = simulator.get_mutable_context()
    SetInitialState(station, context, setup)
    simulator.AdvanceTo(setup.scenario.duration)
    # An arm's tick is its DS; both stations' wrist sensor is ``force_sensor``.
    ds = diagram.GetSubsystemByName("tick" if diagram.HasSubsystemNamed("tick") else "ds")
    sensor = diagram.GetSubsystemByName("force_sensor")
    F = sensor.GetOutputPort("F_W_sensed").Eval(sensor.GetMyContextFromRoot(context))
    assert np.linalg.norm(F) > 0.5  # free flight: only the noise (std 2 N per axis)
    n = np.zeros(3)
    n[: ds.law.dim] = ds.law.surface.normal
    f = ds.measured_normal_force(ds.GetMyContextFromRoot(context))
    assert f == pytest.approx(F @ n, abs=1e-12)


def test_logged_command_is_the_law_of_the_sensed_force():
    """With a preload the commanded acceleration is the law's of the force the DS read (the
    logged reading, noisy and delayed), tick by tick: the force reaches the law. (Without sampled
    output ports the state a tick measures is the one logged at its instant; see
    test_planar_station.test_logged_command_obeys_the_law.)"""
    from drake_contact.law.force_filter import ForceReading
    from drake_contact.scenario import make_law, make_nominal

    overrides = [
        "plant.use_sampled_output_ports=false",
        "initial_position=[-0.3, 0.004]",
        "duration=0.4",
        "modulation.contact_force=2.0",
        "sensing.force_noise=0.05",
        "sensing.force_delay=0.005",
    ]
    result = RunScenario(load_setup("planar", overrides=overrides))
    logs, scenario = result.logs, result.scenario
    law, nominal = make_law(scenario), make_nominal(scenario)
    p = law.params
    assert (logs.phase == 2).sum() > 10  # in contact for a while
    readings = logs.F_T_W_sensed[:, :2] @ law.surface.normal
    # What the law read: ForceReading's filtered force, its rate and the row's own terms, from
    # the readings tick by tick, in the phases the ticks chose (the very numpy the DS runs).
    reading = ForceReading(p, scenario.controller.period)
    state, f_measured, f_rate, bias, pressed = (0.0,) * 5, [], [], [], []
    for r, phase, vn in zip(readings, logs.phase.astype(int), logs.vn, strict=True):
        pressed.append(reading.pressed(state))
        f, df = reading.step(state, r)
        f_measured.append(f), f_rate.append(df), bias.append(reading.bias(state, f))
        state = (f, df, *reading.advance((f, df, *state[2:]), phase, vn))
    F = np.array([nominal(x, v) for x, v in zip(logs.p_WT, logs.v_WT, strict=True)])
    expected = law.evaluate(
        logs.p_WT, logs.v_WT, F, logs.phase.astype(int), f_measured=np.array(f_measured),
        f_rate=np.array(f_rate), force_bias=np.array(bias), pressed=np.array(pressed),
    )  # fmt: skip
    np.testing.assert_allclose(logs.a_cmd, expected.acceleration, rtol=1e-9, atol=1e-12)
    # And not the law of the true force: the noise reaches the command.
    f_true = logs.F_T_W[:, :2] @ law.surface.normal
    other = law.evaluate(
        logs.p_WT, logs.v_WT, F, logs.phase.astype(int), f_measured=f_true,
        f_rate=np.array(f_rate), force_bias=np.array(bias), pressed=np.array(pressed),
    )  # fmt: skip
    assert np.abs(other.acceleration - logs.a_cmd).max() > 1e-4


@pytest.mark.parametrize(
    "sensing",
    [
        ["sensing.force_delay=0"],
        ["sensing.force_delay=0.01", "sensing.force_noise=0.1", "modulation.contact_force=2"],
    ],
)
def test_the_logged_true_force_is_the_contact_force_of_each_tick(sensing):
    """``F_T_W`` is the force sensor's latched true sample (no Python runs to log it; the sensor
    sums the tool's contact force itself): realigned by collect_logs, row k is the net contact
    force on the tool at tick k, as a ``ToolContactForce`` of the plant's contact results gives it
    at that instant. An exact sensor (no delay, no noise) reads that force itself."""
    from pydrake.systems.analysis import Simulator

    from drake_contact.stations.station import MakeStation, SetInitialState
    from drake_contact.systems import ToolContactForce

    overrides = ["initial_position=[-0.3, 0.01]", "duration=0.3", *sensing]
    setup = without_modulation(load_setup("planar", overrides=overrides))
    scenario = setup.scenario
    logs = RunScenario(setup).logs
    station = MakeStation(setup)
    plant = station.plant
    live = ToolContactForce(plant, station.tool_body)
    live_context = live.CreateDefaultContext()
    simulator = Simulator(station.diagram)
    context = simulator.get_mutable_context()
    SetInitialState(station, context, setup)
    simulator.Initialize()
    F = []
    for k in range(len(logs.t)):
        simulator.AdvanceTo(k * scenario.controller.period)  # where tick k's loggers sample
        results = plant.get_contact_results_output_port().Eval(plant.GetMyContextFromRoot(context))
        live.get_input_port().FixValue(live_context, results)
        F.append(live.get_output_port().Eval(live_context).copy())
    F = np.array(F)
    assert np.abs(F).max() > 1.0  # the tool hits the surface and is pressed into it
    np.testing.assert_array_equal(logs.F_T_W, F)
    if sensing == ["sensing.force_delay=0"]:
        np.testing.assert_array_equal(logs.F_T_W_sensed, F)

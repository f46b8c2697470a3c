"""The station's building blocks: one law evaluation a tick, and the C++ servo commands' formulas."""

import numpy as np
import pytest
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder, LeafSystem
from pydrake.systems.primitives import ConstantVectorSource, LogVectorOutput, ZeroOrderHold

from drake_contact.law import ContactTransitionLaw, ModulationParams, PlaneSurface, Task
from drake_contact.systems import JointServoCommand, ModulatedDS, VelocityServoCommand
from drake_contact.systems.joint_servo_command import SetJointServoSample, servo_target_fraction

H = 0.005


class CountingNominal:
    """``f = -2 (x - x_t) - 3 xdot``, counting its calls: the DS calls it once per evaluation."""

    def __init__(self, target):
        self.target = np.asarray(target, float)
        self.calls = 0

    def __call__(self, x, xdot):
        self.calls += 1
        return -2.0 * (np.asarray(x) - self.target) - 3.0 * np.asarray(xdot)


class Mover(LeafSystem):
    """A stand-in for a discrete plant with sampled output ports: ``p`` advances at ``v`` in an
    unrestricted update every ``H / 5``, which the simulator runs before the discrete updates of
    the same instant (the DS then measures a state no tick logger sampled)."""

    def __init__(self, p0, v):
        super().__init__()
        self._v = np.asarray(v, float)
        self._p = self.DeclareDiscreteState(np.asarray(p0, float))
        self.DeclarePeriodicUnrestrictedUpdateEvent(H / 5, 0.0, self.Step)
        self.DeclareStateOutputPort("p", self._p)

    def Step(self, context, state):
        p = state.get_mutable_discrete_state(self._p)
        p.SetFromVector(p.get_value() + self._v * H / 5)


def _ds_diagram(nominal, p, v, moving=False):
    law = ContactTransitionLaw(
        PlaneSurface(np.array([0.0, 0.0, 1.0]), np.zeros(3)),
        ModulationParams(rho=0.2),
        Task(contact_point=np.zeros(3)),
    )
    builder = DiagramBuilder()
    ds = builder.AddNamedSystem("ds", ModulatedDS(law, nominal, period=H))
    p_source = builder.AddSystem(Mover(p, v) if moving else ConstantVectorSource(np.asarray(p)))
    v_source = builder.AddSystem(ConstantVectorSource(np.asarray(v, float)))
    builder.Connect(p_source.get_output_port(), ds.GetInputPort("p_WT"))
    builder.Connect(v_source.get_output_port(), ds.GetInputPort("v_WT"))
    # A consumer ticking at the DS's instants (as DiffIK does) and loggers of the latched state.
    hold = builder.AddNamedSystem("hold", ZeroOrderHold(H, 6))
    builder.Connect(ds.GetOutputPort("x_cmd"), hold.get_input_port())
    for name in ("last_a_cmd", "last_x_cmd", "phase", "gamma"):
        LogVectorOutput(ds.GetOutputPort(name), builder, publish_period=H).set_name(
            f"logger.{name}"
        )
    LogVectorOutput(hold.get_output_port(), builder, publish_period=H).set_name("logger.hold")
    return builder.Build(), law


def test_the_law_is_evaluated_once_per_tick_whatever_reads_it():
    # Above the transition region (gamma > rho): the phase stays FREE, so nothing but the tick
    # itself could call for a new evaluation.
    nominal = CountingNominal([0.0, 0.0, 0.5])
    diagram, _ = _ds_diagram(nominal, [0.1, 0.0, 0.6], [0.0, 0.0, -0.1], moving=True)
    simulator = Simulator(diagram)
    simulator.Initialize()
    after_init = nominal.calls
    ticks = 20
    simulator.AdvanceTo(ticks * H - 1e-9)  # ticks at 0, h, ..., (ticks - 1) h
    # One evaluation for the initialization event, one per periodic tick: the hold reading
    # x_cmd at the tick and the four loggers reading between the "plant" steps add none (loggers
    # of the live outputs would evaluate the law again at every tick, at the state before the
    # step).
    assert after_init == 1
    assert nominal.calls == 1 + ticks


def test_latched_outputs_are_the_tick_evaluation_the_consumers_used():
    nominal = CountingNominal([0.0, 0.0, 0.0])
    p, v = np.array([0.05, -0.02, 0.03]), np.array([0.1, 0.0, -0.2])  # inside the region
    diagram, law = _ds_diagram(nominal, p, v)
    simulator = Simulator(diagram)
    simulator.Initialize()
    simulator.AdvanceTo(3 * H)
    context = simulator.get_context()
    # What the law gives for this constant state, stepped from FREE once per tick: the phase
    # machine is idempotent for a constant state after its first step.
    phase = law.next_phase(0, p, v)
    out = law.evaluate(p, v, nominal(p, v), phase)
    ds = diagram.GetSubsystemByName("ds")
    ds_context = ds.GetMyContextFromRoot(context)
    np.testing.assert_allclose(
        ds.GetOutputPort("last_a_cmd").Eval(ds_context), out.acceleration, rtol=1e-12, atol=1e-15
    )
    x_cmd = np.concatenate([p + H * v + 0.5 * H * H * out.acceleration, v + H * out.acceleration])
    np.testing.assert_allclose(
        ds.GetOutputPort("last_x_cmd").Eval(ds_context), x_cmd, rtol=1e-12, atol=1e-15
    )
    # The zero-order hold latched the live x_cmd at the same tick: the same numbers.
    hold = diagram.GetSubsystemByName("hold")
    np.testing.assert_array_equal(
        hold.get_output_port().Eval(hold.GetMyContextFromRoot(context)),
        ds.GetOutputPort("last_x_cmd").Eval(ds_context),
    )
    assert ds.GetOutputPort("phase").Eval(ds_context)[0] == float(phase)
    assert ds.GetOutputPort("gamma").Eval(ds_context)[0] == pytest.approx(out.gamma, abs=1e-15)


def test_joint_servo_command_is_its_closed_form():
    rng = np.random.default_rng(3)
    n, w, step = 7, 200.0, 0.001
    servo = JointServoCommand(n, H, w, step)
    beta = servo_target_fraction(w, H, step)
    context = servo.CreateDefaultContext()
    q_k, v_k, q_cmd = rng.normal(size=n), rng.normal(size=n), rng.normal(size=n)
    SetJointServoSample(servo, context, np.concatenate([q_k, v_k]))
    servo.GetInputPort("q_cmd").FixValue(context, q_cmd)
    servo.GetInputPort("state").FixValue(context, rng.normal(size=2 * n))  # not read between ticks
    v_ik = (q_cmd - q_k) / H
    np.testing.assert_allclose(
        servo.GetOutputPort("desired_state").Eval(context),
        np.concatenate([q_cmd, v_k + beta * (v_ik - v_k)]),
        rtol=1e-12,
        atol=1e-9,
    )
    np.testing.assert_allclose(
        servo.GetOutputPort("desired_acceleration").Eval(context),
        (v_ik - v_k) / H,
        rtol=1e-12,
        atol=1e-7,
    )


def test_joint_servo_command_samples_the_state_at_the_tick():
    n = 3
    builder = DiagramBuilder()
    servo = builder.AddSystem(JointServoCommand(n, H, 200.0, 0.001))
    state = builder.AddSystem(ConstantVectorSource(np.arange(2.0 * n)))
    q_cmd = builder.AddSystem(ConstantVectorSource(np.ones(n)))
    builder.Connect(state.get_output_port(), servo.GetInputPort("state"))
    builder.Connect(q_cmd.get_output_port(), servo.GetInputPort("q_cmd"))
    diagram = builder.Build()
    simulator = Simulator(diagram)
    simulator.AdvanceTo(0.5 * H)  # the update at t = 0 has latched the state
    sample = servo.GetSubsystemByName("sample")
    held = sample.get_output_port().Eval(sample.GetMyContextFromRoot(simulator.get_context()))
    np.testing.assert_array_equal(held, np.arange(2.0 * n))


def test_velocity_servo_command_is_its_closed_form():
    rng = np.random.default_rng(4)
    n = 2
    offset = rng.normal(size=n)
    servo = VelocityServoCommand(n, H, offset)
    context = servo.CreateDefaultContext()
    x_cmd, x = rng.normal(size=2 * n), rng.normal(size=n)
    servo.GetInputPort("x_cmd").FixValue(context, x_cmd)
    servo.GetInputPort("x").FixValue(context, x)
    np.testing.assert_allclose(
        servo.GetOutputPort("desired_state").Eval(context),
        np.concatenate([x_cmd[:n] + offset, (x_cmd[:n] - x) / H]),
        rtol=1e-12,
        atol=1e-12,
    )


def test_a_shared_state_context_gives_each_system_the_state_it_reads():
    """``FrameKinematics`` and ``ToolPoseCommand`` sharing one ``StateContext`` output, for any
    order of evaluation over different states, exactly what each computes in a context of its
    own: the shared context skips a write only when the state is the one it holds."""
    from drake_contact.scenario import load_setup
    from drake_contact.stations.arm import TIP_FRAME
    from drake_contact.stations.iiwa import MakeIiwaControlPlant
    from drake_contact.systems.frame_state import FrameKinematics
    from drake_contact.systems.state_context import StateContext
    from drake_contact.systems.tool_pose_command import ToolPoseCommand

    plant = MakeIiwaControlPlant(gravity=load_setup("leave").scenario.gravity)
    tip = plant.GetFrameByName(TIP_FRAME)
    R = tip.CalcPoseInWorld(plant.CreateDefaultContext()).rotation()
    shared = StateContext(plant)
    systems = {
        "shared": (FrameKinematics(plant, tip, state_context=shared),
                   ToolPoseCommand(plant, tip, R, 0.005, state_context=shared)),
        "own": (FrameKinematics(plant, tip), ToolPoseCommand(plant, tip, R, 0.005)),
    }  # fmt: skip
    contexts = {k: [s.CreateDefaultContext() for s in v] for k, v in systems.items()}
    rng = np.random.default_rng(1)
    states = rng.uniform(-1.0, 1.0, (4, plant.num_multibody_states()))
    x_cmd = rng.uniform(-0.3, 0.3, 6)
    # Kinematics at x0, the pose at x1, then both at x1, the pose at x0, ...: each order.
    for i, j in [(0, 1), (1, 1), (1, 0), (2, 3), (3, 3)]:
        out = {}
        for key, (kinematics, pose) in systems.items():
            ck, cp = contexts[key]
            kinematics.get_input_port().FixValue(ck, states[i])
            pose.GetInputPort("state").FixValue(cp, states[j])
            pose.GetInputPort("x_cmd").FixValue(cp, x_cmd)
            x_WF = kinematics.get_output_port().Eval(ck).copy()
            X = pose.GetOutputPort("X_WE_desired").Eval(cp)
            # The pose command measures its frame too: a FrameKinematics of it.
            x_WE = pose.GetOutputPort("x_WF").Eval(cp).copy()
            out[key] = (x_WF, X.GetAsMatrix4(), x_WE, kinematics.kinematics(states[j]))
        np.testing.assert_array_equal(out["shared"][0], out["own"][0])
        np.testing.assert_array_equal(out["shared"][1], out["own"][1])
        np.testing.assert_array_equal(out["shared"][2], out["own"][3])
        np.testing.assert_array_equal(out["own"][2], out["own"][3])


def test_the_iiwa_loop_runs_one_python_system_a_side():
    """Structure of the closed loop, not its speed: every Python system in the Diagram costs a
    pybind11 call at every plant step (the Simulator's witness-function query), so the iiwa
    station has one on each side of the controller's measured inputs: the controller's
    ``ArmTick`` (``tick``: the tool's measurement, the law and the pose command) and the
    simulated wrist sensor (``force_sensor``: the tool's net contact force, which no C++ system
    sums); the rest is C++."""
    from pydrake.systems.framework import Diagram

    from drake_contact.scenario import load_setup
    from drake_contact.stations.station import MakeStation

    def python_systems(diagram, prefix=""):
        for system in diagram.GetSystems():
            name = prefix + system.get_name()
            if isinstance(system, Diagram):
                yield from python_systems(system, name + "/")
            elif type(system).__module__.startswith("drake_contact"):
                yield name

    diagram = MakeStation(load_setup("leave")).diagram
    assert sorted(python_systems(diagram)) == ["force_sensor", "tick"]


def test_the_stacked_least_squares_wrench_is_lstsq_of_each_step():
    from drake_contact.run.logs import _least_squares_wrenches

    rng = np.random.default_rng(2)
    J = rng.normal(size=(50, 6, 7))
    J[7, :, 3] = J[7, :, 2]  # a singular posture: rank 5, lstsq's minimum-norm solution
    J[7, 4] = J[7, 5]
    tau = rng.normal(size=(50, 7))
    W = _least_squares_wrenches(J, tau)
    expected = np.array(
        [np.linalg.lstsq(j.T, t, rcond=None)[0] for j, t in zip(J, tau, strict=True)]
    )
    np.testing.assert_allclose(W, expected, rtol=0, atol=1e-12)
    # The planar tool: 2 joints, 6 wrench components, the minimum-norm solution of each step.
    W2 = _least_squares_wrenches(J[:, :, :2], tau[:, :2])
    expected2 = np.array(
        [np.linalg.lstsq(j[:, :2].T, t[:2], rcond=None)[0] for j, t in zip(J, tau, strict=True)]
    )
    np.testing.assert_allclose(W2, expected2, rtol=0, atol=1e-12)


def test_the_arm_tick_is_the_ds_and_the_pose_command_it_merges():
    """``ArmTick`` outputs, bit for bit, what ``ModulatedDS`` closed on a ``ToolPoseCommand``'s
    measurement gives, and what the pose command makes of it: the desired pose, the latched
    DS state, and the contact torques of the force the law holds."""
    from pydrake.math import RigidTransform

    from drake_contact.controllers import ArmTick
    from drake_contact.scenario import load_setup
    from drake_contact.stations.arm import TIP_FRAME
    from drake_contact.stations.iiwa import IIWA, MakeIiwaControlPlant
    from drake_contact.systems.tool_pose_command import ToolPoseCommand

    setup = load_setup("leave")
    law, nominal = setup.law, setup.nominal
    plant = MakeIiwaControlPlant(gravity=setup.scenario.gravity)
    tip = plant.GetFrameByName(TIP_FRAME)
    arm = plant.GetModelInstanceByName(IIWA.instance)
    R = tip.CalcPoseInWorld(plant.CreateDefaultContext()).rotation()
    tick = ArmTick(plant, tip, law, nominal, R, H)  # on the control plant: the arm's torques
    ds = ModulatedDS(law, nominal, period=H)
    pose = ToolPoseCommand(plant, tip, R, H, arm=arm)
    from drake_contact.law import Phase

    rng = np.random.default_rng(3)
    held = 0
    for k in range(6):
        x = rng.uniform(-1.0, 1.0, plant.num_multibody_states())
        F = rng.normal(size=3)
        ct, cd, cp = (
            tick.CreateDefaultContext(),
            ds.CreateDefaultContext(),
            pose.CreateDefaultContext(),
        )
        if k % 2:  # in contact: the law holds the sensed force
            for context in (ct, cd):
                context.SetDiscreteState(0, [float(Phase.CONTACT)])
        tick.GetInputPort("state").FixValue(ct, x)
        tick.GetInputPort("F_T_W").FixValue(ct, F)
        pose.GetInputPort("state").FixValue(cp, x)
        x_WF = pose.GetOutputPort("x_WF").Eval(cp)
        ds.GetInputPort("p_WT").FixValue(cd, x_WF[:3])
        ds.GetInputPort("v_WT").FixValue(cd, x_WF[3:])
        ds.GetInputPort("F_T_W").FixValue(cd, F)
        pose.GetInputPort("x_cmd").FixValue(cp, ds.GetOutputPort("x_cmd").Eval(cd))
        pose.GetInputPort("F_ff_W").FixValue(cp, ds.GetOutputPort("F_ff_W").Eval(cd))
        X_tick = tick.GetOutputPort("X_WE_desired").Eval(ct)
        X_pose = pose.GetOutputPort("X_WE_desired").Eval(cp)
        assert isinstance(X_tick, RigidTransform)
        np.testing.assert_array_equal(X_tick.GetAsMatrix4(), X_pose.GetAsMatrix4())
        np.testing.assert_array_equal(tick.GetOutputPort("x_WF").Eval(ct), x_WF)
        after_tick = tick.EvalUniquePeriodicDiscreteUpdate(ct)
        after_ds = ds.EvalUniquePeriodicDiscreteUpdate(cd)
        for i in range(after_ds.num_groups()):  # the DS's groups, in the same order
            np.testing.assert_array_equal(after_tick.value(i), after_ds.value(i))
        tau = pose.GetOutputPort("tau_contact").Eval(cp)
        np.testing.assert_array_equal(after_tick.value(after_ds.num_groups()), tau)
        held += bool(np.any(tau != 0.0))
    assert held >= 2

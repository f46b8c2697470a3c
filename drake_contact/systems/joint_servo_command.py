"""The joint velocity servo's command, from a joint position command integrated from measurement."""

import numpy as np
from pydrake.systems.framework import Diagram, DiagramBuilder
from pydrake.systems.primitives import MatrixGain, Multiplexer, ZeroOrderHold


def servo_target_fraction(servo_rate: float, period: float, plant_step: float) -> float:
    """``beta``: where in the period's velocity change the servo's target must sit.

    Each period of length ``h`` the joints go from their measured velocity ``v_k`` to the
    commanded ``v_next``: the feed-forward is ``a = (v_next - v_k) / h`` and a first-order servo
    ``dv/dt = a + w (v_d - v)`` (``w = servo_rate``, the PD's ``Kd / M_jj``) pulls toward the held
    target ``v_d = v_k + beta (v_next - v_k)``. ``beta`` is the value that lands the velocity on
    ``v_next`` at the next tick: with ``x = w h``, ``(1 - (1 - e^-x) / x) / (1 - e^-x)`` for a
    continuous servo (1/2 as x -> 0, the period's mid-point); a discrete plant of step ``dt``,
    whose PD acts at each step on the velocity at the step's end and takes a new command at the
    step it was computed at, adds ``dt / (2 h)``: its steps see the ramp half a step later on
    average. The landing then holds to the servo's model error only, which the DS's measured
    state corrects every tick.
    """
    w, h, dt = float(servo_rate), float(period), float(plant_step)
    if not 0.0 <= dt <= h:
        raise ValueError(
            f"plant_step = {plant_step!r} is invalid: allowed 0 <= plant_step <= period = {period!r}"
        )
    x = w * h
    continuous = 0.5 if x < 1e-6 else (1.0 - (1.0 - np.exp(-x)) / x) / -np.expm1(-x)
    return float(continuous + 0.5 * dt / h)


def JointServoCommand(
    num_joints: int, period: float, servo_rate: float, plant_step: float = 0.0
) -> Diagram:
    """Desired joint state and acceleration for a velocity-resolved joint servo, all in C++.

    .. pydrake_system::

        name: JointServoCommand
        input_ports:
        - q_cmd
        - state
        output_ports:
        - desired_state
        - desired_acceleration

    Ports (n joints; rad, rad/s, rad/s^2):

    - ``q_cmd`` (n): the position the joints should reach at the next tick, as a differential-IK
      integrator running from the measured state produces it: ``q_cmd = q(t_k) + h v_ik``, where
      ``v_ik`` is the joint velocity the joints should have at the next tick.
    - ``state`` (2n): the measured joint state ``[q, v]``.
    - ``desired_acceleration`` (n): ``(v_ik - v(t_k)) / h``, the constant joint acceleration that
      takes the joints from their measured velocity to ``v_ik`` in one period (the feed-forward).
    - ``desired_state`` (2n): ``[q_cmd, v_d]`` with ``v_d = v(t_k) + beta (v_ik - v(t_k))``, the
      servo's target: with ``beta`` from ``servo_target_fraction(servo_rate, period,
      plant_step)`` the servo's correction and the feed-forward together land on ``v_ik`` at the
      next tick (``servo_rate``: the PD's ``Kd / M_jj``, 1/s; ``plant_step``: the discrete
      plant's time step).
      The servo still rejects any disturbance (a contact force, a model error) at its
      bandwidth.

    ``q(t_k)`` and ``v(t_k)`` are the measured state sampled at the controller ticks by a
    ``ZeroOrderHold`` named ``sample`` (every ``period`` seconds, at the same instants as the IK's
    update, so ``q_cmd`` and the sample belong to the same tick), so the command stays the one the
    IK asked for during the whole period instead of shrinking as the joints move toward ``q_cmd``.
    A zero-order hold has no initialization event: set its state to the initial ``[q, v]`` with
    ``SetJointServoSample`` before simulating. Both outputs are one ``MatrixGain`` each of
    ``[q_cmd, q(t_k), v(t_k)]`` (a ``Multiplexer``): no Python runs in a simulation. Used with
    ``Kp = 0`` (a velocity servo): the position half of ``desired_state`` then has no effect; it is
    there because the plant's desired-state port is ``[q, v]``.
    """
    n, h = int(num_joints), float(period)
    beta = servo_target_fraction(servo_rate, period, plant_step)
    builder = DiagramBuilder()
    sample = builder.AddNamedSystem("sample", ZeroOrderHold(h, 2 * n))
    stack = builder.AddNamedSystem("stack", Multiplexer([n, 2 * n]))
    builder.Connect(sample.get_output_port(), stack.get_input_port(1))
    eye, zero = np.eye(n), np.zeros((n, n))
    # u = [q_cmd, q_k, v_k]; v_ik = (q_cmd - q_k) / h.
    D_state = np.block([[eye, zero, zero], [beta / h * eye, -beta / h * eye, (1.0 - beta) * eye]])
    D_accel = np.block([[eye / h**2, -eye / h**2, -eye / h]])
    desired_state = builder.AddNamedSystem("desired_state", MatrixGain(D_state))
    desired_accel = builder.AddNamedSystem("desired_acceleration", MatrixGain(D_accel))
    builder.Connect(stack.get_output_port(), desired_state.get_input_port())
    builder.Connect(stack.get_output_port(), desired_accel.get_input_port())
    builder.ExportInput(stack.get_input_port(0), "q_cmd")
    builder.ExportInput(sample.get_input_port(), "state")
    builder.ExportOutput(desired_state.get_output_port(), "desired_state")
    builder.ExportOutput(desired_accel.get_output_port(), "desired_acceleration")
    diagram = builder.Build()
    diagram.set_name("JointServoCommand")
    diagram.beta = beta
    return diagram


def SetJointServoSample(servo: Diagram, root_context, state) -> None:
    """Sets the held sample ``[q(t_0), v(t_0)]`` of a ``JointServoCommand`` in ``root_context``."""
    sample = servo.GetSubsystemByName("sample")
    sample.GetMyMutableContextFromRoot(root_context).SetDiscreteState(np.asarray(state, float))


def StatusServoCommand(
    num_joints: int, period: float, servo_rate: float, plant_step: float = 0.0
) -> Diagram:
    """``JointServoCommand``'s outputs for a command that arrives over a link: computed from the
    state it answers (``status_state``, the ``[q, v]`` its status carried) and realized from the
    state the joints have when it takes effect (``state``, sampled at the ticks), all in C++.

    .. pydrake_system::

        name: StatusServoCommand
        input_ports:
        - q_cmd
        - status_state
        - state
        output_ports:
        - desired_state
        - desired_acceleration

    With ``[q_s, v_s]`` the status state, ``v_ik = (q_cmd - q_s) / h`` is the velocity the command
    asks for one period after its status: ``desired_acceleration`` ``(v_ik - v_s) / h`` and
    ``desired_state`` ``[q_cmd, v(t_k) + beta (v_ik - v_s)]``, ``v(t_k)`` the velocity sampled at
    the tick (a ``ZeroOrderHold`` named ``sample``; ``SetJointServoSample`` sets its first value).
    With ``status_state`` the sample itself it is ``JointServoCommand``.
    """
    n, h = int(num_joints), float(period)
    beta = servo_target_fraction(servo_rate, period, plant_step)
    builder = DiagramBuilder()
    sample = builder.AddNamedSystem("sample", ZeroOrderHold(h, 2 * n))
    stack = builder.AddNamedSystem("stack", Multiplexer([n, 2 * n, 2 * n]))
    builder.Connect(sample.get_output_port(), stack.get_input_port(2))
    eye, zero = np.eye(n), np.zeros((n, n))
    # u = [q_cmd, q_s, v_s, q_k, v_k].
    D_state = np.block(
        [
            [eye, zero, zero, zero, zero],
            [beta / h * eye, -beta / h * eye, -beta * eye, zero, eye],
        ]
    )
    D_accel = np.block([[eye / h**2, -eye / h**2, -eye / h, zero, zero]])
    desired_state = builder.AddNamedSystem("desired_state", MatrixGain(D_state))
    desired_accel = builder.AddNamedSystem("desired_acceleration", MatrixGain(D_accel))
    builder.Connect(stack.get_output_port(), desired_state.get_input_port())
    builder.Connect(stack.get_output_port(), desired_accel.get_input_port())
    builder.ExportInput(stack.get_input_port(0), "q_cmd")
    builder.ExportInput(stack.get_input_port(1), "status_state")
    builder.ExportInput(sample.get_input_port(), "state")
    builder.ExportOutput(desired_state.get_output_port(), "desired_state")
    builder.ExportOutput(desired_accel.get_output_port(), "desired_acceleration")
    diagram = builder.Build()
    diagram.set_name("StatusServoCommand")
    diagram.beta = beta
    return diagram

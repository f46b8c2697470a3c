"""A surface carried by a driven body: joints from the world to the surface, tracked by PD servos."""

import numpy as np
from pydrake.math import RigidTransform
from pydrake.multibody.tree import (
    FixedOffsetFrame,
    PdControllerGains,
    PrismaticJoint,
    RevoluteJoint,
    SpatialInertia,
)

from drake_contact.scenario import SurfaceMotionConfig

#: rad/s: the bandwidth of the surface's joint servos (stiff: the surface follows its trajectory
#: within a fraction of a millimetre under the unmodulated impact).
SURFACE_SERVO_BANDWIDTH = 300.0


def surface_joint_axes(dim: int, motion: SurfaceMotionConfig):
    """``[(kind, axis), ...]``: prismatic x, y (, z), then the tilt's revolute axis (z in 2-D)."""
    axes = [("prismatic", e) for e in np.eye(3)[:dim]]
    tilt = np.array([0.0, 0.0, 1.0]) if dim == 2 else np.asarray(motion.tilt_axis, float)
    axes.append(("revolute", tilt / np.linalg.norm(tilt)))
    return axes


def joint_amplitudes(dim: int, motion: SurfaceMotionConfig) -> np.ndarray:
    return np.concatenate(
        [np.asarray(motion.translation, float)[:dim], [np.radians(motion.tilt_deg)]]
    )


def AddDrivenSurface(plant, surface_body, X_WS0: RigidTransform, motion: SurfaceMotionConfig, dim):
    """Replaces the weld of ``surface_body`` by a chain of joints (world-aligned, through the
    surface point ``X_WS0``) with PD-servoed actuators; returns the chain's model instance.

    Call before ``Finalize``; connect a ``SurfaceTrajectory`` of ``joint_amplitudes`` to
    ``plant.get_desired_state_input_port(instance)``.
    """
    # The chain belongs to the surface's model instance (a joint takes its child's), so one
    # desired-state port drives it all.
    instance = surface_body.model_instance()
    X_WJ = RigidTransform(X_WS0.translation())  # joint frames: world-aligned at the surface point
    parent = plant.world_frame()
    parent_pose = X_WJ
    axes = surface_joint_axes(dim, motion)
    mass = surface_body.default_mass()
    for i, (kind, axis) in enumerate(axes):
        last = i == len(axes) - 1
        if last:
            child = surface_body
        else:
            child = plant.AddRigidBody(
                f"surface_stage_{i}", instance, SpatialInertia.SolidSphereWithMass(0.5, 0.05)
            )
        F = plant.AddFrame(FixedOffsetFrame(f"surface_joint_{i}_F", parent, parent_pose))
        # On the surface, the joint frame sits where the chain's frame is at q = 0.
        X_CM = X_WS0.inverse().multiply(X_WJ) if last else RigidTransform()
        M = plant.AddFrame(FixedOffsetFrame(f"surface_joint_{i}_M", child.body_frame(), X_CM))
        if kind == "prismatic":
            joint = plant.AddJoint(PrismaticJoint(f"surface_joint_{i}", F, M, axis))
        else:
            joint = plant.AddJoint(RevoluteJoint(f"surface_joint_{i}", F, M, axis))
        actuator = plant.AddJointActuator(f"surface_actuator_{i}", joint)
        # What each joint moves: the surface and the stages after it (a rough inertia for the tilt).
        inertia = mass * 0.5**2 if kind == "revolute" else mass + 0.5 * (len(axes) - 1 - i)
        w = SURFACE_SERVO_BANDWIDTH
        actuator.set_controller_gains(PdControllerGains(p=inertia * w * w, d=2.0 * inertia * w))
        parent, parent_pose = child.body_frame(), RigidTransform()
    return instance


def ConnectSurfaceDrive(
    builder, *, plant, drive, surface_state, ds, motion, sensing, period, seed, dim: int
) -> None:
    """Drives the surface's joints (model instance ``drive``) along ``motion`` (a
    ``SurfaceMotionConfig``) and shows the DS the surface's pose and velocity, through a
    ``PoseSensor`` sampling every ``period`` s (``sensing``: a ``SensingConfig``; the true pose when
    it has no delay or noise; its noise drawn from ``seed``)."""
    from drake_contact.systems import PoseSensor, SurfaceTrajectory

    trajectory = builder.AddNamedSystem(
        "surface_trajectory",
        SurfaceTrajectory(joint_amplitudes(dim, motion), motion.frequency, motion.start),
    )
    builder.Connect(trajectory.get_output_port(), plant.get_desired_state_input_port(drive))
    sensor = builder.AddNamedSystem(
        "surface_sensor",
        PoseSensor(
            period,
            delay=sensing.delay,
            position_noise=sensing.position_noise,
            angle_noise=np.radians(sensing.angle_noise_deg),
            seed=seed,
        ),
    )
    builder.Connect(surface_state.GetOutputPort("X_WB"), sensor.GetInputPort("X_WB"))
    builder.Connect(surface_state.GetOutputPort("V_WB"), sensor.GetInputPort("V_WB"))
    builder.Connect(sensor.GetOutputPort("X_WB_sensed"), ds.GetInputPort("X_WS"))
    if sensing.use_velocity:
        builder.Connect(sensor.GetOutputPort("V_WB_sensed"), ds.GetInputPort("V_WS"))


def ConnectPush(builder, *, plant, body, push) -> None:
    """A ``ForcePulse`` on ``body`` into the plant's applied spatial forces."""
    from drake_contact.systems import ForcePulse

    pulse = builder.AddNamedSystem("push", ForcePulse(body, push.force, push.start, push.duration))
    builder.Connect(pulse.get_output_port(), plant.get_applied_spatial_force_input_port())

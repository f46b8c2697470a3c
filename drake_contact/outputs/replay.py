"""``replay.html``: a run's Meshcat recording framed on the contact, with its force and task marked.

The station's ``MeshcatVisualizer`` and ``ContactVisualizer`` record the arm, the surface and the
contact patch while the run simulates. After the run, ``WriteReplay`` adds to that recording what
a viewer needs to judge the impact: the camera aimed at the tool and the surface below it, x^c and
x^l / x^s, the boundary of the transition region (the law's surface moved out by rho), and the
measured contact force on the tool (``F_T_W``, logged every controller tick) as an arrow whose
length grows with the logarithm of the force, so a 0.2 N hold and a 300 N bounce are both visible
in one scene (Drake's linear arrow cannot show both at one scale).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
from pydrake.geometry import Box, Cylinder, MeshcatCone, Rgba, Sphere
from pydrake.math import RigidTransform, RotationMatrix

from drake_contact.outputs.files import write_text

#: Meshcat path of everything added here (under /drake, so ``Meshcat.Delete()`` clears it).
PREFIX = "/drake/replay"
#: N: below this the arrow is hidden (the analysis's contact threshold).
FORCE_VISIBLE = 1e-4
#: The arrow is ``ARROW_LENGTH * log10(1 + |F| / ARROW_FORCE)`` long: 2.4 cm at 0.2 N, 5 cm at
#: 1 N, 17 cm at 300 N.
ARROW_LENGTH = 0.05  # m
ARROW_FORCE = 0.1  # N

#: The surface's visuals (its body is ``surface`` in each station's model instance), drawn
#: translucent so that the arrow inside them shows.
SURFACE_VISUALS = [
    f"/drake/visualizer/{m}/surface/{m}/surface_visual"
    for m in ("surface", "planar_surface", "curved_surface", "planar_curved_surface")
]

COLORS = {
    "contact_point": Rgba(0.1, 0.75, 0.2, 1.0),
    "leave_point": Rgba(0.85, 0.1, 0.75, 1.0),
    "stop_point": Rgba(0.85, 0.1, 0.75, 1.0),
    "transition": Rgba(1.0, 0.65, 0.0, 0.15),
    "force": Rgba(0.95, 0.1, 0.1, 1.0),
}


def arrow_length(force: np.ndarray) -> np.ndarray:
    """The drawn length (m) of a force of magnitude ``force`` (N)."""
    return ARROW_LENGTH * np.log10(1.0 + np.asarray(force, float) / ARROW_FORCE)


def _p3(x) -> np.ndarray:
    """A task point (2-D for the planar station, whose plane is the world's x-y) in 3-D."""
    p = np.zeros(3)
    x = np.asarray(x, float)
    p[: x.shape[0]] = x
    return p


def _rotation_z_to(direction) -> RotationMatrix:
    """A rotation whose z axis is ``direction`` (3-D)."""
    z = np.asarray(direction, float)
    z = z / np.linalg.norm(z)
    return RotationMatrix.MakeFromOneVector(z, 2)


def task_points(scenario) -> dict:
    """The marked points that the scenario has: name -> 3-D position."""
    points = {}
    for name in ("contact_point", "leave_point", "stop_point"):
        value = getattr(scenario, name)
        if value is not None:
            points[name] = _p3(value)
    return points


def camera_pose(setup) -> tuple[np.ndarray, np.ndarray]:
    """``(p_WCamera, p_WTarget)``: a side view of the start, the foot of the normal through it on
    the law's surface and the task points, across the task's path from the side away from the
    world origin (the arm's base), 30 deg above the surface, close enough that the tool is more
    than a dot and far enough for Meshcat's 75 deg field of view to hold them all (``setup``: a
    ``Setup``)."""
    scenario, surface = setup.scenario, setup.surface
    start = np.asarray(scenario.initial_position, float)
    foot = surface.project(start)
    points = [_p3(start), _p3(foot), *task_points(scenario).values()]
    lo, hi = np.min(points, axis=0), np.max(points, axis=0)
    target = 0.5 * (lo + hi)
    extent = max(float(np.linalg.norm(hi - lo)), 0.1)
    distance = 0.75 * extent + 0.05
    if len(start) == 2:
        # The planar station: look down the world z axis at its x-y plane (tilted a hair toward
        # -y so that "up" on screen is +y, away from gravity).
        camera = target + distance * np.array([0.0, -0.02, 1.0])
        return camera, target
    normal = _p3(surface.q1 if hasattr(surface, "q1") else surface.normal_at(start))
    # Look across the task's path (x^c toward x^l / x^s, else the start toward x^c), so the
    # approach and the slide are seen in profile.
    marks = list(task_points(scenario).values())
    path = (marks[-1] - marks[0]) if len(marks) > 1 else (marks[0] - _p3(foot)) if marks else None
    side = np.cross(normal, path) if path is not None else np.zeros(3)
    if np.linalg.norm(side) < 1e-6:
        side = np.cross(normal, [1.0, 0.0, 0.0])
    if np.linalg.norm(side) < 1e-6:
        side = np.cross(normal, [0.0, 1.0, 0.0])
    side = side / np.linalg.norm(side)
    if side @ target < 0:
        side = -side
    # From the side, 30 deg above the surface's tangent plane.
    view = side * np.cos(np.radians(30)) + normal * np.sin(np.radians(30))
    return target + distance * view, target


def AddTaskMarkers(meshcat, setup) -> list[str]:
    """x^c, x^l / x^s as spheres, and the transition region's boundary (the law's surface moved
    out by rho) as a translucent sheet. Returns the paths it set. They are fixed in the world: on
    a moving surface they mark where the task starts, not where it is later (``setup``: a
    ``Setup``)."""
    scenario = setup.scenario
    paths = []
    for name, p in task_points(scenario).items():
        path = f"{PREFIX}/{name}"
        meshcat.SetObject(path, Sphere(0.012), COLORS[name])
        meshcat.SetTransform(path, RigidTransform(p))
        paths.append(path)
    surface = setup.surface
    rho = scenario.modulation.rho
    path = f"{PREFIX}/transition_boundary"
    d = surface.dim
    if hasattr(surface, "q1"):
        n = _p3(surface.q1)
        points = [_p3(scenario.initial_position), *task_points(scenario).values()]
        feet = [p - n * (n @ (p - _p3(surface.point))) for p in points]
        center = np.mean(feet, axis=0)
        size = 2.0 * max(np.linalg.norm(f - center) for f in feet) + 0.2
        # In the planar station the region's boundary is a line in the x-y plane: a thin strip.
        shape = Box(size, size, 0.001) if d == 3 else Box(size, 0.004, 0.003)
        X = RigidTransform(_rotation_z_to(n), center + rho * n)
        if d == 2:
            t = np.array([-n[1], n[0], 0.0])
            X = RigidTransform(
                RotationMatrix(np.column_stack([t, np.cross(n, t), n])), X.translation()
            )
        color = COLORS["transition"] if d == 3 else Rgba(1.0, 0.65, 0.0, 0.8)
        meshcat.SetObject(path, shape, color)
        meshcat.SetTransform(path, X)
    elif surface.axis is not None and d == 3:
        meshcat.SetObject(path, Cylinder(surface.radius + rho, 1.0), COLORS["transition"])
        meshcat.SetTransform(path, RigidTransform(_rotation_z_to(surface.axis), surface.point))
    else:
        meshcat.SetObject(path, Sphere(surface.radius + rho), COLORS["transition"])
        meshcat.SetTransform(path, RigidTransform(_p3(surface.point)))
    paths.append(path)
    return paths


def AddForceArrow(meshcat, logs) -> str:
    """The contact force on the tool, ``logs.F_T_W``, as an arrow along it whose head is at
    the tool point ``logs.p_WT`` (the surface pushing the tool), animated in the recording:
    one keyframe per recording frame, from the first controller tick at or after it."""
    path = f"{PREFIX}/force"
    shaft, head = 0.75, 0.25  # of the unit-length arrow, scaled along z by its drawn length
    meshcat.SetObject(f"{path}/arrow/shaft", Cylinder(0.005, shaft), COLORS["force"])
    meshcat.SetTransform(f"{path}/arrow/shaft", RigidTransform([0.0, 0.0, shaft / 2]))
    meshcat.SetObject(f"{path}/arrow/head", MeshcatCone(head, 0.012, 0.012), COLORS["force"])
    # A MeshcatCone's apex is at its origin and it opens along +z: turn it to point along +z.
    meshcat.SetTransform(
        f"{path}/arrow/head",
        RigidTransform(RotationMatrix.MakeXRotation(np.pi), [0.0, 0.0, shaft + head]),
    )
    animation = meshcat.get_mutable_recording()
    t = np.asarray(logs.t, float)
    F = np.asarray(logs.F_T_W, float)
    p = np.asarray(logs.p_WT, float)
    fps = animation.frames_per_second()
    last = animation.frame(float(t[-1]))
    for frame in range(animation.frame(float(t[0])), last + 1):
        k = min(int(np.searchsorted(t, animation.start_time() + frame / fps)), len(t) - 1)
        magnitude = float(np.linalg.norm(F[k]))
        visible = magnitude > FORCE_VISIBLE
        animation.SetProperty(frame, path, "visible", visible)
        if not visible:
            continue
        length = max(float(arrow_length(magnitude)), 1e-3)
        X = RigidTransform(_rotation_z_to(F[k]), _p3(p[k]) - length * F[k] / magnitude)
        animation.SetTransform(frame, path, X)
        animation.SetProperty(frame, f"{path}/arrow", "scale", [1.0, 1.0, length])
    meshcat.SetProperty(path, "visible", False)
    # The tool's rod hides an arrow drawn from the contact along the force: it is drawn ending
    # at the contact instead, from inside the surface, seen through it.
    for visual in SURFACE_VISUALS:
        if meshcat.HasPath(visual):
            meshcat.SetProperty(visual, "modulated_opacity", 0.5)
    return path


def WriteReplay(meshcat, result, path: Path) -> Path:
    """Finishes the recording of ``result`` (run with ``recording=True`` on ``meshcat``): markers,
    force arrow, camera; publishes it and writes Meshcat's standalone page to ``path``. Clears
    ``meshcat`` (scene and recording) for the next run."""
    setup = result.setup
    AddTaskMarkers(meshcat, setup)
    AddForceArrow(meshcat, result.logs)
    meshcat.PublishRecording()
    camera, target = camera_pose(setup)
    meshcat.SetCameraPose(camera, target)
    path.parent.mkdir(parents=True, exist_ok=True)
    write_text(path, meshcat.StaticHtml())
    meshcat.Delete()
    meshcat.DeleteRecording()
    return path

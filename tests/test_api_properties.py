"""Property-based tests (Hypothesis) of the public Python API's input checks: every public
constructor of the law and every law method refuses a value of the wrong type or shape, and a
state with NaN or inf in it, with a TypeError or ValueError whose message names the argument;
and a valid finite state gives a finite command."""

import dataclasses
import math

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from drake_contact.declared import fields_of, kind_of
from drake_contact.law import (
    ContactTransitionLaw,
    CurvedSurface,
    LinearSecondOrderDS,
    ModulationParams,
    Phase,
    PlaneSurface,
    Task,
)

SETTINGS = settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.too_slow])

finite = st.floats(-10.0, 10.0, allow_nan=False, allow_infinity=False)
non_finite = st.sampled_from([math.nan, math.inf, -math.inf])
not_a_number = st.one_of(
    st.text(max_size=5),
    st.dictionaries(st.text(max_size=3), finite, max_size=2),
    st.lists(finite, min_size=0, max_size=3),
    st.booleans(),
    st.none(),
    non_finite,
)


def _refused(call, name: str):
    with pytest.raises((TypeError, ValueError)) as info:
        call()
    message = str(info.value)
    assert name in message.split(" is invalid")[0], message
    assert "\n" not in message


FLOAT_FIELDS = [
    f.name
    for f in fields_of(ModulationParams)
    if kind_of(f.type) == "float" and not f.name.startswith("_")
]


@SETTINGS
@given(name=st.sampled_from(FLOAT_FIELDS), value=not_a_number)
def test_params_refuse_what_is_not_a_finite_number(name, value):
    nullable = dataclasses.fields(ModulationParams)  # None is allowed where the default is None
    if value is None and getattr(ModulationParams(), name) is None:
        return
    assert nullable
    _refused(lambda: ModulationParams(**{name: value}), f"modulation.{name}")


def law2(**params):
    return ContactTransitionLaw(
        PlaneSurface([0.0, 1.0], [0.0, 0.0]),
        ModulationParams(**params),
        Task(contact_point=[0.0, 0.0], leave_point=[0.3, 0.0]),
    )


LAW = law2()

bad_state = st.one_of(
    st.lists(finite, min_size=3, max_size=3),  # a 3-D state to a 2-D law
    st.lists(finite, min_size=1, max_size=1),
    st.tuples(finite, non_finite).map(list),
    st.tuples(non_finite, finite).map(list),
    st.text(max_size=4),
    st.dictionaries(st.text(max_size=2), finite, max_size=2),
    st.none(),
)
good_state = st.lists(finite, min_size=2, max_size=2)


@SETTINGS
@given(which=st.sampled_from(["x", "xdot", "f"]), bad=bad_state, good=good_state)
def test_law_methods_refuse_bad_states_naming_the_argument(which, bad, good):
    state = {"x": [0.0, 0.5], "xdot": good, "f": [0.0, -1.0]}
    state[which] = bad
    x, xdot, f = state["x"], state["xdot"], state["f"]
    _refused(lambda: LAW.tick(Phase.FREE, x, xdot, f), which)
    _refused(lambda: LAW.step(Phase.FREE, x, xdot, f), which)
    _refused(lambda: LAW.evaluate(x, xdot, f), which)
    if which != "f":
        _refused(lambda: LAW.next_phase(Phase.FREE, x, xdot), which)


@SETTINGS
@given(
    phase=st.one_of(
        st.integers().filter(lambda p: not 0 <= p <= 4),
        st.text(max_size=6),
        st.floats(),
        st.booleans(),
        st.none(),
    )
)
def test_law_methods_refuse_a_bad_phase(phase):
    x, xdot, f = [0.0, 0.5], [0.0, -0.1], [0.0, -1.0]
    _refused(lambda: LAW.tick(phase, x, xdot, f), "phase")
    _refused(lambda: LAW.step(phase, x, xdot, f), "phase")
    _refused(lambda: LAW.next_phase(phase, x, xdot), "phase")


@SETTINGS
@given(
    x=st.tuples(finite, st.floats(0.01, 2.0)).map(list),
    xdot=st.lists(finite, min_size=2, max_size=2),
    phase=st.sampled_from(list(Phase)),
)
def test_a_finite_state_gives_a_finite_command(x, xdot, phase):
    f = [-xdot[0] - x[0], -xdot[1] - x[1]]
    tick = LAW.tick(phase, x, xdot, f)
    assert np.all(np.isfinite(tick.acceleration))
    new, out = LAW.step(phase, np.array(x), np.array(xdot), np.array(f))
    assert np.allclose(out.acceleration, tick.acceleration, rtol=1e-9, atol=1e-12)


@SETTINGS
@given(
    which=st.sampled_from(["surface", "params", "task"]),
    value=st.one_of(st.text(max_size=4), st.dictionaries(st.text(max_size=2), finite), st.none()),
)
def test_the_law_refuses_a_wrong_part_naming_it(which, value):
    parts = {"surface": LAW.surface, "params": LAW.params, "task": Task(contact_point=[0.0, 0.0])}
    parts[which] = value
    _refused(lambda: ContactTransitionLaw(parts["surface"], parts["params"], parts["task"]), which)


@SETTINGS
@given(
    which=st.sampled_from(["contact_point", "leave_point", "stop_point"]),
    value=st.one_of(
        st.text(min_size=1, max_size=4),
        st.tuples(finite, non_finite).map(list),
        st.lists(finite, min_size=1, max_size=1),
    ),
)
def test_task_points_are_finite_vectors(which, value):
    kwargs = {"contact_point": [0.0, 0.0], which: value}
    if which == "stop_point":
        kwargs["leave_point"] = None
    _refused(lambda: Task(**kwargs), which)


@SETTINGS
@given(
    normal=st.one_of(
        st.tuples(finite, non_finite).map(list),
        st.just([0.0, 0.0]),
        st.text(min_size=1, max_size=3),
        st.lists(finite, min_size=1, max_size=1),
    )
)
def test_surfaces_refuse_bad_normals(normal):
    _refused(lambda: PlaneSurface(normal, [0.0, 0.0]), "surface.normal")


@SETTINGS
@given(radius=st.one_of(non_finite, st.floats(-5.0, 0.0), st.text(max_size=3)))
def test_curved_surfaces_refuse_bad_radii(radius):
    _refused(lambda: CurvedSurface(point=[0.0, 0.0], radius=radius), "surface.radius")


@SETTINGS
@given(
    which=st.sampled_from(["x", "xdot"]),
    bad=st.one_of(
        st.lists(finite, min_size=3, max_size=3),
        st.tuples(finite, non_finite).map(list),
        st.text(min_size=1, max_size=3),
    ),
)
def test_a_nominal_ds_refuses_states_of_another_dimension(which, bad):
    ds = LinearSecondOrderDS(np.eye(2), np.eye(2), [0.0, 0.0])
    state = {"x": np.zeros(2), "xdot": np.zeros(2)}
    state[which] = bad
    _refused(lambda: ds(state["x"], state["xdot"]), which)


@SETTINGS
@given(
    which=st.sampled_from(["D", "K"]),
    bad=st.one_of(
        st.just([[1.0, 0.0]]),
        st.just([[1.0, math.nan], [0.0, 1.0]]),
        st.text(min_size=1, max_size=3),
        st.just(np.eye(3).tolist()),
    ),
)
def test_a_nominal_ds_refuses_bad_matrices(which, bad):
    parts = {"D": np.eye(2), "K": np.eye(2)}
    parts[which] = bad
    _refused(lambda: LinearSecondOrderDS(parts["D"], parts["K"], [0.0, 0.0]), f"nominal.{which}")

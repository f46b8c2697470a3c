"""A force/torque sensor's view of the tool's contact force: sampled, delayed and noisy."""

import numpy as np
from pydrake.common.value import AbstractValue
from pydrake.multibody.plant import ContactResults
from pydrake.systems.framework import LeafSystem

from drake_contact.systems.contact_force import NetContactForce


class ForceSensor(LeafSystem):
    """Samples the force ``F_W`` every ``period`` and reports it ``delay`` seconds late.

    .. pydrake_system::

        name: ForceSensor
        input_ports:
        - F_W (or contact_results)
        output_ports:
        - F_W_sensed
        - F_W_sampled (with tool_body)

    Like the wrist F/T sensor of the paper's robot: each sample gets Gaussian noise of
    ``noise`` N per axis (so ``noise`` N along any unit normal), from a generator
    ``np.random.default_rng(seed)`` (an int or a sequence of ints), so a run is reproducible. The
    delay is a whole number of periods (``delay / period`` rounded; the scenario validates that it
    is whole); until the first delayed sample exists the first sample is reported (zero before the
    initialization event).

    With ``plant`` and ``tool_body`` the sensor measures the net contact force on ``tool_body``
    itself (``ToolContactForce``'s sum, ``NetContactForce``) from the plant's ``contact_results``
    (the input port then), and outputs also ``F_W_sampled``: the true force of the last sample,
    noiseless and not delayed (a state output: a logger reads it without a Python call). One
    Python system and one call a tick instead of a ``ToolContactForce`` feeding the sensor.
    """

    def __init__(
        self,
        *,
        period: float,
        delay: float = 0.0,
        noise: float = 0.0,
        seed=0,
        plant=None,
        tool_body=None,
    ):
        super().__init__()
        self._sampler = ForceSampler(period=period, delay=delay, noise=noise, seed=seed)
        if (plant is None) != (tool_body is None):
            raise ValueError(
                f"plant = {plant!r} with tool_body = {tool_body!r} is invalid: allowed both or "
                "neither"
            )
        self._force = None if plant is None else NetContactForce(plant, tool_body)
        if self._force is None:
            self._F = self.DeclareVectorInputPort("F_W", 3)
        else:
            self._F = self.DeclareAbstractInputPort(
                "contact_results", AbstractValue.Make(ContactResults())
            )
        # The reading reported until the next sample: a state output, read without Python.
        self._reading = self.DeclareDiscreteState(3)
        # An exact sensor (no delay, no noise) reports its sample: the reading is the whole state.
        self._exact = self._sampler.exact
        if not self._exact:
            # The sample count and the buffer of ``ForceSampler`` (numbers only).
            self._count = self.DeclareDiscreteState(1)
            self._buffer = self.DeclareDiscreteState(self._sampler.buffer_size)
        self.DeclarePeriodicUnrestrictedUpdateEvent(period, 0.0, self.Sample)
        self.DeclareInitializationUnrestrictedUpdateEvent(self.Sample)
        self.DeclareStateOutputPort("F_W_sensed", self._reading)
        if self._force is not None:
            # The true force of the last sample: the reading itself when the sensor is exact.
            self._sampled = self._reading if self._exact else self.DeclareDiscreteState(3)
            self.DeclareStateOutputPort("F_W_sampled", self._sampled)

    def Sample(self, context, state):
        if self._force is None:
            F = np.array(self._F.Eval(context), dtype=float)
        else:
            F = self._force(self._F.Eval(context))
        discrete = state.get_mutable_discrete_state()
        if self._exact:
            discrete.set_value(self._reading, F)
            return
        if self._force is not None:
            discrete.set_value(self._sampled, F)
        n = int(context.get_discrete_state(self._count).GetAtIndex(0))
        buffer = self._sampler.sample(F, n, context.get_discrete_state(self._buffer).get_value())
        state.get_mutable_discrete_state(self._count).SetAtIndex(0, n + 1)
        state.get_mutable_discrete_state(self._buffer).SetFromVector(buffer.ravel())
        state.get_mutable_discrete_state(self._reading).SetFromVector(buffer[0])


class ForceSampler:
    """A force sensor's sampling as plain numbers: ``ForceSensor``'s (and the robot side's F/T
    channel's, which samples the same way).

    The delay is ``delay / period`` rounded, ``ticks`` whole periods; the n-th sample's noise is
    the n-th ``normal(size=3)`` of ``default_rng(seed)`` times ``noise``, from a table this
    object extends (a function of ``seed`` and n alone, so a context holds numbers only: the
    Simulator copies the whole state at every unrestricted update, and a generator held as
    abstract state would cost a deepcopy there). What a context holds: the sample count n and a
    buffer of the last ``ticks + 1`` samples, oldest first (``buffer_size`` numbers); the reading
    is the buffer's first sample. ``exact``: no delay and no noise (the reading is the sample, no
    count nor buffer needed).
    """

    def __init__(self, *, period: float, delay: float = 0.0, noise: float = 0.0, seed=0):
        self.ticks = int(round(delay / period))
        self.noise = float(noise)
        self.exact = self.ticks == 0 and self.noise == 0.0
        self.buffer_size = 3 * (self.ticks + 1)
        self._generator = np.random.default_rng(seed)
        self._draws = np.empty((0, 3))

    def _noise_draw(self, n: int) -> np.ndarray:
        """The n-th ``normal(size=3)`` of ``default_rng(seed)`` (blocks of one ``normal`` call
        are the same numbers as that many successive calls)."""
        if n >= len(self._draws):
            more = self._generator.normal(size=(max(1024, n + 1 - len(self._draws)), 3))
            self._draws = np.concatenate([self._draws, more])
        return self._draws[n]

    def sample(self, F, n: int, buffer) -> np.ndarray:
        """The buffer (``ticks + 1`` rows of 3) after the n-th sample of the true force ``F``
        (noise added) into ``buffer`` (the last samples, flat, as a context holds them); its
        first row is the reading."""
        if self.noise > 0.0:
            F = F + self._noise_draw(n) * self.noise
        size = self.ticks + 1
        buffer = np.asarray(buffer).reshape(size, 3).copy()
        if n < size:
            buffer[n] = F
        else:
            buffer[:-1] = buffer[1:]
            buffer[-1] = F
        return buffer

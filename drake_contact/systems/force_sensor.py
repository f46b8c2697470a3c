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
        self._ticks = int(round(delay / period))
        self._noise = float(noise)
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
        self._exact = self._ticks == 0 and self._noise == 0.0
        if not self._exact:
            # Numbers only, no Python object in the context: the Simulator copies the whole
            # state at every unrestricted update, and a generator held as abstract state costs a
            # deepcopy there (12 % of a closed loop's CPU). The n-th sample's noise is the n-th
            # draw of default_rng(seed), taken from a table this system extends (a function of
            # seed and n alone); the context holds n and the last ticks + 1 samples, oldest
            # first.
            self._generator = np.random.default_rng(seed)
            self._draws = np.empty((0, 3))
            self._count = self.DeclareDiscreteState(1)
            self._buffer = self.DeclareDiscreteState(3 * (self._ticks + 1))
        self.DeclarePeriodicUnrestrictedUpdateEvent(period, 0.0, self.Sample)
        self.DeclareInitializationUnrestrictedUpdateEvent(self.Sample)
        self.DeclareStateOutputPort("F_W_sensed", self._reading)
        if self._force is not None:
            # The true force of the last sample: the reading itself when the sensor is exact.
            self._sampled = self._reading if self._exact else self.DeclareDiscreteState(3)
            self.DeclareStateOutputPort("F_W_sampled", self._sampled)

    def _noise_draw(self, n: int) -> np.ndarray:
        """The n-th ``normal(size=3)`` of ``default_rng(seed)`` (blocks of one ``normal`` call
        are the same numbers as that many successive calls)."""
        if n >= len(self._draws):
            more = self._generator.normal(size=(max(1024, n + 1 - len(self._draws)), 3))
            self._draws = np.concatenate([self._draws, more])
        return self._draws[n]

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
        if self._noise > 0.0:
            F = F + self._noise_draw(n) * self._noise
        size = self._ticks + 1
        buffer = context.get_discrete_state(self._buffer).get_value().reshape(size, 3).copy()
        if n < size:
            buffer[n] = F
        else:
            buffer[:-1] = buffer[1:]
            buffer[-1] = F
        state.get_mutable_discrete_state(self._count).SetAtIndex(0, n + 1)
        state.get_mutable_discrete_state(self._buffer).SetFromVector(buffer.ravel())
        state.get_mutable_discrete_state(self._reading).SetFromVector(buffer[0])

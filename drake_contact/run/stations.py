"""A worker's stations, built once: the trials of a campaign differ mostly in what a context holds
(their start), so a worker keeps the stations it built and runs each trial on a fresh context of
the one its diagram needs, building again only when a trial changes the diagram itself.

What reaches a station's build (``stations``' ``make_station``) is the resolved scenario
(``Setup``: its law, nominal DS and true surface are made from it), except:

* ``initial_position`` and ``initial_velocity``: read only by the entry's ``set_initial_state``,
  into the context;
* ``seed``: read at the build by the noisy sensors alone (``ForceSensor``, ``PoseSensor``: their
  noise table is drawn from it when they are built), so it is part of the key when the scenario
  has sensor noise and normalised away when it has none. A fender's marker noise is drawn from
  it at resolve: its plane is in the resolved scenario, so in the key.

Everything else (the case, the surface offset, the overrides, the derived parameters) is in the
key: a station is reused only for a scenario that dumps the same with those fields normalised.

What it saves is the build: little on a plane, more where the build meshes a curved surface for
hydroelastic contact (``drake-contact bench`` and the change's note measure it).

Safe to reuse because the stations' Python systems keep, outside the context, only caches of
functions of their inputs: ``StateContext`` (a plant context at the last state given), the
sensors' noise tables (a function of their seed and the sample index), ``BodyState``'s plant
context. They are not thread-safe: the cache is per thread, so no two simulations share a
station at once.
"""

from __future__ import annotations

import collections
import contextlib
import dataclasses
import threading

from pydrake.common.yaml import yaml_dump_typed

from drake_contact.stations.station import MakeStation, Station

#: Stations a thread keeps (a campaign's cases: the law and a baseline; a stability map's cells
#: come in order). Each holds a plant, its geometry and a few Python systems.
MAX_STATIONS = 4


def seed_reaches_build(scenario) -> bool:
    """Whether the station's sensors draw noise from ``scenario.seed`` (a noisy wrist force
    sensor, or a moving surface's noisy pose sensor): then the seed changes the diagram."""
    sensing = scenario.sensing
    if sensing.force_noise > 0.0:
        return True
    tracked = scenario.surface_motion is not None
    return tracked and (sensing.position_noise > 0.0 or sensing.angle_noise_deg > 0.0)


def diagram_key(setup) -> str:
    """What determines ``setup``'s station: its resolved scenario dumped, the start (and the seed
    when it does not reach the build) normalised away."""
    scenario = setup.scenario  # a copy
    normalised = dataclasses.replace(
        scenario,
        initial_position=[0.0] * len(scenario.initial_position),
        initial_velocity=None,
        seed=scenario.seed if seed_reaches_build(scenario) else 0,
    )
    return yaml_dump_typed(normalised)


class StationCache:
    """The last ``size`` stations built, by ``diagram_key``, least recently used dropped first.
    ``builds`` and ``reuses`` count what ``station`` did (for tests and measurements)."""

    def __init__(self, size: int = MAX_STATIONS):
        self._size = int(size)
        self._stations: collections.OrderedDict[str, Station] = collections.OrderedDict()
        self.builds = 0
        self.reuses = 0

    def station(self, setup) -> Station:
        """The station of ``setup``: a kept one whose diagram is the same, or a new one."""
        key = diagram_key(setup)
        station = self._stations.get(key)
        if station is not None:
            self._stations.move_to_end(key)
            self.reuses += 1
            return station
        station = MakeStation(setup)
        self.builds += 1
        self._stations[key] = station
        while len(self._stations) > self._size:
            self._stations.popitem(last=False)
        return station

    def discard(self, setup) -> None:
        """Drops ``setup``'s station, if kept."""
        self._stations.pop(diagram_key(setup), None)

    def clear(self) -> None:
        self._stations.clear()


_local = threading.local()


def thread_cache() -> StationCache:
    """This thread's ``StationCache`` (a dask worker may run trials on several threads)."""
    cache = getattr(_local, "cache", None)
    if cache is None:
        cache = _local.cache = StationCache()
    return cache


@contextlib.contextmanager
def CachedStation(setup):
    """``with CachedStation(setup) as station``: ``setup``'s station from this thread's cache
    (``StationCache.station``). A run that raises on it may have left a Python system's cache
    half updated (a noise table's generator drawn from, the table not yet extended): the station
    is dropped, and the next trial of its diagram builds its own."""
    cache = thread_cache()
    station = cache.station(setup)
    try:
        yield station
    except BaseException:
        cache.discard(setup)
        raise

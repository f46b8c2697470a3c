"""Station builders: each takes a ``Setup`` and returns a ``Station`` (its Diagram and the handles
a run reads); an arm station is an ``ArmModel`` and a registry entry."""

"""The total contact force the world applies on the tool, from the plant's contact results."""

import numpy as np
from pydrake.common.value import AbstractValue
from pydrake.multibody.plant import ContactResults
from pydrake.systems.framework import LeafSystem


class NetContactForce:
    """``F_T_W`` of a body from a ``ContactResults``: the sum ``ToolContactForce`` outputs, as a
    plain callable (``ForceSensor`` measuring the tool itself calls it in its sample)."""

    def __init__(self, plant, body):
        self._geometries = {g.get_value() for g in plant.GetCollisionGeometriesForBody(body)}
        self._index = body.index()

    def __call__(self, results) -> np.ndarray:
        total = np.zeros(3)
        for i in range(results.num_hydroelastic_contacts()):
            info = results.hydroelastic_contact_info(i)
            surface = info.contact_surface()
            if surface.id_M().get_value() in self._geometries:
                total += info.F_Ac_W().translational()
            elif surface.id_N().get_value() in self._geometries:
                total -= info.F_Ac_W().translational()
        for i in range(results.num_point_pair_contacts()):
            info = results.point_pair_contact_info(i)
            if info.bodyB_index() == self._index:
                total += info.contact_force()
            elif info.bodyA_index() == self._index:
                total -= info.contact_force()
        return total


class ToolContactForce(LeafSystem):
    """``F_T_W``: the net contact force on the tool body, in the world frame, N.

    .. pydrake_system::

        name: ToolContactForce
        input_ports:
        - contact_results
        output_ports:
        - F_T_W

    Sums the hydroelastic contact forces whose surface touches one of the tool's collision
    geometries (``F_Ac_W`` acts on the body of geometry M, so it is negated when the tool is N) and
    the point-pair forces on the tool (``contact_force()`` acts on body B). The normal force along a
    surface normal n is ``F_T_W . n`` (positive when the surface pushes the tool out).
    """

    def __init__(self, plant, tool_body):
        super().__init__()
        self._force = NetContactForce(plant, tool_body)
        self._results = self.DeclareAbstractInputPort(
            "contact_results", AbstractValue.Make(ContactResults())
        )
        self.DeclareVectorOutputPort("F_T_W", 3, self.CalcForce)

    def CalcForce(self, context, output):
        output.SetFromVector(self._force(self._results.Eval(context)))

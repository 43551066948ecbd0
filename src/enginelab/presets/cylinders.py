"""The shipped crank-angle cylinders: ``cylinder_preset("si-2l")`` reads ``data/cylinders/si-2l.yaml``
(which states source, licence and whether its numbers are illustrative) into the cylinder's model,
parameters, default operating point and the engine's firing order."""

from __future__ import annotations

import dataclasses

from ..components.cylinder_cycle import CycleConditions, CylinderModel, CylinderParams
from . import describe, file_data, names

KIND = "cylinder"


@dataclasses.dataclass(frozen=True)
class CylinderPreset:
    """A cylinder ready to run: what it burns, its parameters, a default operating point, the
    firing order of its engine (one entry per cylinder) and its provenance."""

    name: str
    model: CylinderModel
    params: CylinderParams
    conditions: CycleConditions
    firing_order: tuple[int, ...]
    metadata: dict

    @property
    def cylinder_count(self) -> int:
        return len(self.firing_order)


def cylinder_names() -> list[str]:
    return names(KIND)


def cylinder_preset(name: str) -> CylinderPreset:
    """The named cylinder with its shipped parameters; an unknown name raises ParameterError."""
    data = file_data(name, KIND)
    return CylinderPreset(name, CylinderModel(fuel=data["fuel"], premixed=bool(data["premixed"])),
                          CylinderParams.from_dict(data.get("parameters") or {}),
                          CycleConditions.from_dict(data.get("conditions") or {}),
                          tuple(int(c) for c in data["firing_order"]), describe(name, KIND))

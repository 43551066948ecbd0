"""The shipped free pistons: ``free_piston_preset("me-240-gasifier")`` reads
``data/free_pistons/me-240-gasifier.yaml`` (which states source, licence and whether its numbers
are illustrative) into the gasifier's model and parameters, the file's ``parameters`` on
:class:`~enginelab.components.free_piston.FreePistonParams`' defaults."""

from __future__ import annotations

import dataclasses
from typing import TYPE_CHECKING

from . import describe, file_data

if TYPE_CHECKING:
    from ..components.free_piston import FreePistonModel, FreePistonParams

KIND = "free-piston"
#: the free piston ``enginelab free-piston`` runs unless told
DEFAULT = "me-240-gasifier"


@dataclasses.dataclass(frozen=True)
class FreePistonPreset:
    """A free piston ready to run (:func:`enginelab.components.free_piston.simulate`): how it is
    computed, its parameters and its provenance."""

    name: str
    model: FreePistonModel
    params: FreePistonParams
    metadata: dict


def free_piston_preset(name: str) -> FreePistonPreset:
    """The named free piston with its shipped parameters; an unknown name raises ParameterError."""
    from ..components.free_piston import FreePistonModel, FreePistonParams

    data = file_data(name, KIND)
    return FreePistonPreset(name, FreePistonModel(), FreePistonParams.from_dict(data.get("parameters") or {}),
                            describe(name, KIND))

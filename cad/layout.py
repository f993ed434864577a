"""What the two parts of a drive are made from, resolved and checked before any CAD kernel
loads (numpy only): the gear, both parts' dimensions and the CS flank as built.

:func:`drive_layout` is where a design's part keys meet the solved flank, so every refusal
that depends on them (part dimensions that do not fit the gear, CS radii the flank cannot
reach) happens here, in well under a second.
"""

from __future__ import annotations

from dataclasses import dataclass

from strainwave.profiles import GearParams
from strainwave.profiles.flank import FlankFit

from .flank import CircularSplineFlank, circular_spline_flank
from .params import (CircularSplineDimensions, CircularSplineParams, FlexsplineDimensions,
                     FlexsplineParams)

__all__ = ["DriveLayout", "drive_layout"]


@dataclass(frozen=True)
class DriveLayout:
    """The gear, the resolved dimensions of both parts and the CS flank they are made of.

    ``circular_spline.tip_radius`` may be None (the design leaves it to the flank);
    ``flank.tip_radius`` is the radius the part has.
    """

    gear: GearParams
    flexspline: FlexsplineDimensions
    circular_spline: CircularSplineDimensions
    flank: CircularSplineFlank

    @property
    def band_width(self) -> float:
        """Axial length both parts share, from z = 0 (mm): where they can touch."""
        return min(self.flexspline.face_width, self.circular_spline.face_width)


def drive_layout(gear: GearParams, fit: FlankFit, flexspline: FlexsplineParams,
                 circular_spline: CircularSplineParams) -> DriveLayout:
    """Resolve both parts' dimensions for ``gear`` and make the CS flank from ``fit`` (moved
    by ``circular_spline.flank_offset``).

    Raises
    ------
    ParameterError
        Naming the ``flexspline.*`` or ``circular_spline.*`` key whose value does not fit.

    Examples
    --------
    >>> from strainwave.profiles import REFERENCE_GEAR
    >>> from strainwave.cad.flank import active_cs_flank
    >>> layout = drive_layout(REFERENCE_GEAR, active_cs_flank(REFERENCE_GEAR),
    ...                       FlexsplineParams(), CircularSplineParams())
    >>> round(layout.flank.tip_radius, 6), round(layout.flank.root_radius, 6)
    (25.559838, 25.987119)
    """
    fs_dims = flexspline.resolve(gear)
    cs_dims = circular_spline.resolve(gear, fs_dims)
    flank = circular_spline_flank(gear, fit, cs_dims, circular_spline.flank_offset)
    return DriveLayout(gear=gear, flexspline=fs_dims, circular_spline=cs_dims, flank=flank)

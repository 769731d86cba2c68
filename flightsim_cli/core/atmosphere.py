"""Atmospheres: air density (kg/m^3) as a function of geometric altitude above mean sea level (m).

The paper's model (section 4.1) holds density constant with altitude. An atmosphere is any callable
``density(altitude_msl_m) -> kg/m^3`` that works on floats and on numpy arrays, so a second one (the 1976
US Standard Atmosphere) slots in without touching the models or the integrator.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Protocol, TypeVar

import numpy as np

ArrayOrFloat = TypeVar("ArrayOrFloat", float, np.ndarray)


class Atmosphere(Protocol):
    """Density of the air (kg/m^3) at a geometric altitude above mean sea level (m)."""

    name: str

    def density_kgpm3(self, altitude_msl_m: ArrayOrFloat) -> ArrayOrFloat:
        """Density (kg/m^3) at ``altitude_msl_m`` (m); floats and numpy arrays alike."""
        ...


@dataclass(frozen=True)
class ConstantAtmosphere:
    """Density independent of altitude: the paper's assumption "density of fluid remains constant"."""

    density: float
    name: str = "constant"

    def density_kgpm3(self, altitude_msl_m: ArrayOrFloat) -> ArrayOrFloat:
        """``density`` (kg/m^3) at every altitude; keeps the shape of an array argument."""
        return altitude_msl_m * 0.0 + self.density

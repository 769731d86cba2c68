"""The unit spellings ``flightsim schema`` recognises, per kind of quantity (the loader accepts more).

The loader reads any unit pint knows and checks its dimension (:mod:`flightsim_cli.units`). A JSON Schema
can only match text, so the schema carries, for each kind, a regular expression of a number and one of the
unit *forms* below, built from the named groups of *spellings*: ``{length}/{time}`` is a speed written as
any length spelling over any time spelling (``ft/min``, ``km/h``). A spelling not listed here (``furlong``)
is run by the loader but marked by an editor; a listed one is accepted by the loader for its kind (tested
for every spelling and every form, ``tests/test_schema_agreement.py``). A new unit the loader learns
belongs here too, so that editors accept it.
"""

from __future__ import annotations

# Unit names as the loader reads them (pint's spellings), grouped by what they measure.
SPELLINGS: dict[str, tuple[str, ...]] = {
    "length": (
        *("m", "km", "cm", "mm", "meter", "meters", "metre", "metres", "kilometer", "kilometers", "kilometre"),
        *("kilometres", "ft", "foot", "feet", "kft", "in", "inch", "inches", "yd", "yard", "yards", "mi"),
        *("mile", "miles", "nmi", "NM", "nautical_mile", "nautical_miles"),  # not nm: refused (units.py)
    ),
    "time": (
        *("s", "sec", "second", "seconds", "ms", "us", "µs", "μs", "ns", "min", "minute", "minutes", "h", "hr"),
        *("hour", "hours", "d", "day", "days"),
    ),
    "mass": (
        *("kg", "g", "gram", "grams", "kilogram", "kilograms", "t", "tonne", "tonnes", "lb", "lbs", "pound"),
        *("pounds", "slug", "slugs", "oz"),
    ),
    "force": (
        *("N", "kN", "daN", "newton", "newtons", "kilonewton", "kilonewtons", "lbf", "pound_force", "kgf"),
        *("kilogram_force", "kip"),
    ),
    "speed": ("kt", "kts", "knot", "knots", "mph", "kph", "fps", "fpm"),
    "angle": ("rad", "radian", "radians", "deg", "degree", "degrees", "°", "mrad", "arcmin", "arcsec", "turn"),
    "area": ("acre", "ha", "hectare"),
    "acceleration": ("g0", "g_0"),
    "frequency": ("Hz", "hertz", "kHz"),
    "dimensionless": ("%", "percent"),
    "temperature_difference": ("K", "kelvin", "delta_degC", "delta_degF"),  # not degC: a temperature, refused
}

# kind (flightsim_cli.units.Kind) -> the forms its unit may take. In a form, {group} is any spelling of the
# group; "/" divides, "^N" is a power (written ^N, **N or as a superscript), "(" and ")" group, and {count} is
# a positive number without exponent (the 1000 of '2 kt / (1000 ft)'). Spaces are allowed between the parts.
FORMS: dict[str, tuple[str, ...]] = {
    "length": ("{length}",),
    "time": ("{time}",),
    "mass": ("{mass}",),
    "force": ("{force}",),
    "speed": ("{speed}", "{length}/{time}"),
    "angle": ("{angle}",),
    "angular_rate": ("{angle}/{time}",),
    "area": ("{area}", "{length}^2"),
    "density": ("{mass}/{length}^3",),
    "acceleration": ("{acceleration}", "{length}/{time}^2", "{speed}/{time}"),
    "force_rate": ("{force}/{time}",),
    "frequency": ("{frequency}", "/{time}", "1/{time}", "{time}^-1"),
    "dimensionless": ("{dimensionless}",),
    "lift_slope": ("/{angle}", "1/{angle}", "{angle}^-1"),
    "shear": ("/{time}", "1/{time}", "{time}^-1", "{speed}/{length}", "{speed}/({count}{length})"),
    "temperature_difference": ("{temperature_difference}",),
}

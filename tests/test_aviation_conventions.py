"""What pilots write: nautical miles without the nanometre trap, fpm, flight levels, winds from, CAS and Mach.

The expected values are worked here from their definitions and published tables, not from flightsim's
conversion functions: 1 NM = 1852 m, 1 ft = 0.3048 m, the 1976 standard's geopotential altitude (eq. 18),
its troposphere (T = 288.15 K - 6.5 K/km H) and the ISA table's pressure at 10,000 ft.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from pathlib import Path

import pytest

from flightsim_cli.scenario import load_scenario
from flightsim_cli.units import UnitError, parse_quantity
from flightsim_cli.yaml_source import InputFileError
from tests.conftest import MINIMAL_SCENARIO

WriteScenario = Callable[..., Path]
R0_M = 6_356_766.0  # the standard's effective Earth radius for eq. (18)
R_AIR = 8314.32 / 28.9644  # J/(kg K): the standard's R* / M0
FT = 0.3048
KT = 1852.0 / 3600.0
ISA = MINIMAL_SCENARIO + "world: {atmosphere: isa}\n"


def with_initial(text: str, **fields: str) -> str:
    """``text`` with its ``initial:`` lines replaced by ``fields`` (key: YAML value)."""
    head = text.split("initial:\n", maxsplit=1)[0]
    tail = text.split("initial:\n")[1].split("\n", 2)[2]  # after the altitude and speed lines
    lines = "".join(f"  {key}: {value}\n" for key, value in fields.items())
    return f"{head}initial:\n{lines}{tail}"


def errors(path: Path) -> list[str]:
    with pytest.raises(InputFileError) as caught:
        load_scenario(path)
    return str(caught.value).splitlines()


# --- units ---


@pytest.mark.parametrize(
    ("text", "kind", "si"),
    [
        ("10 NM", "length", 18_520.0),
        ("10 nmi", "length", 18_520.0),
        ("500 fpm", "speed", 500 * FT / 60),
        ("95 kts", "speed", 95 * KT),
        ("95 kt", "speed", 95 * KT),
        ("120 NM/h", "speed", 120 * KT),
        ("5.7 1/rad", "lift_slope", 5.7),  # the textbooks' spelling of a reciprocal unit (it said "two numbers")
        ("0.1 1/deg", "lift_slope", 0.1 * 180 / math.pi),
        ("0.01 1/s", "frequency", 0.01),
    ],
)
def test_aviation_spellings_are_read(text: str, kind: str, si: float) -> None:
    assert parse_quantity(text, kind) == pytest.approx(si, rel=1e-15)  # type: ignore[arg-type]


@pytest.mark.parametrize("text", ["10 nm", "3 nm/h", "2 nm * 1"])
def test_nm_is_refused_as_ambiguous(text: str) -> None:
    with pytest.raises(UnitError) as caught:
        parse_quantity(text, "length" if "/" not in text else "speed")
    assert str(caught.value) == (
        f"{text!r} is ambiguous: nm is a nanometre to pint and a nautical mile to pilots: write NM or nmi for "
        "nautical miles (nanometer for nanometres)"
    )


def test_nm_in_a_scenario_is_an_error_at_its_line(write_scenario: WriteScenario) -> None:
    path = write_scenario(MINIMAL_SCENARIO + "  east: 2 nm\n")
    assert errors(path) == [
        f"{path}:13: initial.east: '2 nm' is ambiguous: nm is a nanometre to pint and a nautical mile to pilots: "
        "write NM or nmi for nautical miles (nanometer for nanometres)"
    ]
    assert load_scenario(write_scenario(MINIMAL_SCENARIO + "  east: 2 NM\n")).initial.east_m == 3704.0


# --- flight levels ---


def flight_level_m(level: int) -> float:
    """Geometric altitude (m MSL) of a flight level: 100 ft of geopotential pressure altitude each (eq. 18)."""
    h = level * 100 * FT
    return R0_M * h / (R0_M - h)


def test_a_flight_level_is_its_pressure_altitude_above_the_ground(write_scenario: WriteScenario) -> None:
    at_sea_level = load_scenario(write_scenario(with_initial(ISA, altitude="FL100", speed="100 m/s")))
    assert at_sea_level.initial.height_m == pytest.approx(flight_level_m(100), rel=1e-14)
    assert flight_level_m(100) == pytest.approx(3049.46, abs=0.01)
    pressure = at_sea_level.world.atmosphere.state(at_sea_level.initial.height_m).pressure_pa
    assert float(pressure) == pytest.approx(69_681.7, rel=2e-6)  # the ISA table's pressure at 10,000 ft
    raised = ISA.replace("world: {atmosphere: isa}", "world: {atmosphere: isa, origin: {altitude: 500 m}}")
    above = load_scenario(write_scenario(with_initial(raised, altitude="FL050", speed="100 m/s"), "raised"))
    assert above.initial.height_m == pytest.approx(flight_level_m(50) - 500.0, rel=1e-14)


@pytest.mark.parametrize(
    ("value", "message"),
    [
        ("FL1000", "'FL1000' is not a flight level: write FL and up to three digits, e.g. 'FL100'"),
        ("FL 100", "'FL 100' is not a flight level: write FL and up to three digits, e.g. 'FL100'"),
        ("FL", "'FL' is not a flight level"),
        ("FL010", "FL010 is -695.185 m above the ground (world.origin.altitude): must be above it"),
    ],
)
def test_what_is_not_a_flight_level_here(write_scenario: WriteScenario, value: str, message: str) -> None:
    high = MINIMAL_SCENARIO.replace("initial:", "world: {origin: {altitude: 1000 m}}\ninitial:")
    path = write_scenario(with_initial(high, altitude=value, speed="50 m/s"))
    (line,) = errors(path)
    assert line.startswith(f"{path}:12: initial.altitude: {message}"), line


def test_an_altitude_hold_takes_a_flight_level(write_scenario: WriteScenario) -> None:
    text = with_initial(ISA, altitude="FL045", speed="60 m/s") + "controls:\n  hold: {pitch: {altitude: FL050}}\n"
    (hold,) = load_scenario(write_scenario(text)).holds
    assert hold.pitch.target == pytest.approx(flight_level_m(50), rel=1e-14)


# --- winds from a direction ---


@pytest.mark.parametrize(
    ("wind", "east", "north"),
    [
        ("{from: 270 deg, speed: 10 m/s}", 10.0, 0.0),  # a west wind blows towards the east
        ("{from: 0 deg, speed: 10 kt}", 0.0, -10 * KT),
        ("{from: 45 deg, speed: 2 m/s}", -math.sqrt(2.0), -math.sqrt(2.0)),
        ("{from: -90 deg, speed: 10 m/s}", 10.0, 0.0),  # -90 deg is 270 deg
    ],
)
def test_a_wind_from_a_direction_blows_the_other_way(
    write_scenario: WriteScenario, wind: str, east: float, north: float
) -> None:
    wind_ = load_scenario(write_scenario(MINIMAL_SCENARIO + f"world:\n  wind: {wind}\n")).world.wind
    assert (wind_.east_mps, wind_.north_mps) == pytest.approx((east, north), abs=1e-14)


def test_a_wind_is_given_one_way(write_scenario: WriteScenario) -> None:
    path = write_scenario(MINIMAL_SCENARIO + "world:\n  wind: {from: 270 deg, speed: 5 m/s, east: 3 m/s}\n")
    assert errors(path) == [
        f"{path}:14: world.wind.east: give the wind as east and north, or as from and speed, not both"
    ]


# --- calibrated airspeed and Mach ---


def test_an_initial_calibrated_airspeed_is_flown_as_its_true_airspeed(write_scenario: WriteScenario) -> None:
    s = load_scenario(write_scenario(with_initial(ISA, altitude="3000 ft", calibrated_airspeed="95 kt")))
    h = 3000 * FT * R0_M / (R0_M + 3000 * FT)  # geopotential
    temperature = 288.15 - 0.0065 * h
    density_ratio = (temperature / 288.15) ** (9.80665 / (0.0065 * R_AIR) - 1.0)
    equivalent = 95 * KT / math.sqrt(density_ratio)  # TAS of an equivalent airspeed: compressibility aside
    assert s.initial.speed_mps == pytest.approx(equivalent, rel=2e-3)
    assert s.initial.speed_mps / KT == pytest.approx(99.3, abs=0.1)


def test_an_initial_mach_number_is_flown_at_the_speed_of_sound_there(write_scenario: WriteScenario) -> None:
    s = load_scenario(write_scenario(with_initial(ISA, altitude="FL350", mach="0.78")))
    h = 35_000 * FT  # geopotential, a flight level's
    speed_of_sound = math.sqrt(1.4 * R_AIR * (288.15 - 0.0065 * h))
    assert s.initial.speed_mps == pytest.approx(0.78 * speed_of_sound, rel=1e-9)
    assert speed_of_sound / KT == pytest.approx(576.4, abs=0.1)  # the ISA table's at 35,000 ft


@pytest.mark.parametrize(
    ("scenario", "fields", "message"),
    [
        (MINIMAL_SCENARIO, {"altitude": "1000 m", "mach": "0.3"}, "12: initial.mach: needs world.atmosphere: isa"),
        (ISA, {"altitude": "1000 m", "speed": "50 m/s", "mach": "0.3"}, "13: initial.mach: give one of initial.speed"),
        (
            ISA,
            {"altitude": "1000 m"},
            "10: initial.speed: is required (or initial.calibrated_airspeed, or initial.mach)",
        ),
        (
            ISA,
            {"altitude": "1000 m", "calibrated_airspeed": "-3 kt"},
            "12: initial.calibrated_airspeed: must be greater than 0 m/s",
        ),
    ],
)
def test_one_initial_speed_in_an_atmosphere_that_converts_it(
    write_scenario: WriteScenario, scenario: str, fields: dict[str, str], message: str
) -> None:
    path = write_scenario(with_initial(scenario, **fields))
    (line,) = errors(path)
    assert line.startswith(f"{path}:{message}"), line


# --- headings ---


@pytest.mark.parametrize(
    ("heading", "radians"),
    [("-90 deg", 1.5 * math.pi), ("360 deg", 0.0), ("450 deg", 0.5 * math.pi), ("359 deg", math.radians(359))],
)
def test_headings_are_normalised_to_0_to_360_deg(write_scenario: WriteScenario, heading: str, radians: float) -> None:
    s = load_scenario(write_scenario(MINIMAL_SCENARIO + f"  heading: {heading}\n"))
    assert s.initial.heading_rad == pytest.approx(radians, abs=1e-15)
    assert 0.0 <= s.initial.heading_rad < 2.0 * math.pi


# --- a non-standard day: ISA + dT ---

G0 = 9.80665
LAPSE = 0.0065  # K/m', the troposphere's


def standard_troposphere(altitude_m: float) -> tuple[float, float]:
    """Temperature (K) and pressure (Pa) of the 1976 standard's troposphere at a geometric altitude (m)."""
    h = R0_M * altitude_m / (R0_M + altitude_m)
    temperature = 288.15 - LAPSE * h
    return temperature, 101_325.0 * (temperature / 288.15) ** (G0 / (LAPSE * R_AIR))


def test_a_standard_day_is_the_standard_atmosphere_bit_for_bit() -> None:
    from flightsim_cli.core.atmosphere import deviated_state, state_scalar

    for altitude in (-1000.0, 0.0, 914.4, 11_000.0, 25_000.0, 80_000.0):
        assert deviated_state(altitude, 0.0) == state_scalar(altitude)


@pytest.mark.parametrize("deviation", [-20.0, 15.0, 30.0])
def test_isa_plus_dt_is_warmer_at_the_standard_pressure(deviation: float) -> None:
    from flightsim_cli.core.atmosphere import deviated_state

    temperature, pressure = standard_troposphere(2000.0)
    t, p, rho, a = deviated_state(2000.0, deviation)
    assert (t, p) == pytest.approx((temperature + deviation, pressure), rel=1e-12)
    assert rho == pytest.approx(pressure / (R_AIR * (temperature + deviation)), rel=1e-12)
    assert a == pytest.approx(math.sqrt(1.4 * R_AIR * (temperature + deviation)), rel=1e-12)


def with_world(world: str, **initial: str) -> str:
    return with_initial(MINIMAL_SCENARIO.replace("initial:", f"world: {world}\ninitial:"), **initial)


def test_a_scenario_flies_the_warm_days_density(write_scenario: WriteScenario) -> None:
    """The logged density of a flight in ISA + 20 K is p / (R (T + 20 K)) at each logged altitude."""
    from flightsim_cli.runner import simulate_scenario

    text = with_world("{atmosphere: isa, temperature_deviation: 20 K}", altitude="1000 m", speed="50 m/s")
    s = load_scenario(write_scenario(text))
    assert s.world.atmosphere.temperature_deviation_k == 20.0
    trajectory = simulate_scenario(s).trajectory
    for altitude, density in zip(trajectory["altitude_m"][::50], trajectory["density_kgpm3"][::50], strict=True):
        temperature, pressure = standard_troposphere(float(altitude))
        assert density == pytest.approx(pressure / (R_AIR * (temperature + 20.0)), rel=1e-12)


def test_cas_and_mach_convert_through_the_warm_day(write_scenario: WriteScenario) -> None:
    warm = "{atmosphere: isa, temperature_deviation: 25 delta_degC}"
    cas = load_scenario(write_scenario(with_world(warm, altitude="3000 ft", calibrated_airspeed="95 kt"), "cas"))
    standard = load_scenario(
        write_scenario(with_world("{atmosphere: isa}", altitude="3000 ft", calibrated_airspeed="95 kt"), "std")
    )
    temperature, _ = standard_troposphere(3000 * FT)
    ratio = math.sqrt((temperature + 25.0) / temperature)  # TAS ~ 1/sqrt(rho) at the same pressure
    assert cas.initial.speed_mps / standard.initial.speed_mps == pytest.approx(ratio, rel=1e-3)
    mach = load_scenario(write_scenario(with_world(warm, altitude="FL100", mach="0.3"), "mach"))
    h = 10_000 * FT
    assert mach.initial.speed_mps == pytest.approx(0.3 * math.sqrt(1.4 * R_AIR * (288.15 - LAPSE * h + 25.0)), rel=1e-9)


@pytest.mark.parametrize(
    ("world", "message"),
    [
        ("{atmosphere: isa, temperature_deviation: 15 degC}", "'15 degC' is not a temperature difference"),
        ("{atmosphere: isa, temperature_deviation: 120 K}", "must be at most 80 K"),
        ("{temperature_deviation: 15 K}", "is for atmosphere: isa (a constant density has no temperature)"),
    ],
)
def test_what_is_not_a_temperature_deviation(write_scenario: WriteScenario, world: str, message: str) -> None:
    path = write_scenario(with_world(world, altitude="1000 m", speed="50 m/s"))
    (line,) = errors(path)
    assert line.startswith(f"{path}:10: world.temperature_deviation: {message}"), line

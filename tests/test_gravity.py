"""Gravity models against closed forms and independent data, and the models flying in them.

Normal gravity is checked against the numbers WGS 84 publishes (NIMA TR8350.2, 3rd ed., tables 3.3 and 3.4), a
value at 45 deg printed by a U.S. regulation (40 CFR 1065.630, from GRS 80's series), the free-air gradient and
the inverse-square law, and JSBSim's own gravity. Expected values are written out here with ``math``, never
taken from the module under test.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from flightsim_cli.core.channels import Channel, InputChannels
from flightsim_cli.core.gravity import (
    NORMAL_GRAVITY_TOP_M,
    WGS84,
    ArrayOrFloat,
    ConstantGravity,
    LevelEllipsoid,
    NormalGravity,
    surface_normal_gravity_mps2,
)
from flightsim_cli.core.integrators import INTEGRATORS
from flightsim_cli.core.paper_model import PaperModel
from flightsim_cli.core.point_mass_model import PointMassModel, trim
from flightsim_cli.core.simulation import simulate
from flightsim_cli.core.vehicle import (
    GRAVITY_CONSTANT,
    Aircraft,
    InitialState,
    LiftDragPolar,
    UnknownWorldError,
    World,
    air_constants,
)
from flightsim_cli.mcap_log import read_log
from tests.conftest import MINIMAL_SCENARIO, describe, invoke

# WGS 84 (NIMA TR8350.2, 3rd ed.): defining parameters (table 3.1) and published derived constants (3.3, 3.4)
A = 6378137.0  # m, semi-major axis a (table 3.1)
F = 1.0 / 298.257223563  # flattening f (table 3.1)
M = 0.00344978650684  # m = omega^2 a^2 b / GM (table 3.4)
GAMMA_E = 9.7803253359  # m/s^2, normal gravity at the equator (table 3.4)
GAMMA_P = 9.8321849378  # m/s^2, normal gravity at the poles (table 3.4)
B = 6356752.3142  # m, semi-minor axis b (table 3.3)
E2 = 6.69437999014e-3  # first eccentricity squared (table 3.3)
K = 0.00193185265241  # Somigliana's constant k (table 3.4)

# GRS 80 (H. Moritz, "Geodetic Reference System 1980", Journal of Geodesy 74, 2000, pp. 128-133)
GRS80 = LevelEllipsoid(
    name="grs80",
    semi_major_axis_m=6378137.0,  # m, a (defining)
    flattening=1.0 / 298.257222101,  # f (derived)
    equatorial_gravity_mps2=9.7803267715,  # m/s^2, gamma_e
    polar_gravity_mps2=9.8321863685,  # m/s^2, gamma_p
    m=0.00344978600308,  # omega^2 a^2 b / GM
)
GRS80_AT_45_DEG = 9.8061992026  # m/s^2, 40 CFR 1065.630(b), the worked example at 45 deg (GRS 80's series)


# The module derives k from eq. (4-2); the published k is 6e-12 above it (the rounding of gamma_e and gamma_p),
# which moves g by 3e-12 of itself: comparisons with somigliana() allow 1e-11.
SOMIGLIANA_REL = 1e-11


def somigliana(latitude_deg: float) -> float:
    """TR8350.2 eq. (4-1) with the published k and e^2, written out."""
    s2 = math.sin(math.radians(latitude_deg)) ** 2
    return GAMMA_E * (1.0 + K * s2) / math.sqrt(1.0 - E2 * s2)


# --- the constants and the closed formula ------------------------------------------------------------------


def test_derived_constants_are_the_published_ones() -> None:
    assert WGS84.semi_minor_axis_m == pytest.approx(B, abs=1e-4)  # b is printed to 0.1 mm
    assert WGS84.eccentricity_squared == pytest.approx(E2, abs=1e-14)  # printed to 14 decimals
    # k from eq. (4-2) with gamma_e and gamma_p as printed (to 1e-10 m/s^2): their rounding leaves 1e-11 in k
    assert WGS84.somigliana_k == pytest.approx(K, abs=1e-11)
    assert (WGS84.semi_major_axis_m, WGS84.flattening, WGS84.m) == (A, F, M)


@pytest.mark.parametrize(("latitude_deg", "expected"), [(0.0, GAMMA_E), (90.0, GAMMA_P), (-90.0, GAMMA_P)])
def test_equator_and_poles_are_wgs84s_values(latitude_deg: float, expected: float) -> None:
    assert surface_normal_gravity_mps2(math.radians(latitude_deg)) == pytest.approx(expected, abs=1e-10)
    assert NormalGravity(latitude_deg).gravity_mps2(0.0) == pytest.approx(expected, abs=1e-10)


@pytest.mark.parametrize("latitude_deg", [-75.0, -30.0, 10.0, 45.0, 64.13, 89.0])
def test_somiglianas_formula_with_the_published_k(latitude_deg: float) -> None:
    # the module derives k and e^2 from a, f, gamma_e, gamma_p; the published k differs by 6e-12 (above)
    assert NormalGravity(latitude_deg).gravity_mps2(0.0) == pytest.approx(somigliana(latitude_deg), abs=1e-10)


def test_45_degrees_against_a_published_value() -> None:
    # The same closed formula with GRS 80's constants gives the regulation's printed figure (10 decimals, from
    # a series in sin^2 to sin^8 whose rounded coefficients differ from the closed formula by 2e-10 m/s^2).
    assert NormalGravity(45.0, GRS80, "grs80").gravity_mps2(0.0) == pytest.approx(GRS80_AT_45_DEG, abs=1e-9)
    # WGS 84's normal gravity lies below GRS 80's by the difference of their published values, -1.4356e-6 m/s^2
    # at the equator and -1.4307e-6 at the poles; at 45 deg, half-way in sin^2, by their mean.
    shift = 0.5 * ((GAMMA_E - GRS80.equatorial_gravity_mps2) + (GAMMA_P - GRS80.polar_gravity_mps2))
    assert NormalGravity(45.0).gravity_mps2(0.0) - GRS80_AT_45_DEG == pytest.approx(shift, abs=3e-9)


# --- the height formula (eq. 4-3) ---------------------------------------------------------------------------


@pytest.mark.parametrize("latitude_deg", [0.0, 45.0, 90.0])
def test_free_air_gradient_near_the_surface(latitude_deg: float) -> None:
    gravity = NormalGravity(latitude_deg)
    gradient = (gravity.gravity_mps2(10.0) - gravity.gravity_mps2(-10.0)) / 20.0
    # 0.3086 mGal/m (Heiskanen & Moritz, Physical Geodesy, 1967, sec. 2-14); it varies with latitude by 0.1%
    assert -gradient == pytest.approx(3.086e-6, rel=1e-3)


@pytest.mark.parametrize("latitude_deg", [0.0, 30.0, 45.0, 90.0])
@pytest.mark.parametrize("height_m", [100.0, 1000.0, 5000.0, 12000.0, 40000.0])
def test_the_decrease_is_the_inverse_square_law_to_its_order(latitude_deg: float, height_m: float) -> None:
    """g(h)/g(0) = (a/(a+h))^2 - 2 (h/a)(f + m - 2 f sin^2 phi) + O((h/a)^3).

    The first-order term is the ellipsoid's and the rotation's correction to the sphere's 2 h/a (0.3% to 0.7%
    of it); the second-order term 3 (h/a)^2 is the sphere's exactly; what is left is the sphere's -4 (h/a)^3.
    """
    gravity = NormalGravity(latitude_deg)
    x = height_m / A
    ratio = gravity.gravity_mps2(height_m) / gravity.gravity_mps2(0.0)
    correction = -2.0 * x * (F + M - 2.0 * F * math.sin(math.radians(latitude_deg)) ** 2)
    assert abs(ratio - (1.0 / (1.0 + x) ** 2 + correction)) <= 4.0 * x**3 * (1.0 + 1e-6) + 1e-15
    assert abs(ratio - 1.0 / (1.0 + x) ** 2) <= 2.0 * x * (F + M) + 4.0 * x**3  # the sphere, to first order


def test_float_and_array_paths_agree() -> None:
    altitudes = np.linspace(-500.0, 30000.0, 41)
    for gravity in (NormalGravity(64.13), NormalGravity(-33.9), ConstantGravity(9.7)):
        array = gravity.gravity_mps2(altitudes)
        assert isinstance(array, np.ndarray)
        assert array.shape == altitudes.shape
        assert array.tolist() == [gravity.gravity_mps2(float(h)) for h in altitudes]
    latitudes = np.radians(np.linspace(-90.0, 90.0, 19))
    surface = surface_normal_gravity_mps2(latitudes)
    assert surface == pytest.approx([surface_normal_gravity_mps2(float(lat)) for lat in latitudes], rel=1e-15)


def test_constant_gravity_is_the_default_standard_gravity() -> None:
    assert World().gravity == ConstantGravity(9.80665)
    assert ConstantGravity().gravity_mps2(12345.0) == 9.80665
    assert ConstantGravity(3.71).gravity_mps2(np.zeros((2, 3))).tolist() == [[3.71] * 3] * 2
    assert (ConstantGravity().name, NormalGravity(0.0).name) == ("constant", "wgs84")


# --- JSBSim's gravity (independent: J2 gravitation and the rotating Earth) ----------------------------------


def jsbsim_effective_gravity_mps2(latitude_deg: float, altitude_ft: float, output_dir: Path) -> tuple[float, float]:
    """JSBSim's effective g (m/s^2) at a geodetic latitude and altitude, and its altitude above sea level (m)."""
    from flightsim_cli.validation.jsbsim_flight import gravity_here_mps2, new_fdm, quiet_jsbsim

    with quiet_jsbsim():
        fdm = new_fdm("c172p", output_dir)
        fdm["ic/lat-geod-deg"] = latitude_deg
        fdm["ic/long-gc-deg"] = 0.0
        fdm["ic/h-sl-ft"] = altitude_ft
        fdm["ic/vt-kts"] = 100.0
        assert fdm.run_ic()
        return gravity_here_mps2(fdm), fdm["position/h-sl-ft"] * 0.3048


@pytest.mark.parametrize("latitude_deg", [0.0, 30.0, 45.0, 64.13, 89.0])
def test_normal_gravity_is_jsbsims_effective_gravity(latitude_deg: float, tmp_path: Path) -> None:
    gravity = NormalGravity(latitude_deg)
    ours, theirs = [], []
    for altitude_ft in (0.0, 3000.0, 30000.0):
        g, altitude_m = jsbsim_effective_gravity_mps2(latitude_deg, altitude_ft, tmp_path)
        ours.append(gravity.gravity_mps2(altitude_m))
        theirs.append(g)
    # JSBSim's gravitation has J2 only (the normal field's J4... add 1.2e-4 m/s^2 at the poles) and the
    # effective gravity of flightsim_cli.validation keeps the vertical centrifugal part only: 1.5e-4 m/s^2,
    # 0.0015% of g.
    assert ours == pytest.approx(theirs, abs=1.5e-4)
    # How it falls with altitude agrees far closer: 0.028 m/s^2 over 30000 ft, to 2e-6 m/s^2.
    assert ours[2] - ours[0] == pytest.approx(theirs[2] - theirs[0], abs=2e-6)
    assert ours[1] - ours[0] == pytest.approx(theirs[1] - theirs[0], abs=2e-6)


# --- the models fly in it -----------------------------------------------------------------------------------

PLANE = Aircraft(
    "test",
    mass_kg=1000.0,
    wing_area_m2=16.0,
    lift_coefficient=0.0,  # no lift and no drag: a free fall, whatever the speed
    drag_coefficient=0.0,
    frontal_area_m2=2.0,
    polar=LiftDragPolar.from_zero_lift_angle(5.0, math.radians(-3.0), 1.5, 0.03, 0.05),
)
LATITUDE_DEG = 45.0
GROUND_M = 500.0  # m above mean sea level
WGS84_WORLD = World(NormalGravity(LATITUDE_DEG), ground_altitude_m=GROUND_M)


def quiet(thrust_n: float = 0.0, pitch_rad: float = 0.0) -> InputChannels:
    return InputChannels(Channel.constant(thrust_n), Channel.constant(pitch_rad), Channel.constant(0.0))


def fall_speed_squared(start_msl_m: float, msl_m: np.ndarray) -> np.ndarray:
    """v^2 = 2 int g dh from a fall at rest at ``start_msl_m``: eq. (4-3) integrated in closed form."""
    gamma = somigliana(LATITUDE_DEG)
    c1 = 2.0 / A * (1.0 + F + M - 2.0 * F * math.sin(math.radians(LATITUDE_DEG)) ** 2)
    c2 = 3.0 / A**2

    def potential(h: np.ndarray | float) -> np.ndarray | float:
        return gamma * (h - c1 * h**2 / 2.0 + c2 * h**3 / 3.0)

    return 2.0 * (potential(start_msl_m) - potential(msl_m))


@pytest.mark.parametrize("which", ["paper", "point-mass"])
def test_a_free_fall_accelerates_at_g_of_the_altitude(which: str) -> None:
    model = (
        PaperModel(PLANE, WGS84_WORLD) if which == "paper" else PointMassModel(PLANE, WGS84_WORLD, aerodynamics="fixed")
    )
    start = InitialState(height_m=12000.0, speed_mps=0.0)
    flight = simulate(model, quiet(), start, 40.0, 0.01, INTEGRATORS["rk4"], 10).trajectory
    msl = GROUND_M + flight["altitude_m"]
    g = np.array([somigliana(LATITUDE_DEG) * (1.0 - 2.0 / A * (1.0 + M) * h + 3.0 * h * h / A**2) for h in msl])
    assert flight["accel_up_mps2"] == pytest.approx(-g, rel=SOMIGLIANA_REL)  # at 45 deg, f - 2 f sin^2 = 0
    assert flight["weight_n"] == pytest.approx(PLANE.mass_kg * g, rel=SOMIGLIANA_REL)
    assert flight["accel_east_mps2"] == pytest.approx(0.0, abs=1e-12)
    # energy: v^2 = 2 int g dh (RK4 at 0.01 s keeps it to 5e-11 here); a constant g(start) would be 0.12% off
    v2 = flight["velocity_up_mps"] ** 2
    assert v2[1:] == pytest.approx(fall_speed_squared(GROUND_M + 12000.0, msl)[1:], rel=1e-9)
    assert g[-1] - g[0] == pytest.approx(0.024, abs=0.001)  # fell from 12.5 km to 4.7 km MSL: 3.086e-6 per metre


def test_a_point_mass_trimmed_where_g_is_lower_holds_its_altitude() -> None:
    model = PointMassModel(PLANE, WGS84_WORLD)
    height = 9000.0
    steady = trim(model, 80.0, height)
    msl = GROUND_M + height
    g_there = somigliana(LATITUDE_DEG) * (1.0 - 2.0 / A * (1.0 + M) * msl + 3.0 * msl**2 / A**2)
    # the trim balances m g(h): the same as in a world of that constant g
    same = trim(PointMassModel(PLANE, World(ConstantGravity(g_there), ground_altitude_m=GROUND_M)), 80.0, height)
    assert steady.pitch_rad == pytest.approx(same.pitch_rad, rel=1e-9)
    assert steady.thrust_n == pytest.approx(same.thrust_n, rel=1e-9)
    level = quiet(steady.thrust_n, steady.pitch_rad)
    flight = simulate(model, level, InitialState(height_m=height, speed_mps=80.0), 60.0, 0.01, INTEGRATORS["rk4"], 100)
    assert flight.trajectory["altitude_m"] == pytest.approx(height, abs=1e-6)
    assert flight.trajectory["weight_n"] == pytest.approx(PLANE.mass_kg * g_there, rel=SOMIGLIANA_REL)
    # the standard-gravity trim does not hold there: it lifts for 9.80665 m/s^2, 0.3% more than g(h), and climbs
    standard = trim(PointMassModel(PLANE, World(ground_altitude_m=GROUND_M)), 80.0, height)
    drifting = simulate(
        model,
        quiet(standard.thrust_n, standard.pitch_rad),
        InitialState(height_m=height, speed_mps=80.0),
        60.0,
        0.01,
        INTEGRATORS["rk4"],
        100,
    )
    assert drifting.trajectory["altitude_m"][-1] - height > 0.1


@pytest.mark.parametrize("which", ["paper", "point-mass"])
def test_a_constant_gravity_is_bound_as_a_number(which: str) -> None:
    world = World(ConstantGravity(3.71))
    assert air_constants(world).gravity == GRAVITY_CONSTANT
    assert air_constants(world).g_mps2 == 3.71
    model = PaperModel(PLANE, world) if which == "paper" else PointMassModel(PLANE, world)
    result = simulate(model, quiet(), InitialState(height_m=2000.0), 5.0, 0.01, INTEGRATORS["rk4"], 10)
    assert np.all(result.trajectory["weight_n"] == PLANE.mass_kg * 3.71)


class PlanetGravity:
    """A gravity of the protocol that the flight equations do not know (they fly the core's own kinds)."""

    name = "planet"

    def gravity_mps2(self, altitude_msl_m: ArrayOrFloat) -> ArrayOrFloat:
        return altitude_msl_m * 0.0 + 3.71


def test_a_gravity_the_equations_do_not_know_is_refused_not_flown_as_another() -> None:
    with pytest.raises(UnknownWorldError, match="PlanetGravity"):
        PaperModel(PLANE, World(PlanetGravity())).prepare(0.0)  # type: ignore[arg-type]


# --- a scenario ----------------------------------------------------------------------------------------------


def test_a_wgs84_scenario_runs_and_logs_m_g_of_h(tmp_path: Path) -> None:
    text = MINIMAL_SCENARIO + "world:\n  gravity: wgs84\n  origin: {latitude_deg: 64.13, altitude: 2000 ft}\n"
    scenario = tmp_path / "wgs84.yaml"
    text = text.replace("altitude: 1000 m", "altitude: 3000 m").replace("speed: 50 m/s", "speed: 30 m/s")
    scenario.write_text(text, encoding="utf-8")
    result = invoke("run", scenario, "-o", tmp_path, "--no-plot")
    assert result.exit_code == 0, describe(result)
    flight = read_log(tmp_path / "minimal.mcap").trajectory
    assert flight["altitude_m"][-1] < 3000.0 - 100.0  # too slow to fly: it sinks, and g grows
    msl = 2000.0 * 0.3048 + flight["altitude_m"]
    s2 = math.sin(math.radians(64.13)) ** 2
    g = somigliana(64.13) * (1.0 - 2.0 / A * (1.0 + F + M - 2.0 * F * s2) * msl + 3.0 * msl**2 / A**2)
    assert flight["weight_n"] == pytest.approx(1000.0 * g, rel=SOMIGLIANA_REL)
    assert len(set(flight["weight_n"].tolist())) == len(flight)  # m g(h), not a constant


# --- the series' top ---------------------------------------------------------------------------------------


def test_normal_gravity_ends_at_its_top_instead_of_growing_again() -> None:
    """The series is the decrease up to 100 km, NaN above: far above, it would grow again (its minimum at a/3)."""
    gravity = NormalGravity(45.0)
    gamma, c1, c2 = gravity.coefficients
    at_top = gamma * (1.0 - c1 * NORMAL_GRAVITY_TOP_M + c2 * NORMAL_GRAVITY_TOP_M**2)
    assert NORMAL_GRAVITY_TOP_M == 100_000.0
    assert gravity.gravity_mps2(NORMAL_GRAVITY_TOP_M) == at_top
    assert math.isnan(gravity.gravity_mps2(math.nextafter(NORMAL_GRAVITY_TOP_M, math.inf)))
    assert c1 / (2.0 * c2) == pytest.approx(A / 3.0, rel=0.01)  # where the series would turn: 2,126 km
    heights = np.array([[0.0, NORMAL_GRAVITY_TOP_M], [NORMAL_GRAVITY_TOP_M + 1.0, 3.0e6]])
    values = gravity.gravity_mps2(heights)
    assert values[0].tolist() == [gamma, at_top]
    assert np.isnan(values[1]).all()


def _climb_out(tmp_path: Path, world: str, altitude: str) -> Path:
    """A climb at 300 m/s from ``altitude``, nearly without air (constant) or in the standard atmosphere."""
    text = MINIMAL_SCENARIO.replace("altitude: 1000 m", f"altitude: {altitude}\n  vertical_speed: 300 m/s")
    path = tmp_path / "climb-out.yaml"
    path.write_text(text.replace("duration: 10 s", "duration: 60 s") + world, encoding="utf-8")
    return path


@pytest.mark.parametrize(
    ("world", "altitude", "edge"),
    [
        ("world:\n  gravity: wgs84\n  density: 1e-15 kg/m^3\n", "99900 m", "of WGS 84 normal gravity's series (100 km"),
        ("world:\n  atmosphere: isa\n", "85800 m", "of the standard atmosphere (86 km"),
    ],
)
def test_a_flight_that_climbs_past_a_models_top_diverges_naming_it(
    tmp_path: Path, world: str, altitude: str, edge: str
) -> None:
    result = invoke("run", _climb_out(tmp_path, world, altitude), "-o", tmp_path / "out", "--no-plot")
    assert result.exit_code == 1, describe(result)
    message = result.stderr.strip()
    assert "the simulation diverged at t = " in message
    assert f"m from the top {edge} MSL), beyond which it is not defined; no output written" in message
    began = float(message.split("the step began at ")[1].split(" m above mean sea level")[0])
    top = 100_000.0 if "gravity" in edge else 86_000.0
    assert top - 2.0 * 0.01 * 301.0 < began < top  # within a step's reach below the top
    assert not (tmp_path / "out").exists()


def test_a_divergence_far_from_any_top_names_no_edge(tmp_path: Path) -> None:
    text = MINIMAL_SCENARIO.replace("speed: 50 m/s", "speed: 50 m/s\n  thrust: 1e300 N") + "world:\n  gravity: wgs84\n"
    path = tmp_path / "thrust.yaml"
    path.write_text(text, encoding="utf-8")
    result = invoke("run", path, "-o", tmp_path / "out", "--no-plot")
    assert result.exit_code == 1, describe(result)
    assert "the simulation diverged at t = " in result.stderr
    assert "the step began" not in result.stderr


@pytest.mark.parametrize(
    ("origin", "altitude", "line", "field", "shown"),
    [
        ("", "100.5 km", 11, "initial.altitude", "100500 m MSL"),
        ("  origin: {altitude: 60 km}\n", "41 km", 11, "initial.altitude", "101000 m MSL"),
        ("  origin: {altitude: 101 km}\n", "1 km", 16, "world.origin.altitude", "101000 m"),
    ],
)
def test_a_flight_starting_above_normal_gravitys_top_is_refused(
    tmp_path: Path, origin: str, altitude: str, line: int, field: str, shown: str
) -> None:
    text = MINIMAL_SCENARIO.replace("altitude: 1000 m", f"altitude: {altitude}")
    path = tmp_path / "high.yaml"
    path.write_text(text + "world:\n  gravity: wgs84\n  density: 1e-9 kg/m^3\n" + origin, encoding="utf-8")
    result = invoke("check", path)
    assert result.exit_code == 2, describe(result)
    top = "the top of WGS 84 normal gravity's series (100 km MSL)"
    assert result.stderr.strip() == f"{path}:{line}: {field}: is above {top}: {shown}"


def test_holds_that_read_the_standard_air_data_end_a_constant_air_flight_at_its_top() -> None:
    """validate's paper models fly a constant density under holds of a calibrated airspeed, which read the
    standard atmosphere: a flight that diverged climbing out of it named no edge."""
    from flightsim_cli.core.atmosphere import ConstantAtmosphere
    from flightsim_cli.core.simulation import edge_note

    air = air_constants(World(atmosphere=ConstantAtmosphere(1.0)))
    start = (0.0, 0.0, 85_999.0, 0.0, 40.0, 30.0)  # 1 m below the top; the step's reach 2 dt |v| + 1 m = 2 m
    assert edge_note(air, start, 0.01) == ""
    note = edge_note(air, start, 0.01, standard_air_data=True)
    assert note == (
        "the step began at 85999 m above mean sea level, 1 m from the top of the standard atmosphere, whose air "
        "data the holds read (86 km MSL), beyond which it is not defined"
    )
    assert edge_note(air, (0.0, 0.0, 85_997.5, 0.0, 40.0, 30.0), 0.01, standard_air_data=True) == ""  # 2.5 m

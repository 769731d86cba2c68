"""The shipped Foxglove layout: what `flightsim layout` prints, in the app's file format, naming what logs hold."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

from click.testing import CliRunner
from mcap.reader import make_reader

from flightsim_cli.cli import main
from flightsim_cli.foxglove_layout import PLOTS
from flightsim_cli.mcap_log import AIRCRAFT_FRAME, EVENTS_TOPIC, GPS_TOPIC, LOGGED_COLUMNS, STATE_TOPIC, TF_TOPIC
from tests.conftest import SCENARIOS, foxglove_decode

SHIPPED = Path(__file__).resolve().parents[1] / "foxglove-layouts" / "flightsim.json"


def printed() -> str:
    result = CliRunner().invoke(main, ["layout"])
    assert result.exit_code == 0, result.output
    return result.output


def leaves(node: Any) -> list[str]:
    """The panel ids of a mosaic tree, left to right; every split checked on the way."""
    if isinstance(node, str):
        return [node]
    assert set(node) == {"first", "second", "direction", "splitPercentage"}
    assert node["direction"] in ("row", "column")
    assert 0.0 < node["splitPercentage"] < 100.0
    return leaves(node["first"]) + leaves(node["second"])


def test_the_shipped_file_is_what_flightsim_layout_prints() -> None:
    assert SHIPPED.read_text(encoding="utf-8") == printed()


def test_the_layout_is_a_foxglove_app_layout_file() -> None:
    layout = json.loads(printed())
    assert set(layout) == {"configById", "globalVariables", "userNodes", "playbackConfig", "layout"}
    ids = leaves(layout["layout"])
    assert sorted(ids) == sorted(layout["configById"])  # every panel placed once
    kinds = [panel_id.split("!")[0] for panel_id in ids]
    assert kinds == ["3D", "map", "Plot", "Plot", "Plot", "Plot", "RosOut"]


def test_the_panels_follow_the_aircraft_and_plot_fields_the_state_channel_has() -> None:
    configs = json.loads(printed())["configById"]
    fields = {column.logged_name for column in LOGGED_COLUMNS}
    assert configs["3D!0"]["followTf"] == AIRCRAFT_FRAME
    assert configs["map!1"]["followTopic"] == GPS_TOPIC
    assert configs["RosOut!6"]["topicToRender"] == EVENTS_TOPIC
    plotted = [
        path["value"] for panel_id, config in configs.items() if panel_id.startswith("Plot") for path in config["paths"]
    ]
    assert plotted == [f"{STATE_TOPIC}.{field}" for fields_ in PLOTS.values() for field in fields_]
    assert {value.split(".", 1)[1] for value in plotted} <= fields


def test_a_log_holds_every_topic_field_and_frame_the_layout_names() -> None:
    log = SCENARIOS / "baselines" / "climb.mcap"
    with log.open("rb") as stream:
        topics = {channel.topic for channel in make_reader(stream).get_summary().channels.values()}
    assert {STATE_TOPIC, TF_TOPIC, GPS_TOPIC, EVENTS_TOPIC} <= topics
    decoded = foxglove_decode(log)
    state = decoded[STATE_TOPIC][0]
    assert {field for fields in PLOTS.values() for field in fields} <= set(state)
    assert {message["child_frame_id"] for message in decoded[TF_TOPIC]} == {AIRCRAFT_FRAME}

"""The Foxglove layout for flightsim's logs: 3D, Map, Plots and the events, built with the Foxglove SDK.

``flightsim layout`` prints it; the repository ships it as ``foxglove-layouts/flightsim.json`` (a test keeps the
two equal). In Foxglove: *Layouts* -> *Import from file*, then open a log. It holds:

* a **3D** panel in the ``world`` frame, following the ``aircraft`` frame of ``/tf`` (its pose: position and
  attitude);
* a **Map** on ``/gps``, following the aircraft;
* **Plots** of :data:`PLOTS`: fields of ``/aircraft/state`` (the log's names: angles in degrees);
* a **Log** panel of ``/events`` (the script's commands, the end of the run).

The panels are built with the SDK's own layout classes (``foxglove.layouts``), so their configs are the ones
Foxglove reads; the file arranges them as the app's own layout files do (:func:`app_layout`). Only topic and
field names are flightsim's (:mod:`flightsim_cli.mcap_log`).
"""

from __future__ import annotations

import json
from typing import Any

from flightsim_cli.mcap_log import AIRCRAFT_FRAME, EVENTS_TOPIC, GPS_TOPIC, STATE_TOPIC, WORLD_FRAME

# Plot title -> fields of the state channel drawn in it (the log's names, see mcap_log.LOGGED_COLUMNS)
PLOTS: dict[str, tuple[str, ...]] = {
    "Altitude (m)": ("altitude_m",),
    "Speeds (m/s)": ("airspeed_mps", "ground_speed_mps", "velocity_up_mps"),
    "Forces (N)": ("thrust_n", "lift_n", "drag_n", "weight_n"),
    "Attitude (deg)": ("pitch_deg", "bank_deg", "heading_deg", "flight_path_deg"),
}


def plot_path(field: str) -> str:
    """The message path of a field of the state channel, as Foxglove's Plot panel writes it."""
    return f"{STATE_TOPIC}.{field}"


def layout() -> Any:  # a foxglove.layouts.Layout: the SDK is imported only for this
    """The layout: the 3D panel and the map side by side above the plots (two by two), the events beside them."""
    from foxglove import layouts as fl  # noqa: PLC0415 - the SDK's layouts only when a layout is asked for

    three_d = fl.ThreeDeePanel(
        title="Aircraft",
        config=fl.ThreeDeeConfig(follow_tf=AIRCRAFT_FRAME, follow_mode="follow-pose", fixed_frame=WORLD_FRAME),
    )
    track = fl.MapPanel(title="Track", config=fl.MapConfig(follow_topic=GPS_TOPIC, layer="map"))
    plots = [
        fl.PlotPanel(
            title=title,
            config=fl.PlotConfig(
                paths=[fl.PlotSeries(value=plot_path(field), label=field, enabled=True) for field in fields],
                show_legend=True,
            ),
        )
        for title, fields in PLOTS.items()
    ]
    events = fl.LogPanel(title="Events", config=fl.LogConfig(topic_to_render=EVENTS_TOPIC))

    def row(*panels: Any, proportions: tuple[float, ...] | None = None) -> Any:
        shares = proportions or (1.0,) * len(panels)
        items = [fl.SplitItem(proportion=share, content=panel) for share, panel in zip(shares, panels, strict=True)]
        return fl.SplitContainer(direction="row", items=items)

    def column(*parts: Any) -> Any:
        return fl.SplitContainer(direction="column", items=[fl.SplitItem(proportion=1.0, content=p) for p in parts])

    grid = column(row(*plots[:2]), row(*plots[2:]))
    content = column(row(three_d, track), row(grid, events, proportions=(3.0, 1.0)))
    return fl.Layout(content=content)


# The SDK's panel types and the panel types of the layouts the Foxglove app exports and imports
APP_PANEL_TYPES = {"ThreeDee": "3D", "Map": "map", "Plot": "Plot", "Log": "RosOut"}


def app_layout(sdk_layout: dict[str, Any]) -> dict[str, Any]:
    """The layout in the format the Foxglove app imports from a file (and exports): panels by id, a mosaic tree.

    The SDK's layout (``foxglove.layouts``) is the format of its notebook widget and embedding: a tree of
    splits holding panels. The app's file (*Layouts* -> *Import from file*) holds each panel's config under an
    id ``TYPE!NAME`` in ``configById`` (its title as ``foxglovePanelTitle``) and the arrangement as a binary
    tree (``first``, ``second``, ``direction``, ``splitPercentage``). The panels' configs are the SDK's as
    they are; only the tree is rewritten.
    """
    configs: dict[str, Any] = {}

    def tree(node: dict[str, Any]) -> Any:
        if node["type"] == "panel":
            kind = APP_PANEL_TYPES[node["panelType"]]
            panel_id = f"{kind}!{len(configs)}"
            configs[panel_id] = {**node["config"], "foxglovePanelTitle": node["title"]}
            return panel_id
        return split(node["direction"], node["items"])

    def split(direction: str, items: list[dict[str, Any]]) -> Any:
        first = tree(items[0]["content"])
        if len(items) == 1:
            return first
        share = items[0]["proportion"] / sum(item["proportion"] for item in items)
        rest = split(direction, items[1:])
        return {"first": first, "second": rest, "direction": direction, "splitPercentage": round(100.0 * share, 6)}

    arrangement = tree(sdk_layout["content"])
    return {
        "configById": configs,
        "globalVariables": {},
        "userNodes": {},
        "playbackConfig": {"speed": 1},
        "layout": arrangement,
    }


def layout_json() -> str:
    """The layout as the JSON file the Foxglove app imports (:func:`app_layout`), indented, a final newline."""
    return json.dumps(app_layout(json.loads(layout().to_json())), indent=2) + "\n"

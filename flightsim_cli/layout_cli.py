"""``flightsim layout``: print the Foxglove layout for flightsim's logs (:mod:`flightsim_cli.foxglove_layout`)."""

from __future__ import annotations

import click


@click.command()
def layout() -> None:
    """Print the Foxglove layout for flightsim's logs (3D, Map, Plots, events) as JSON.

    Save it and import it in Foxglove (Layouts, Import from file); the repository ships the same file as
    foxglove-layouts/flightsim.json.
    """
    from flightsim_cli.foxglove_layout import layout_json  # noqa: PLC0415 - the SDK only for this command

    click.echo(layout_json(), nl=False)

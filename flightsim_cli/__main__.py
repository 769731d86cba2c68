"""``python -m flightsim_cli`` is the ``flightsim`` command."""

from flightsim_cli.cli import command_line

command_line()

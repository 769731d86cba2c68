"""``python -m flightsim_cli`` is the ``flightsim`` command."""

from flightsim_cli.process import program

program()

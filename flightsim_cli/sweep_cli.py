"""``flightsim sweep SWEEP.yaml -o DIR``: a parameter grid or a Monte Carlo dispersion of one scenario.

Only the options are here, so that listing the commands stays light; the work is
:func:`flightsim_cli.sweep_run.run_sweep`.
"""

from __future__ import annotations

from typing import Any

import click

from flightsim_cli.cli_common import InputFile, SchedulerAddress, limit_options, output_dir_option


@click.command()
@click.argument("sweep_file", type=InputFile)
@output_dir_option("the tables, the figure and the runs' logs")
@click.option(
    "--logs",
    default=None,
    help="Also write these runs' scenarios and MCAP logs: run numbers, min:COLUMN, max:COLUMN or COLUMN=VALUE "
    "of the table, comma-separated (e.g. 0,17,min:final_altitude_m,termination=ground_contact).",
)
@click.option(
    "--outcome",
    default="final_altitude_m",
    show_default=True,
    help="The figure the sweep's plot shows over the varied fields (a figure of the table: final_speed_mps, ...).",
)
@click.option(
    "-j",
    "--jobs",
    type=click.IntRange(min=1),
    default=1,
    show_default=True,
    help="Fly the runs on a local Dask cluster of this many worker processes (1: in this process).",
)
@click.option(
    "--scheduler",
    type=SchedulerAddress(),
    default=None,
    help="Fly the runs on the Dask cluster whose scheduler is at ADDRESS (tcp://host:8786); its workers must "
    "see the scenario's files at the same paths.",
)
@click.option("--no-plot", is_flag=True, help="Do not draw the figure.")
@click.option("-q", "--quiet", is_flag=True, help="Print only errors.")
@limit_options("max_runs", "max_steps", "max_memory_bytes", "max_commands", "max_logs")
def sweep(**options: Any) -> None:
    """Fly every run of SWEEP_FILE (a base scenario and the fields to vary) and tabulate their figures.

    Every run's scenario is built and validated before the first flies; the work is estimated and refused
    past the limits. Ctrl-C keeps the runs finished so far in NAME.partial.csv and NAME.partial.parquet.
    """
    from flightsim_cli.sweep_run import run_sweep

    run_sweep(**options)

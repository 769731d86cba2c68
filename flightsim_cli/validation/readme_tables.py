"""The READMEs' tables of validation figures, rendered from the committed reference results.

Each table sits between ``<!-- NAME:start -->`` and ``<!-- NAME:end -->`` in README.md or
validation/README.md. ``python -m flightsim_cli.validation.readme_tables`` prints every table, ``--update``
writes them there; ``tests/test_readme.py`` fails when a README's table is not what this renders from
``validation/reference/``. The two fidelity tables are what ``flightsim validate --table FILE`` (with
``--replay``, the replay's) writes from a run of the shipped cases.
"""

from __future__ import annotations

import argparse
import functools
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path

from flightsim_cli.readme_blocks import block_parts
from flightsim_cli.validation.report import (
    CaseFigures,
    Relation,
    fidelity_summary_markdown,
    flights_markdown,
    reference_fidelity_entries,
    relations_markdown,
)
from flightsim_cli.validation.runner import Mode, load_references, load_validation_file, shipped_case_paths

REPO = Path(__file__).resolve().parents[2]
README = REPO / "README.md"
VALIDATION_README = REPO / "validation" / "README.md"

PREDICTED_TURNS = (
    Relation("point_mass turn rate from JSBSim's", "point_mass", "turn_rate", "jsbsim", "turn_rate"),
    Relation("point_mass radius from JSBSim's", "point_mass", "turn_radius", "jsbsim", "turn_radius"),
    Relation("JSBSim turn rate from g tan(phi)/V", "jsbsim", "turn_rate", "jsbsim", "turn_rate_coordinated"),
)
REPLAYED_TURNS = (
    Relation("JSBSim turn rate from g tan(phi)/V", "jsbsim", "turn_rate", "jsbsim", "turn_rate_coordinated"),
    Relation(
        "point_mass turn rate from g tan(mu)/V",
        "point_mass",
        "turn_rate",
        "point_mass",
        "turn_rate_coordinated",
    ),
    Relation("point_mass speed from JSBSim's (window means)", "point_mass", "mean_speed", "jsbsim", "mean_speed"),
)


@functools.cache
def committed_figures(mode: Mode) -> tuple[CaseFigures, ...]:
    """Every shipped case that has a committed reference in ``mode``, with its flights' figures (SI)."""
    cases = [case for path in shipped_case_paths() for case in load_validation_file(path).cases]
    references = load_references(cases, mode)
    return tuple((case, reference.flights) for case, reference in zip(cases, references, strict=True) if reference)


def _of_kind(cases: Sequence[CaseFigures], manoeuvre: str) -> list[CaseFigures]:
    return [(case, figures) for case, figures in cases if case.manoeuvre.kind == manoeuvre]


def fidelity_table(cases: Sequence[CaseFigures], mode: Mode) -> list[str]:
    """What ``flightsim validate --table`` writes in ``mode``: per case file, the largest error per limit."""
    return fidelity_summary_markdown(reference_fidelity_entries(cases, mode))


def predicted_climbs_table(cases: Sequence[CaseFigures]) -> list[str]:
    """The predictions' fidelity table of every climb, a row per case and limited figure."""
    entries = reference_fidelity_entries(_of_kind(cases, "climb"), "prediction")
    return fidelity_summary_markdown(entries, per_case=True)


def predicted_turns_table(cases: Sequence[CaseFigures]) -> list[str]:
    """Per turn case file: the point mass's predicted rate and radius against JSBSim's; JSBSim's g tan(phi)/V."""
    return relations_markdown(_of_kind(cases, "level_turn"), PREDICTED_TURNS)


def replayed_turns_table(cases: Sequence[CaseFigures]) -> list[str]:
    """Per replayed turn: JSBSim's and the point mass's rate against g tan(phi)/V, the point mass's speed."""
    return relations_markdown(_of_kind(cases, "level_turn"), REPLAYED_TURNS)


@dataclass(frozen=True)
class Table:
    """One README table: its marker name, its README, the mode of the references it is rendered from, how."""

    name: str
    readme: Path
    mode: Mode
    render: Callable[[Sequence[CaseFigures]], list[str]]

    @property
    def where(self) -> str:
        """Its README, as the repository names it."""
        return str(self.readme.relative_to(REPO))

    @property
    def start(self) -> str:
        """The line before the table."""
        return f"<!-- {self.name}:start -->\n"

    @property
    def end(self) -> str:
        """The line after the table."""
        return f"<!-- {self.name}:end -->"

    def text(self) -> str:
        """The table as the README holds it between its markers (ending in a newline)."""
        return "\n".join(self.render(committed_figures(self.mode))) + "\n"

    def written(self, readme_text: str) -> str:
        """The table as ``readme_text`` holds it; SystemExit unless its markers are there once each, in order."""
        return block_parts(readme_text, self.start, self.end, self.where)[1]

    def updated(self, readme_text: str) -> str:
        """``readme_text`` with :meth:`text` between the markers (SystemExit as :meth:`written`)."""
        before, _, after = block_parts(readme_text, self.start, self.end, self.where)
        return before + self.start + self.text() + self.end + after


TABLES = (
    Table("fidelity-table", README, "prediction", functools.partial(fidelity_table, mode="prediction")),
    Table("prediction-turns-table", VALIDATION_README, "prediction", predicted_turns_table),
    Table("prediction-climbs-table", VALIDATION_README, "prediction", predicted_climbs_table),
    Table("replay-fidelity-table", VALIDATION_README, "replay", functools.partial(fidelity_table, mode="replay")),
    Table("replay-turns-table", VALIDATION_README, "replay", replayed_turns_table),
    Table("shipped-cases-table", VALIDATION_README, "replay", flights_markdown),
)


def main(argv: list[str] | None = None) -> int:
    """Print every table; ``--update`` also writes each into its README and says which README changed."""
    parser = argparse.ArgumentParser(
        prog="python -m flightsim_cli.validation.readme_tables", description=__doc__.split("\n")[0]
    )
    parser.add_argument("--update", action="store_true", help="write the tables into their READMEs")
    args = parser.parse_args(argv)
    for table in TABLES:
        print(f"{table.where}: {table.name}\n{table.text()}")
    if args.update:
        for readme in dict.fromkeys(table.readme for table in TABLES):
            text = readme.read_text(encoding="utf-8")
            new = functools.reduce(lambda done, table: table.updated(done), _tables_of(readme), text)
            if new != text:
                readme.write_text(new, encoding="utf-8")
            print(f"{readme.relative_to(REPO)}: {'updated' if new != text else 'unchanged'}")
    return 0


def _tables_of(readme: Path) -> list[Table]:
    return [table for table in TABLES if table.readme == readme]


if __name__ == "__main__":
    raise SystemExit(main())

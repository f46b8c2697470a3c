"""The CLI's own words on the page, generated at build time.

``cli-help VERB``: ``drake-contact VERB --help`` as a literal block (from ``conf.cli_parser``, a
dotted path to the function building the ``argparse`` parser). ``scenario-list``: the named
scenarios (``conf.scenario_names``) with their station and description (``conf.scenario_loader``
loads one by name as a ``Setup``; its ``scenario`` is read).
"""

from __future__ import annotations

import argparse
import os

from dataclass_fields import import_path
from docutils import nodes
from results import _table
from sphinx.util.docutils import SphinxDirective


def _subparser(parser: argparse.ArgumentParser, verb: str) -> argparse.ArgumentParser:
    for action in parser._actions:
        if isinstance(action, argparse._SubParsersAction) and verb in action.choices:
            return action.choices[verb]
    raise KeyError(verb)


class CliHelp(SphinxDirective):
    optional_arguments = 1

    def run(self):
        parser = import_path(self.env.config.cli_parser)()
        columns = os.environ.get("COLUMNS")
        os.environ["COLUMNS"] = "92"  # argparse wraps to the terminal's width
        try:
            target = _subparser(parser, self.arguments[0]) if self.arguments else parser
            text = target.format_help()
        except KeyError:
            raise self.error(f"cli-help: no verb {self.arguments[0]!r}") from None
        finally:
            if columns is None:
                os.environ.pop("COLUMNS", None)
            else:
                os.environ["COLUMNS"] = columns
        block = nodes.literal_block(text, text, language="text")
        return [block]


class ScenarioList(SphinxDirective):
    def run(self):
        config = self.env.config
        load = import_path(config.scenario_loader)
        rows = []
        for name in import_path(config.scenario_names)():
            scenario = load(name).scenario
            rows.append(
                [
                    nodes.literal(name, name),
                    scenario.station,
                    " ".join(scenario.description.split()),
                ]
            )
        return [_table(["name", "station", "description"], rows, classes=["scenario-list"])]


def setup(app):
    app.add_config_value("cli_parser", "drake_contact.cli.build_parser", "env")
    app.add_config_value("scenario_names", "drake_contact.scenario.scenario_names", "env")
    app.add_config_value("scenario_loader", "drake_contact.scenario.load_setup", "env")
    app.add_directive("cli-help", CliHelp)
    app.add_directive("scenario-list", ScenarioList)
    return {"parallel_read_safe": True, "parallel_write_safe": True}

"""Every command's and action's ``--help`` prints (argparse formats help text with %: "90 %
band" once crashed `workbench reproduce --help` with a traceback), the index of commands matches
what each module registers, and an unknown command is one line."""

import argparse

import pytest

from workbench.cli import build_parser, main
from workbench.commands import COMMANDS


def parsers(parser: argparse.ArgumentParser, path=("workbench",)):
    """(path, parser) of ``parser`` and every subparser below it."""
    yield path, parser
    for action in parser._actions:
        if isinstance(action, argparse._SubParsersAction):
            for name, child in action.choices.items():
                yield from parsers(child, (*path, name))


def test_every_help_text_formats():
    seen = 0
    for path, parser in parsers(build_parser()):
        text = parser.format_help()
        assert text.startswith("usage: " + " ".join(path)), path
        seen += 1
    assert seen >= 39        # every command and its actions, not just the top


def test_the_index_is_each_modules_own_help():
    (sub,) = [a for a in build_parser()._actions if isinstance(a, argparse._SubParsersAction)]
    registered = {c.dest: c.help for c in sub._choices_actions}
    assert registered == COMMANDS


@pytest.mark.parametrize("argv", [["reproduce", "--help"], ["tire", "sensitivity", "--help"], ["--help"]])
def test_help_exits_cleanly(argv, capsys):
    with pytest.raises(SystemExit) as done:
        main(argv)
    assert done.value.code == 0 and capsys.readouterr().out.startswith("usage: workbench")


def test_an_unknown_command_is_one_line(capsys):
    with pytest.raises(SystemExit) as done:
        main(["warp", "--json"])
    err = capsys.readouterr().err
    assert done.value.code == 2 and err.count("\n") == 1 and "invalid choice: 'warp'" in err

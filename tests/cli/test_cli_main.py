"""The bench group: lazy subcommands, fast --help."""

import subprocess
import sys

import click
import pytest
from click.testing import CliRunner

from bench.cli import COMMANDS, cli


@pytest.mark.parametrize("name", list(COMMANDS))
def test_every_listed_command_resolves(name):
    command = cli.get_command(click.Context(cli), name)
    assert isinstance(command, click.Command)
    assert command.name == name


def test_help_lists_the_commands_without_importing_numpy():
    code = (
        "import sys\n"
        "from bench.cli import cli\n"
        "try:\n    cli(['--help'])\nexcept SystemExit:\n    pass\n"
        "print('numpy' in sys.modules, 'matplotlib' in sys.modules)\n"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout
    assert out.strip().endswith("False False")
    for name in COMMANDS:
        assert name in out


def test_unknown_command_is_a_usage_error():
    result = CliRunner().invoke(cli, ["frobnicate"])
    assert result.exit_code == 2
    assert "No such command 'frobnicate'" in result.output

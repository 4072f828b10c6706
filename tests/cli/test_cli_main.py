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


#: what `bench record` must not import: other commands' libraries and stages (issue 10, point 9)
NOT_FOR_RECORD = (
    "pandas",
    "matplotlib",
    "nptdms",
    "dask",
    "scipy.signal",
    "scipy.optimize",
    "scipy.integrate",
    "bench.replay",
    "bench.signal",
    "bench.plots",
    "bench.sweep",
    "bench.compare",
    "bench.reproduce",
)


def test_record_imports_only_what_it_uses(tmp_path):
    # by module set, not by time: a whole `bench record` process, then what it has imported
    code = (
        "import sys\n"
        "from bench.cli import cli\n"
        "try:\n    cli(sys.argv[1:])\nexcept SystemExit as exit:\n    assert not exit.code, exit.code\n"
        "print(*sorted(sys.modules), sep='\\n', file=sys.stderr)\n"
    )
    args = ["record", "--case", "tuned", "--duration", "0.5s", "-o", str(tmp_path / "t.h5")]
    run = subprocess.run([sys.executable, "-c", code, *args], capture_output=True, text=True, check=True)
    assert (tmp_path / "t.h5").is_file()
    modules = set(run.stderr.split())
    assert "h5py" in modules
    pulled = sorted(m for m in modules if any(m == n or m.startswith(f"{n}.") for n in NOT_FOR_RECORD))
    assert not pulled

"""The command line: the paper case to NetCDF, and exit code 2 with nothing written on bad input."""

import os
import subprocess
import sys
from pathlib import Path

import pytest

import tlp_ti

REPOSITORY = Path(__file__).resolve().parents[1]


def tlp_ti_command(*arguments, cwd):
    environment = dict(os.environ, PYTHONPATH=os.pathsep.join([str(REPOSITORY), os.environ.get("PYTHONPATH", "")]))
    return subprocess.run(
        [sys.executable, "-m", "tlp_ti", *arguments], cwd=cwd, env=environment, capture_output=True, text=True, timeout=300
    )


def test_paper_command_writes_the_case_to_netcdf(tmp_path):
    done = tlp_ti_command("paper", "-o", "out", "--duration", "60", "--set", "tether.tension=1.2e7", cwd=tmp_path)
    assert done.returncode == 0, done.stderr
    path = tmp_path / "out" / "paper_1985.nc"
    assert f"wrote out{os.sep}paper_1985.nc" in done.stdout
    assert "amplification" in done.stdout
    ds = tlp_ti.open_results(path)
    assert ds.tether_tension.values.tolist() == [1.2e7]
    assert ds.time.values[-1] == 60.0
    assert "tlp-ti paper -o out --duration 60 --set tether.tension=1.2e7" in ds.attrs["history"]
    assert ds.sizes["snapshot"] == 8


@pytest.mark.parametrize(
    "arguments, message",
    [
        (["--set", "tether.tension=-1e7"], "tether.tension must be > 0 N, got -10000000.0"),
        (["--set", "tether.tension=nan"], "tether.tension must be a finite number > 0 N"),
        (["--set", "tether.tensoin=1e7"], "tether.tensoin must be a known parameter of tether"),
        (["--set", "tether.tension"], "--set must be of the form section.name=value"),
        (["--set", "solver.cfl=2"], "solver.cfl must be > 0 and <= 1"),
        (["--set", "solver.time_step=0.5"], "solver.time_step must be <= the stability limit 0.0626"),
        (["--duration", "-5"], "duration must be > 0 s"),
        (["--arch", "tpu"], "--arch must be one of cpu, cuda, auto"),
    ],
)
def test_bad_input_exits_2_and_writes_nothing(tmp_path, arguments, message):
    done = tlp_ti_command("paper", "-o", "out", *arguments, cwd=tmp_path)
    assert done.returncode == 2
    assert message in done.stderr
    assert not (tmp_path / "out").exists()

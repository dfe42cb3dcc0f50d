"""What a newcomer meets first: the README's commands, CI calling the same test command,
no Taichi start-up at import, the study script."""

import os
import re
import subprocess
import sys
from pathlib import Path

import tlp_ti

REPOSITORY = Path(__file__).resolve().parents[1]


def readme_commands():
    text = (REPOSITORY / "README.md").read_text()
    block = re.search(r"```bash\n(.*?)```", text, re.S)
    assert block and text.index("```bash") < text.index("##"), "README must open with its set-up commands"
    return [line for line in block.group(1).splitlines() if line.strip()]


def test_readme_opens_with_install_and_run_then_test():
    install_and_run, test = readme_commands()
    assert "pip install" in install_and_run and "tlp-ti paper" in install_and_run
    assert "pip install" in test and "pytest" in test


def test_ci_runs_exactly_the_readme_test_command():
    test = readme_commands()[1]
    ci = (REPOSITORY / ".ci" / "run").read_text().splitlines()
    assert test in ci


def test_importing_does_not_start_taichi():
    code = "import tlp_ti, taichi; from taichi.lang import impl; assert impl.get_runtime().prog is None; print('ok')"
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, env=_environment(), timeout=120)
    assert done.returncode == 0 and done.stdout.strip() == "ok", done.stderr


def test_paper_study_script_runs_small(tmp_path):
    done = subprocess.run(
        [sys.executable, str(REPOSITORY / "studies" / "paper_1985.py"), "-o", str(tmp_path), "--duration", "30"],
        capture_output=True,
        text=True,
        env=_environment(),
        timeout=300,
    )
    assert done.returncode == 0, done.stderr
    ds = tlp_ti.open_results(tmp_path / "paper_1985.nc")
    assert list(ds.model.values) == ["curved", "straight"]
    assert ds.time.values[-1] == 30.0


def _environment():
    return dict(os.environ, PYTHONPATH=os.pathsep.join([str(REPOSITORY), os.environ.get("PYTHONPATH", "")]))


def test_readme_python_example_runs(tmp_path, monkeypatch):
    text = (REPOSITORY / "README.md").read_text()
    example = re.search(r"```python\n(.*?)```", text, re.S).group(1)
    monkeypatch.chdir(tmp_path)
    namespace = {}
    exec(compile(example, "README.md", "exec"), namespace)
    ds = namespace["ds"]
    assert ds.sizes["case"] == 3 and (tmp_path / "tension_sweep.nc").exists()
    assert ds.tether_tension.values.tolist() == [1e7, 1.5e7, 2e7]

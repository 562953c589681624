"""A wheel built from the repository carries the hand descriptions and the built-in meshes; CI
runs the README's test command."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[1]


def test_wheel_install_loads_dlr_hit2(tmp_path):
    wheel_dir, target = tmp_path / "wheel", tmp_path / "site"
    subprocess.run(
        [
            sys.executable,
            "-m",
            "pip",
            "wheel",
            "--no-deps",
            "--no-build-isolation",
            "-q",
            "-w",
            str(wheel_dir),
            str(REPO),
        ],
        check=True,
    )
    (wheel,) = wheel_dir.glob("pinograsp-*.whl")
    subprocess.run(
        [
            sys.executable,
            "-m",
            "pip",
            "install",
            "--no-deps",
            "-q",
            "--target",
            str(target),
            str(wheel),
        ],
        check=True,
    )
    code = (
        "import pinograsp, sys; from pathlib import Path; "
        f"assert Path(pinograsp.__file__).is_relative_to({str(target)!r}), pinograsp.__file__; "
        "h = pinograsp.load_hand('dlr_hit2'); assert h.nq == 15; "
        "from pinograsp.objects import load_object; assert len(load_object('duck').faces) == 2056; "
        "print(h.urdf_path)"
    )
    env = {**os.environ, "PYTHONPATH": str(target)}
    out = subprocess.run(
        [sys.executable, "-c", code],
        cwd=tmp_path,
        env=env,
        check=True,
        capture_output=True,
        text=True,
    )
    assert str(target) in out.stdout  # the URDF came from inside the installed wheel


def test_the_package_loads_its_heavy_parts_on_first_use():
    """``import pinograsp`` (and so ``pinograsp --help``) does not load Pinocchio, coal or
    trimesh; the public names still resolve, and an unknown one is an AttributeError."""
    import subprocess
    import sys

    code = (
        "import sys, pinograsp, pinograsp.cli\n"
        "heavy = [m for m in ('pinocchio', 'coal', 'trimesh', 'mujoco', 'casadi') if m in sys.modules]\n"
        "assert not heavy, heavy\n"
        "from pinograsp import load_object, load_hand, Hand, PalmPose, Objective\n"
        "assert 'pinocchio' in sys.modules and callable(load_object)\n"
        "try:\n    pinograsp.no_such_name\nexcept AttributeError:\n    print('ok')\n"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "ok"


def _test_command(text: str) -> str:
    """The one line of ``text`` that installs the ``dev`` extra and runs pytest."""
    (line,) = [ln.strip() for ln in text.splitlines()
               if "pip install -e '.[dev]'" in ln and "pytest" in ln]
    return line


def test_ci_runs_the_readmes_test_command_and_can_install_it():
    """``.ci/run`` runs the README's test command, word for word, and every pytest plugin the
    command uses is in the ``dev`` extra (``-n`` is pytest-xdist's)."""
    tomllib = pytest.importorskip("tomllib")  # Python 3.11+
    readme = _test_command((REPO / "README.md").read_text())
    assert _test_command((REPO / ".ci" / "run").read_text()) == readme
    dev = tomllib.loads((REPO / "pyproject.toml").read_text())["project"]["optional-dependencies"]
    names = {d.split(">")[0].split("[")[0].strip() for d in dev["dev"]}
    assert "pytest" in names
    if " -n " in f"{readme} ":
        assert "pytest-xdist" in names

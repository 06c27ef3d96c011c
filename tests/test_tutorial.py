"""The tutorial (examples/tutorial.py) runs on a small system through the public API alone."""
import ast
import os
import subprocess
import sys
from pathlib import Path

TUTORIAL = Path(__file__).resolve().parents[1] / "examples" / "tutorial.py"


def test_the_tutorial_uses_only_the_public_api():
    import reduced2d
    tree = ast.parse(TUTORIAL.read_text())
    used = {node.attr for node in ast.walk(tree)
            if isinstance(node, ast.Attribute) and isinstance(node.value, ast.Name) and node.value.id == "reduced2d"}
    assert used and used <= set(reduced2d.__all__), used - set(reduced2d.__all__)
    imported = {a.name for node in ast.walk(tree) if isinstance(node, (ast.Import, ast.ImportFrom))
                for a in node.names}
    assert imported <= {"os", "tempfile", "reduced2d"}, imported


def test_the_tutorial_runs_and_writes_its_figures_and_export(tmp_path):
    env = {**os.environ, "TUTORIAL_SMALL": "1", "TUTORIAL_OUT": str(tmp_path)}
    done = subprocess.run([sys.executable, str(TUTORIAL)], env=env, capture_output=True, text=True, timeout=600)
    assert done.returncode == 0, done.stderr
    for name in ("run.h5", "rho.png", "snapshot.png", "run.gsd"):
        assert (tmp_path / name).stat().st_size > 1000, name
    assert "wall_fraction" in done.stdout

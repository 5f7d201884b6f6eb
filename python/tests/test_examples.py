"""The example docs/examples/compare_controllers.py runs headless and writes its figures; the
notebook holds the same cells with outputs cleared."""

import json
import os
import re
import subprocess
import sys

import pytest


def script_cells(text):
    """(kind, source) of every `# %%` cell of the script."""
    cells = []
    for chunk in re.split(r"^# %%", text, flags=re.M)[1:]:
        header, _, body = chunk.partition("\n")
        if header.strip() == "[markdown]":
            lines = [l[2:] if l.startswith("# ") else l.lstrip("#") for l in body.strip("\n").split("\n")]
            cells.append(("markdown", "\n".join(lines)))
        else:
            cells.append(("code", body.strip("\n")))
    return cells


def test_notebook_matches_the_script_with_outputs_cleared(root):
    examples = root / "docs" / "examples"
    nb = json.loads((examples / "compare_controllers.ipynb").read_text())
    got = [(c["cell_type"], "".join(c["source"])) for c in nb["cells"]]
    assert got == script_cells((examples / "compare_controllers.py").read_text())
    for c in nb["cells"]:
        if c["cell_type"] == "code":
            assert c["outputs"] == [] and c["execution_count"] is None


def test_compare_controllers_runs_headless(tmp_path, root, harness_program):
    pytest.importorskip("matplotlib")
    env = dict(os.environ, COMPARE_DURATION="150", MPLBACKEND="Agg")
    proc = subprocess.run(
        [sys.executable, str(root / "docs" / "examples" / "compare_controllers.py"), str(tmp_path)],
        capture_output=True,
        text=True,
        env=env,
    )
    assert proc.returncode == 0, proc.stderr[-3000:]
    for name in ("surfaces.png", "reductions.png"):
        assert (tmp_path / name).stat().st_size > 1000, name
    assert "5x5" in proc.stdout and "7x7" in proc.stdout
    s5 = json.loads((tmp_path / "study_5x5" / "study.json").read_text())
    s7 = json.loads((tmp_path / "study_7x7" / "study.json").read_text())
    # Same waves and conventional moorings in both studies; only the active controller differs.
    c5, c7 = s5["conditions"][0]["modes"], s7["conditions"][0]["modes"]
    assert c5["conventional"] == c7["conventional"]
    assert c5["active"] != c7["active"]

"""fuzzymoor.harness.run: a case file or dict through the aqwa-harness program."""

import json
import subprocess

import pytest

import fuzzymoor
from fuzzymoor.harness import HarnessError

#: Keys that may differ between two runs of the same case (wall clock, host, paths).
VARYING = ("seconds", "wall", "elapsed")


def strip_varying(value):
    """`value` without run_info, wall-clock keys and file paths."""
    if isinstance(value, dict):
        return {
            k: strip_varying(v)
            for k, v in value.items()
            if k != "run_info" and not any(w in k for w in VARYING) and k not in ("path", "out", "file")
        }
    if isinstance(value, list):
        return [strip_varying(v) for v in value]
    return value


def example_case(root, duration=80.0):
    """The shipped example case as a dict, its relative plugin paths made absolute."""
    path = root / "tests" / "harness" / "cases" / "example.json"
    case = json.loads(path.read_text())
    for k in ("passive_config", "active_config"):
        if case["plugin"].get(k):
            case["plugin"][k] = str((path.parent / case["plugin"][k]).resolve())
    case["duration"] = duration
    return case


def test_run_case_file_equals_the_cli(tmp_path, root, harness_program):
    case = root / "tests" / "harness" / "cases" / "example.json"
    summary = fuzzymoor.harness.run(case, duration=80, out=tmp_path / "py", progress=False)
    subprocess.run(
        [str(harness_program), "run", str(case), "--duration", "80", "--out", str(tmp_path / "cli")],
        check=True,
        capture_output=True,
    )
    cli = json.loads((tmp_path / "cli" / "summary.json").read_text())
    assert strip_varying(summary) == strip_varying(cli)
    assert summary["duration"] == 80.0
    assert set(summary["sea_states"][0]["modes"]) == {"conventional", "active"}
    # With `out`, the files are written as the CLI writes them.
    py_files = sorted(p.name for p in (tmp_path / "py").iterdir())
    cli_files = sorted(p.name for p in (tmp_path / "cli").iterdir())
    assert py_files == cli_files


def test_run_dict_with_modes(tmp_path, root, harness_program):
    case = example_case(root)
    summary = fuzzymoor.harness.run(case, modes=["conventional"], progress=False)
    assert list(summary["sea_states"][0]["modes"]) == ["conventional"]
    full = fuzzymoor.harness.run(case, progress=False)
    # Same waves (same seed) for every mode: the conventional statistics agree bit for bit.
    assert (
        full["sea_states"][0]["modes"]["conventional"]
        == summary["sea_states"][0]["modes"]["conventional"]
    )


def test_bad_case_raises_the_cli_message(tmp_path, root, harness_program):
    case = example_case(root)
    case["bogus"] = 1
    with pytest.raises(HarnessError, match="unknown field `bogus`") as e:
        fuzzymoor.harness.run(case, progress=False)
    assert e.value.returncode == 2
    bad = tmp_path / "bad.json"
    bad.write_text('{"name": "x",\n')
    with pytest.raises(HarnessError) as e:
        fuzzymoor.harness.run(bad, progress=False)
    proc = subprocess.run(
        [str(harness_program), "run", str(bad), "--out", str(tmp_path / "o")], capture_output=True, text=True
    )
    assert str(e.value) == proc.stderr.strip()
    with pytest.raises(HarnessError, match="must be > 0"):
        fuzzymoor.harness.run(example_case(root), duration=-1, progress=False)


def test_missing_program_is_a_harness_error(monkeypatch, tmp_path):
    monkeypatch.setenv("FUZZYMOOR_HARNESS", str(tmp_path / "nope"))
    with pytest.raises(HarnessError, match="no such program"):
        fuzzymoor.harness.run(None)

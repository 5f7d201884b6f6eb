"""fuzzymoor.harness.study: locally (aqwa-harness study), on a Dask LocalCluster (one task per
(condition, seed), merged with study-merge), and the CLI's shard + merge, all giving the same
study.json apart from run_info."""

import json
import os
import subprocess

import pytest

import fuzzymoor
from fuzzymoor.harness import HarnessError

#: Two conditions (Tp 9 and 11 s, H4% 1.8 m, beam seas) x seeds 3 and 7, short records.
TINY = {
    "name": "tiny",
    "duration": 120,
    "transient": 20,
    "modes": ["conventional", "active"],
    "plugin": {"log_decimation": 10},
    "grid": {"h4": [1.8], "tp": [9, 11], "heading": [90], "seeds": [3, 7]},
}

VARYING = ("seconds", "wall", "elapsed")


def comparable(study):
    """study.json without the keys a study may vary: run_info, wall-clock times, paths."""
    if isinstance(study, dict):
        return {
            k: comparable(v)
            for k, v in study.items()
            if k != "run_info" and not any(w in k for w in VARYING)
        }
    if isinstance(study, list):
        return [comparable(v) for v in study]
    return study


@pytest.fixture(scope="module")
def cli_study(tmp_path_factory, harness_program):
    """The reference: `aqwa-harness study STUDY.json --jobs 2` run directly."""
    d = tmp_path_factory.mktemp("cli")
    f = d / "tiny.json"
    f.write_text(json.dumps(TINY))
    subprocess.run(
        [str(harness_program), "study", str(f), "--jobs", "2", "--out", str(d / "out")],
        check=True,
        capture_output=True,
    )
    return json.loads((d / "out" / "study.json").read_text()), f


def test_local_study_equals_the_cli(tmp_path, cli_study):
    reference, study_file = cli_study
    got = fuzzymoor.harness.study(TINY, jobs=2, out=tmp_path / "py", progress=False)
    assert comparable(got) == comparable(reference)
    assert len(got["conditions"]) == 2 and got["conditions"][1]["seeds"] == [3, 7]
    assert (tmp_path / "py" / "report.md").is_file()
    # From a path as well.
    assert comparable(fuzzymoor.harness.study(study_file, jobs=1, progress=False)) == comparable(reference)


def test_dask_local_cluster_study_equals_the_cli(tmp_path, cli_study):
    distributed = pytest.importorskip("distributed")
    reference, _ = cli_study
    with distributed.LocalCluster(
        n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None
    ) as cluster, distributed.Client(cluster) as client:
        got = fuzzymoor.harness.study(TINY, client=client, out=tmp_path / "dask", progress=False)
    assert comparable(got) == comparable(reference)
    assert (tmp_path / "dask" / "study.json").is_file()


def test_dask_failing_job_is_reported_by_condition_and_seed(tmp_path, harness_program):
    distributed = pytest.importorskip("distributed")
    bad = dict(TINY, plugin={"path": str(tmp_path / "no_such_plugin.so")})
    bad["grid"] = dict(TINY["grid"], tp=[9], seeds=[3])
    with distributed.LocalCluster(
        n_workers=1, threads_per_worker=1, processes=True, dashboard_address=None
    ) as cluster, distributed.Client(cluster) as client:
        with pytest.raises(HarnessError, match=r"job H4% 1.8 m, Tp 9 s, heading 90 deg, seed 3 failed"):
            fuzzymoor.harness.study(bad, client=client, retries=1, progress=False)


def test_shard_and_merge_equal_the_unsharded_study(tmp_path, cli_study, harness_program):
    reference, study_file = cli_study
    shards = []
    for i in (1, 2, 3):
        d = tmp_path / f"shard{i}"
        subprocess.run(
            [str(harness_program), "study", str(study_file), "--shard", f"{i}/3", "--out", str(d)],
            check=True,
            capture_output=True,
        )
        shards.append(str(d))
    subprocess.run(
        [str(harness_program), "study-merge", *shards, "--out", str(tmp_path / "merged")],
        check=True,
        capture_output=True,
    )
    merged = json.loads((tmp_path / "merged" / "study.json").read_text())
    assert comparable(merged) == comparable(reference)


def test_bad_study_raises_the_cli_message(tmp_path, harness_program):
    bad = dict(TINY, grid=dict(TINY["grid"], seeds=[]))
    with pytest.raises(HarnessError, match="grid.seeds is empty") as e:
        fuzzymoor.harness.study(bad, progress=False)
    assert e.value.returncode == 2


def test_the_slurm_recipe_shards_merge_to_the_unsharded_study(tmp_path, cli_study, harness_program, root):
    """docs/examples/slurm_study.sh run as Slurm runs an array of 3 (one call per
    SLURM_ARRAY_TASK_ID), then merged: the unsharded study again; an index outside 1..N exits 2."""
    reference, study_file = cli_study
    script = root / "docs" / "examples" / "slurm_study.sh"
    out = tmp_path / "out"
    env_base = {"AQWA_HARNESS": str(harness_program), "SLURM_ARRAY_TASK_COUNT": "3"}
    for task in (1, 2, 3):
        env = {**os.environ, **env_base, "SLURM_ARRAY_TASK_ID": str(task)}
        subprocess.run(["bash", str(script), str(study_file), str(out)], check=True, capture_output=True, env=env)
    shards = sorted(str(p) for p in (out / "shards").iterdir())
    assert len(shards) == 3
    subprocess.run(
        [str(harness_program), "study-merge", *shards, "--out", str(out)],
        check=True,
        capture_output=True,
    )
    merged = json.loads((out / "study.json").read_text())
    assert comparable(merged) == comparable(reference)
    env = {**os.environ, **env_base, "SLURM_ARRAY_TASK_ID": "0"}
    bad = subprocess.run(["bash", str(script), str(study_file), str(tmp_path / "bad")], capture_output=True, env=env)
    assert bad.returncode == 2 and b"outside 1..3" in bad.stderr

"""The AQWA stand-in harness from Python: single runs and studies, locally or on Dask.

Every function here runs the ``aqwa-harness`` program in a child process, never in the Python
process: the ``USER_FORCE`` plugin library the harness loads holds one global run per process,
so each run (and each study job) gets a process of its own, exactly as the command line does.

* :func:`run` -- ``aqwa-harness run CASE.json``; returns the ``summary.json`` content.
* :func:`study` -- ``aqwa-harness study STUDY.json``; returns the ``study.json`` content. With
  a ``dask.distributed.Client`` it submits one task per (condition, seed) job (each task runs
  ``aqwa-harness study --shard I/N`` for its one job) and merges the results on the client with
  ``aqwa-harness study-merge``, which gives the same ``study.json`` as a local run.
* :func:`harness_program` -- where the ``aqwa-harness`` program is found.
* :class:`HarnessError` -- a bad case or study (the program's own message) or a failed run.

The program is looked up in this order: the ``FUZZYMOOR_HARNESS`` environment variable (a path
to the program), ``aqwa-harness`` on ``PATH``, then ``target/release/`` and ``target/debug/`` of
the fuzzymoor source tree this package was built from (``cargo build --release --workspace``
builds it there, next to the plugin library it loads).
"""

from __future__ import annotations

import json
import os
import shutil
import subprocess
import sys
import tempfile
import threading
import time
from pathlib import Path
from typing import Any, Dict, Iterable, List, Mapping, Optional, Sequence, Tuple, Union

from . import _native

__all__ = ["HarnessError", "harness_program", "run", "study"]

PathLike = Union[str, "os.PathLike[str]"]

#: Case fields holding paths that resolve from the case file's folder (``plugin.*``).
_PLUGIN_PATH_KEYS = ("path", "passive_config", "active_config")

#: Names of the program on this platform.
_PROGRAM = "aqwa-harness.exe" if os.name == "nt" else "aqwa-harness"


class HarnessError(RuntimeError):
    """A harness run or study that failed: a bad case or study file (the message is the
    program's own, e.g. ``CASE.json:3:5: ...``), a run error, or a Dask job that kept failing
    (named by its condition and seed). ``returncode`` is the program's exit status (2 for a
    usage or case error, 1 for a run error, ``None`` when the program was not started)."""

    def __init__(self, message: str, returncode: Optional[int] = None) -> None:
        super().__init__(message)
        self.returncode = returncode


def harness_program() -> Path:
    """The ``aqwa-harness`` program :func:`run` and :func:`study` use (see the module
    docstring for the lookup order). Raises :class:`HarnessError` naming the build command
    when there is none."""
    env = os.environ.get("FUZZYMOOR_HARNESS")
    if env:
        p = Path(env)
        if p.is_file():
            return p
        raise HarnessError(f"FUZZYMOOR_HARNESS={env}: no such program")
    found = shutil.which("aqwa-harness")
    if found:
        return Path(found)
    tree = Path(_native.SOURCE_TREE)
    for profile in ("release", "debug"):
        p = tree / "target" / profile / _PROGRAM
        if p.is_file():
            return p
    raise HarnessError(
        "the aqwa-harness program was not found: set FUZZYMOOR_HARNESS to its path, put it on "
        f"PATH, or build it in the source tree ({tree}) with `cargo build --release --workspace`"
    )


def _absolute_plugin_paths(spec: Dict[str, Any], base: Path) -> Dict[str, Any]:
    """A copy of a case/study dict whose relative ``plugin.*`` paths are made absolute against
    ``base`` (the command line resolves them from the file's folder; a dict has no folder, so
    they resolve from the current directory, as ``Case::from_json`` does)."""
    spec = json.loads(json.dumps(spec))
    plugin = spec.get("plugin")
    if isinstance(plugin, dict):
        for key in _PLUGIN_PATH_KEYS:
            value = plugin.get(key)
            if isinstance(value, str) and not os.path.isabs(value):
                plugin[key] = str(base / value)
    return spec


def _spec_file(spec: Union[PathLike, Mapping[str, Any]], folder: Path, name: str) -> Path:
    """The case or study as a file: a path is used as is, a dict is written to
    ``folder/name`` (its relative plugin paths made absolute first)."""
    if isinstance(spec, Mapping):
        path = folder / name
        data = _absolute_plugin_paths(dict(spec), Path.cwd())
        path.write_text(json.dumps(data, indent=2), encoding="utf-8")
        return path
    return Path(os.fspath(spec))


def _tqdm(total: Optional[int], desc: str, show: Optional[bool]) -> Any:
    """A tqdm progress bar (``tqdm.auto``: terminal or notebook), or ``None`` when tqdm is not
    installed or ``show`` is False."""
    if show is False:
        return None
    try:
        from tqdm.auto import tqdm
    except ImportError:
        return None
    return tqdm(total=total, desc=desc, unit="run", leave=False)


def _run_program(
    args: Sequence[str], progress: Optional[Any] = None, watch: Optional[Tuple[Path, Iterable[str]]] = None
) -> subprocess.CompletedProcess:
    """Runs the harness with ``args``; while it runs, advances ``progress`` by one for every
    name of ``watch = (folder, names)`` that appears in the folder. Raises
    :class:`HarnessError` with the program's message when it fails."""
    cmd = [str(harness_program()), *args]
    proc = subprocess.Popen(
        cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, encoding="utf-8", errors="replace"
    )
    out_err: List[str] = ["", ""]

    def communicate() -> None:
        out_err[0], out_err[1] = proc.communicate()

    t = threading.Thread(target=communicate, daemon=True)
    t.start()
    seen: set = set()
    while t.is_alive():
        t.join(0.25)
        if progress is not None and watch is not None:
            folder, names = watch
            for n in names:
                if n not in seen and (folder / n).exists():
                    seen.add(n)
                    progress.update(1)
    if proc.returncode != 0:
        message = out_err[1].strip() or out_err[0].strip() or f"exit status {proc.returncode}"
        raise HarnessError(message, proc.returncode)
    return subprocess.CompletedProcess(cmd, proc.returncode, out_err[0], out_err[1])


def _case_progress_names(case_file: Path, modes: Optional[Sequence[str]]) -> Tuple[int, List[str]]:
    """How many (sea state, mode) runs a case has, and the file each writes when done
    (``<sea state>_<mode>.csv``), for the progress bar. Best effort: ``(0, [])`` when the case
    cannot be read here (the program reports the real error)."""
    try:
        case = json.loads(case_file.read_text(encoding="utf-8"))
        seas = case.get("sea_states") or []
        mode_list = list(modes) if modes else case.get("modes") or []
        names = [f"{s['name']}_{m}.csv" for s in seas for m in mode_list if "name" in s]
        return len(names), names
    except (OSError, ValueError, TypeError, KeyError, AttributeError):
        return 0, []


def run(
    case: Union[PathLike, Mapping[str, Any], None] = None,
    *,
    modes: Optional[Sequence[str]] = None,
    duration: Optional[float] = None,
    out: Optional[PathLike] = None,
    progress: Optional[bool] = None,
) -> Dict[str, Any]:
    """Runs a harness case (``aqwa-harness run``) and returns its ``summary.json`` content.

    ``case``: a path to a case file, a dict in the case-file schema (relative ``plugin`` paths
    resolve from the current directory), or ``None`` for the built-in default case. ``modes``:
    mooring modes to run (from ``"free"``, ``"conventional"``, ``"passive"``, ``"active"``;
    default: the case's). ``duration``: simulated seconds per sea state and mode (> 0; default:
    the case's). ``out``: output folder, written as the command line writes it (time series,
    plugin logs, plots, ``summary.json``); default: a temporary folder removed afterwards.
    ``progress``: show a tqdm bar (default: when tqdm is installed).

    Runs in a child process (the plugin holds one global run per process). Raises
    :class:`HarnessError` with the program's message for a bad case or a failed run.
    """
    with tempfile.TemporaryDirectory(prefix="fuzzymoor-run-") as tmp:
        tmp_path = Path(tmp)
        out_dir = Path(os.fspath(out)) if out is not None else tmp_path / "out"
        args = ["run"]
        case_file: Optional[Path] = None
        if case is not None:
            case_file = _spec_file(case, tmp_path, "case.json")
            args.append(str(case_file))
        args += ["--out", str(out_dir)]
        if modes is not None:
            if isinstance(modes, str):
                modes = [modes]
            args += ["--modes", ",".join(modes)]
        if duration is not None:
            args += ["--duration", repr(float(duration))]
        total, names = _case_progress_names(case_file, modes) if case_file else (0, [])
        bar = _tqdm(total or None, "aqwa-harness run", progress)
        try:
            _run_program(args, bar, (out_dir, names))
        finally:
            if bar is not None:
                bar.close()
        return json.loads((out_dir / "summary.json").read_text(encoding="utf-8"))


# ---------------------------------------------------------------------------------------------
# Studies


def _study_jobs(study_file: Path) -> List[Tuple[Dict[str, float], int]]:
    """The (condition, seed) jobs of a study in the program's job order: conditions in grid
    order (H4% outermost, heading innermost), seeds innermost."""
    try:
        grid = json.loads(study_file.read_text(encoding="utf-8")).get("grid", {})
    except (OSError, ValueError, AttributeError):
        return []  # the program reports the real error
    jobs = []
    for h4 in grid.get("h4", []):
        for tp in grid.get("tp", []):
            for heading in grid.get("heading", []):
                for seed in grid.get("seeds", []):
                    jobs.append(({"h4": h4, "tp": tp, "heading": heading}, seed))
    return jobs


def _job_label(condition: Mapping[str, float], seed: int) -> str:
    """A job as the program names it in messages."""
    return (
        f"H4% {condition['h4']} m, Tp {condition['tp']} s, heading {condition['heading']} deg, "
        f"seed {seed}"
    )


def _run_shard(study_text: str, index: int, count: int, harness: str) -> Dict[str, Any]:
    """A Dask task: runs shard ``index/count`` of the study (one job when ``count`` is the
    number of jobs) in a child process, in a temporary folder of the worker, and returns the
    shard's ``jobs.json`` content (its per-mode statistics)."""
    with tempfile.TemporaryDirectory(prefix="fuzzymoor-shard-") as tmp:
        study_file = Path(tmp) / "study.json"
        study_file.write_text(study_text, encoding="utf-8")
        out = Path(tmp) / "out"
        cmd = [harness, "study", str(study_file), "--shard", f"{index}/{count}", "--out", str(out)]
        proc = subprocess.run(cmd, capture_output=True, text=True, encoding="utf-8", errors="replace")
        if proc.returncode != 0:
            raise HarnessError(proc.stderr.strip() or proc.stdout.strip(), proc.returncode)
        return json.loads((out / "jobs.json").read_text(encoding="utf-8"))


def _study_local(study_file: Path, out_dir: Path, jobs: Optional[int], progress: Optional[bool]) -> None:
    """``aqwa-harness study`` on this machine, ``--jobs`` child processes at a time."""
    args = ["study", str(study_file), "--out", str(out_dir)]
    if jobs is not None:
        args += ["--jobs", str(int(jobs))]
    job_list = _study_jobs(study_file)
    names = [
        f"runs/{_condition_label(c)}/seed-{s}/summary.json" for c, s in job_list
    ]
    bar = _tqdm(len(names) or None, "aqwa-harness study", progress)
    try:
        _run_program(args, bar, (out_dir, names))
    finally:
        if bar is not None:
            bar.close()


def _number(v: float) -> str:
    """A number as Rust's ``Display`` writes it (``0.8``, ``9``, ``90``)."""
    f = float(v)
    return str(int(f)) if f.is_integer() else repr(f)


def _condition_label(c: Mapping[str, float]) -> str:
    """A condition's folder name under ``runs/``: ``h4-0.8m_tp-9s_heading-90deg``."""
    return f"h4-{_number(c['h4'])}m_tp-{_number(c['tp'])}s_heading-{_number(c['heading'])}deg"


def _study_dask(
    study_file: Path, out_dir: Path, client: Any, progress: Optional[bool], retries: Optional[int]
) -> None:
    """One Dask task per (condition, seed) job, then ``aqwa-harness study-merge`` here."""
    from distributed import as_completed

    harness = str(harness_program())
    text = study_file.read_text(encoding="utf-8")
    jobs = _study_jobs(study_file)
    n = len(jobs)
    if n == 0:
        # An empty or unreadable grid: let the program say what is wrong with the study file.
        _run_program(["study", str(study_file), "--shard", "1/1", "--out", str(out_dir / "check")])
        raise HarnessError(f"{study_file}: the study has no jobs")
    futures = {}
    for i, (condition, seed) in enumerate(jobs):
        fut = client.submit(
            _run_shard,
            text,
            i + 1,
            n,
            harness,
            key=f"fuzzymoor-study-job-{i + 1}-of-{n}-{os.getpid()}-{time.monotonic_ns()}",
            retries=retries,
            pure=False,
        )
        futures[fut] = (i, condition, seed)
    bar = _tqdm(n, "study jobs (dask)", progress)
    results: Dict[int, Dict[str, Any]] = {}
    failures: List[str] = []
    try:
        for fut in as_completed(list(futures)):
            i, condition, seed = futures[fut]
            try:
                results[i] = fut.result()
            except Exception as e:  # noqa: BLE001 -- reported by condition and seed below
                failures.append(f"job {_job_label(condition, seed)} failed: {e}")
            if bar is not None:
                bar.update(1)
    finally:
        if bar is not None:
            bar.close()
    if failures:
        raise HarnessError("; ".join(failures))
    shard_root = out_dir / "shards"
    shard_dirs = []
    for i in range(n):
        d = shard_root / f"job-{i + 1}"
        d.mkdir(parents=True, exist_ok=True)
        (d / "jobs.json").write_text(json.dumps(results[i], indent=2), encoding="utf-8")
        shard_dirs.append(str(d))
    _run_program(["study-merge", *shard_dirs, "--out", str(out_dir)])


def study(
    study: Union[PathLike, Mapping[str, Any]],
    *,
    jobs: Optional[int] = None,
    out: Optional[PathLike] = None,
    client: Any = None,
    retries: Optional[int] = None,
    progress: Optional[bool] = None,
) -> Dict[str, Any]:
    """Runs a study (``aqwa-harness study``) and returns its ``study.json`` content.

    ``study``: a path to a study file or a dict in the study-file schema (a case file without
    ``sea_states``, plus ``"grid": {"h4": [...], "tp": [...], "heading": [...], "seeds":
    [...]}``). ``out``: output folder (``study.json``, ``report.md``, ``runs/``); default: a
    temporary folder removed afterwards. ``progress``: show a tqdm bar of finished jobs
    (default: when tqdm is installed).

    Without ``client``, the study runs on this machine, ``jobs`` child processes at a time
    (default: the program's, one per core). With a ``dask.distributed.Client``, every
    (condition, seed) job is one Dask task that runs ``aqwa-harness study --shard I/N`` (N =
    number of jobs) in its own child process on a worker and returns its per-mode statistics;
    the client merges them with ``aqwa-harness study-merge``. Seeds are derived from the
    condition and seed only, so the result equals the local one (apart from wall-clock times,
    ``run_info`` and file paths). Failed tasks are retried up to ``retries`` times (Dask's
    ``retries``); a job that keeps failing raises :class:`HarnessError` naming its condition
    and seed. Workers need the ``aqwa-harness`` program at the same path (or on ``PATH``) and
    the files the study names.
    """
    with tempfile.TemporaryDirectory(prefix="fuzzymoor-study-") as tmp:
        tmp_path = Path(tmp)
        out_dir = Path(os.fspath(out)) if out is not None else tmp_path / "out"
        study_file = _spec_file(study, tmp_path, "study.json")
        if client is None:
            _study_local(study_file, out_dir, jobs, progress)
        else:
            if not isinstance(study, Mapping):
                # Workers get the study as text: resolve its relative paths from its folder.
                data = json.loads(study_file.read_text(encoding="utf-8"))
                data = _absolute_plugin_paths(data, study_file.resolve().parent)
                study_file = tmp_path / "study.json"
                study_file.write_text(json.dumps(data, indent=2), encoding="utf-8")
            _study_dask(study_file, out_dir, client, progress, retries)
        return json.loads((out_dir / "study.json").read_text(encoding="utf-8"))


if __name__ == "__main__":  # pragma: no cover - manual use
    print(harness_program())
    sys.exit(0)

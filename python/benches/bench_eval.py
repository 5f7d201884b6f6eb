"""Cost per row of ``Fis.eval`` on a 10^5-row array, against ``fis bench`` (ns/eval) on the same
rows (one pass of each per round, alternately, the best of ``--repeat`` rounds), and against
pyfuzzylite's vectorised evaluation and scikit-fuzzy's ControlSystem, measured the same way (the
best of several timed passes over the same array, after one warm-up pass).

Usage::

    python python/benches/bench_eval.py MODEL.fis [--fll MODEL.fll] [--rows 100000]
        [--repeat 5] [--fis target/release/fis]

``--fll`` is the same model in fuzzylite's FLL format (for pyfuzzylite; default: MODEL.fll
beside the .fis, else bench.fll in its folder). pyfuzzylite and scikit-fuzzy are measured only
when installed (``pip install pyfuzzylite scikit-fuzzy``). The scikit-fuzzy model is built from
the .fis text (triangular MFs, AND rules of weight 1 only, as the benchmark model has) on a
101-point output universe, MATLAB's default grid; it takes milliseconds per row, so it is timed
on the first ``--skfuzzy-rows`` rows only (one pass after the warm-up).
"""

from __future__ import annotations

import argparse
import re
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

import fuzzymoor


def best_seconds(fn, repeat: int) -> float:
    """The best wall time of ``repeat`` calls of ``fn`` after one warm-up call."""
    fn()
    best = float("inf")
    for _ in range(repeat):
        t = time.perf_counter()
        fn()
        best = min(best, time.perf_counter() - t)
    return best


def fis_bench_ns(program: Path, model: Path, csv: Path) -> float:
    """``fis bench --repeat 1``'s ns/eval on the rows of ``csv`` (its last line)."""
    out = subprocess.run(
        [str(program), "bench", str(model), str(csv), "--repeat", "1"],
        capture_output=True,
        text=True,
        check=True,
    ).stdout
    m = re.search(r"([0-9.]+) ns/eval\s*$", out.strip())
    if not m:
        raise RuntimeError(f"unexpected fis bench output: {out}")
    return float(m.group(1))


def engine_vs_cli(fis, program: Path, model: Path, x: np.ndarray, repeat: int) -> tuple[float, float]:
    """Best ns/row of ``Fis.eval`` and best ns/eval of ``fis bench`` on the same rows, timed
    alternately (one pass each per round, ``repeat`` rounds), so both see the same machine load."""
    py, cli = [], []
    with tempfile.TemporaryDirectory() as tmp:
        csv = Path(tmp) / "in.csv"
        np.savetxt(csv, x, delimiter=",", fmt="%.17g")
        fis.eval(x)
        for _ in range(repeat):
            t = time.perf_counter()
            fis.eval(x)
            py.append((time.perf_counter() - t) / len(x) * 1e9)
            cli.append(fis_bench_ns(program, model, csv))
    return min(py), min(cli)


def pyfuzzylite_ns(fll: Path, x: np.ndarray, repeat: int) -> tuple[float, np.ndarray] | None:
    """pyfuzzylite's vectorised evaluation (one ``process()`` over arrays of inputs)."""
    try:
        import fuzzylite as fl
    except ImportError:
        return None
    engine = fl.FllImporter().from_file(str(fll))

    def run():
        for i, v in enumerate(engine.input_variables):
            v.value = x[:, i]
        engine.process()
        return np.column_stack([np.asarray(o.value, dtype=float) for o in engine.output_variables])

    s = best_seconds(run, repeat)
    return s / len(x) * 1e9, run()


def skfuzzy_ns(fis_text: str, x: np.ndarray, repeat: int) -> tuple[float, np.ndarray] | None:
    """scikit-fuzzy's ControlSystemSimulation with array inputs (its vectorised path)."""
    try:
        import skfuzzy as fuzz
        from skfuzzy import control as ctrl
    except ImportError:
        return None
    sections = dict(re.findall(r"\[(\w+)\]\n(.*?)(?=\n\[|\Z)", fis_text, re.S))

    def variable(body, cls):
        name = re.search(r"Name='([^']*)'", body).group(1)
        lo, hi = map(float, re.search(r"Range=\[([^\]]*)\]", body).group(1).split())
        var = cls(np.linspace(lo, hi, 101), name)
        terms = re.findall(r"MF\d+='([^']*)':'trimf',\[([^\]]*)\]", body)
        for term, params in terms:
            var[term] = fuzz.trimf(var.universe, [float(p) for p in params.split()])
        return var, [t for t, _ in terms]

    ins = [variable(sections[f"Input{i}"], ctrl.Antecedent) for i in (1, 2)]
    out, out_terms = variable(sections["Output1"], ctrl.Consequent)
    out.defuzzify_method = "centroid"
    rules = []
    for line in sections["Rules"].strip().splitlines():
        a, b, c = map(int, re.match(r"\s*(\d+) (\d+), (\d+)", line).groups())
        rules.append(
            ctrl.Rule(ins[0][0][ins[0][1][a - 1]] & ins[1][0][ins[1][1][b - 1]], out[out_terms[c - 1]])
        )
    sim = ctrl.ControlSystemSimulation(ctrl.ControlSystem(rules), flush_after_run=1)

    def run():
        sim.input[ins[0][0].label] = x[:, 0]
        sim.input[ins[1][0].label] = x[:, 1]
        sim.compute()
        return np.asarray(sim.output[out.label], dtype=float).reshape(-1, 1)

    s = best_seconds(run, repeat)
    return s / len(x) * 1e9, run()


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("model", type=Path)
    ap.add_argument("--fll", type=Path)
    ap.add_argument("--rows", type=int, default=100_000)
    ap.add_argument("--repeat", type=int, default=5)
    ap.add_argument(
        "--skfuzzy-rows", type=int, default=2000,
        help="rows for scikit-fuzzy, which takes milliseconds per row (default 2000)",
    )
    ap.add_argument("--fis", type=Path, default=Path(fuzzymoor._native.SOURCE_TREE) / "target/release/fis")
    a = ap.parse_args()

    fis = fuzzymoor.Fis.read(a.model)
    lo = np.array([r[0] for r in fis.input_ranges])
    hi = np.array([r[1] for r in fis.input_ranges])
    x = np.random.default_rng(2024).uniform(lo, hi, size=(a.rows, len(lo)))
    y = fis.eval(x)
    py_ns, cli_ns = engine_vs_cli(fis, a.fis, a.model, x, a.repeat)
    print(f"model {a.model.name}: {a.rows} rows, best of {a.repeat} passes")
    print(f"fuzzymoor Fis.eval      {py_ns:10.1f} ns/row")
    print(f"fis bench (same rows)   {cli_ns:10.1f} ns/eval   Fis.eval / fis bench = {py_ns / cli_ns:.2f}")

    fll = a.fll or next((p for p in (a.model.with_suffix(".fll"), a.model.parent / "bench.fll") if p.is_file()), None)
    for label, res in (
        ("pyfuzzylite (vectorised)", pyfuzzylite_ns(fll, x, a.repeat) if fll else None),
        ("scikit-fuzzy (arrays)", skfuzzy_ns(a.model.read_text(), x[: a.skfuzzy_rows], 1)),
    ):
        if res is None:
            print(f"{label:24s} not installed (or no .fll model)")
            continue
        ns, their_y = res
        dev = np.nanmax(np.abs(their_y - y[: len(their_y)]))
        print(f"{label:24s} {ns:10.1f} ns/row   = {ns / py_ns:.1f} x Fis.eval   max |dy| vs Fis.eval {dev:.1e}")
    return 0


if __name__ == "__main__":
    sys.exit(main())

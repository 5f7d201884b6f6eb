"""The reference corpus: every evaluable model equals its ``.ref.csv`` (within the Rust
conformance test's tolerance, 1e-10 x output range), and ``Fis.eval`` is bit-identical to what
``fis eval`` prints for every model."""

import subprocess
import warnings

import numpy as np
import pytest

import fuzzymoor

#: Octave-dialect files MATLAB cannot evaluate (hedges, einstein/hamacher operators).
OCTAVE_ONLY = {"oct_investment_portfolio", "oct_sugeno_tip_calculator"}
#: Tolerance of the reference comparison, relative to each output's range (as in Rust).
TOL = 1e-10


def corpus_models(corpus):
    files = sorted(corpus.glob("*.fis")) + sorted((corpus / "synthetic").glob("*.fis"))
    assert len(files) >= 44, f"corpus incomplete: {len(files)} files"
    return files


def evaluable(corpus):
    """(path, Fis) of every model this package can evaluate: not Octave-only, no custom
    functions (those need Rust implementations registered; see test_errors)."""
    out = []
    for path in corpus_models(corpus):
        if path.stem in OCTAVE_ONLY:
            continue
        try:
            out.append((path, fuzzymoor.Fis.read(path)))
        except fuzzymoor.FisError as e:
            assert "custom" in str(e), f"{path.name}: {e}"
    return out


def read_ref(path, n_in):
    data = np.genfromtxt(path, delimiter=",", skip_header=1, ndmin=2)
    return data[:, :n_in], data[:, n_in:]


def test_every_evaluable_model_matches_its_reference(corpus):
    models = evaluable(corpus)
    assert len(models) == 41, [p.name for p, _ in models]  # 42 in Rust, minus custtip (custom)
    for path, fis in models:
        x, want = read_ref(path.with_suffix(".ref.csv"), len(fis.inputs))
        assert len(x) == 50, path.name
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", fuzzymoor.FisWarning)
            y = fis.eval(x)
        assert y.shape == want.shape, path.name
        for j, (lo, hi) in enumerate(fis.output_ranges):
            scale = hi - lo if hi > lo else 1.0
            err = np.abs(y[:, j] - want[:, j]) / scale
            assert np.all(err <= TOL), f"{path.name} output {j}: max |err|/range {err.max():e}"


def parse_g17(text):
    """The numbers `fis eval` prints (%.17g; NaN/Inf/-Inf), which read back exactly."""
    rows = [line.split(",") for line in text.splitlines() if line.strip()]
    return np.array([[float(v) for v in r] for r in rows], dtype=np.float64)


def test_eval_is_bit_identical_to_the_cli(corpus, fis_program):
    for path, fis in evaluable(corpus):
        inputs = path.with_suffix(".in.csv")
        proc = subprocess.run(
            [str(fis_program), "eval", str(path), str(inputs)], capture_output=True, text=True
        )
        assert proc.returncode == 0, proc.stderr
        want = parse_g17(proc.stdout)
        x = np.loadtxt(inputs, delimiter=",", ndmin=2)
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", fuzzymoor.FisWarning)
            y = fis.eval(x)
        assert y.shape == want.shape, path.name
        same = (y == want) | (np.isnan(y) & np.isnan(want))
        assert same.all(), f"{path.name}: {np.argwhere(~same)[:3]}"
        assert np.array_equal(np.signbit(y), np.signbit(want)), path.name


@pytest.mark.parametrize("points", [11, 1001])
def test_points_match_the_cli(corpus, fis_program, points):
    path = corpus / "tipper.fis"
    inputs = path.with_suffix(".in.csv")
    proc = subprocess.run(
        [str(fis_program), "eval", str(path), str(inputs), "--points", str(points)],
        capture_output=True,
        text=True,
        check=True,
    )
    y = fuzzymoor.Fis.read(path).eval(np.loadtxt(inputs, delimiter=",", ndmin=2), points=points)
    assert y.tobytes() == parse_g17(proc.stdout).tobytes()

"""The Fis API: introspection, shapes, dtypes, trace, diagnostics, round trip, plot, GIL."""

import pickle
import threading
import warnings
from pathlib import Path

import numpy as np
import pytest

import fuzzymoor


def grid_inputs(fis, n=7):
    """An (n*n, 2) grid over the first two input ranges (plus one point outside)."""
    (a, b), (c, d) = fis.input_ranges[:2]
    g = np.array([[x, y] for x in np.linspace(a, b, n) for y in np.linspace(c, d, n)])
    return g


def test_introspection(fis5):
    assert fis5.name == "active_mooring_5x5"
    assert fis5.type == "mamdani"
    assert fis5.inputs == ["SD", "rate"]
    assert fis5.outputs == ["Damp", "Resilience"]
    assert fis5.input_ranges == [(0.0, 1.5), (-1.0, 1.0)]
    assert fis5.output_ranges == [(0.0, 1.0), (0.0, 1.0)]
    assert fis5.num_rules == 25
    assert "active_mooring_5x5" in repr(fis5)
    assert fis5.summary().splitlines()[0].split() == ["Name:", "active_mooring_5x5"]


def test_sugeno_type(corpus):
    assert fuzzymoor.Fis.read(corpus / "fpeaks.fis").type == "sugeno"


def test_shapes(fis5):
    x = grid_inputs(fis5)
    y = fis5.eval(x)
    assert y.shape == (len(x), 2) and y.dtype == np.float64
    one = fis5.eval(x[3])
    assert one.shape == (2,)
    assert one.tobytes() == y[3].tobytes()
    assert fis5.eval(np.zeros((0, 2))).shape == (0, 2)


def test_orders_dtypes_and_views_give_identical_bits(fis5):
    x = grid_inputs(fis5)
    y = fis5.eval(x)
    assert fis5.eval(np.asfortranarray(x)).tobytes() == y.tobytes()
    # A strided, non-contiguous view.
    wide = np.zeros((len(x), 4))
    wide[:, ::2] = x
    assert fis5.eval(wide[:, ::2]).tobytes() == y.tobytes()
    assert fis5.eval(x.tolist()).tobytes() == y.tobytes()
    xi = np.array([[1, 0], [0, 1]], dtype=np.int32)
    assert fis5.eval(xi).tobytes() == fis5.eval(xi.astype(np.float64)).tobytes()
    x32 = x.astype(np.float32)
    assert fis5.eval(x32).tobytes() == fis5.eval(x32.astype(np.float64)).tobytes()


def test_points_changes_the_mamdani_grid(fis5):
    x = grid_inputs(fis5)
    assert not np.array_equal(fis5.eval(x, points=11), fis5.eval(x))
    assert np.array_equal(fis5.eval(x, points=101), fis5.eval(x))
    for bad in (1, 0, -5, 10**7):
        with pytest.raises(ValueError, match="points must be an integer in 2..=1000000"):
            fis5.eval(x, points=bad)


def test_trace_gives_rule_strengths(fis5):
    x = grid_inputs(fis5)
    y, w = fis5.eval(x, trace=True)
    assert w.shape == (len(x), 25)
    assert y.tobytes() == fis5.eval(x).tobytes()
    # AND = min of the antecedent degrees, times the weight (1 in this file): at the centre of
    # SD 'okay' (0.5) and rate 'zero' (0.0) only rule (okay, zero) fires, fully.
    y1, w1 = fis5.eval([0.5, 0.0], trace=True)
    assert w1.shape == (25,)
    assert sorted(w1)[-1] == 1.0 and np.count_nonzero(w1) == 1
    assert np.all((w >= 0) & (w <= 1))


def test_diagnostics_counts(fis5):
    x = np.array([[0.5, 0.0], [2.0, 0.0], [2.0, 5.0], [np.nan, 0.0]])
    d = fis5.diagnostics(x)
    assert d == {"rows": 4, "inputs_out_of_range": 3, "no_rule_fired": 0, "empty_outputs": 0}
    with pytest.warns(fuzzymoor.FisWarning, match="3 input value"):
        fis5.eval(x)


def test_no_rule_fired_is_counted(corpus):
    fis = fuzzymoor.Fis.read(corpus / "synthetic" / "syn_no_fire.fis")
    x = np.loadtxt(corpus / "synthetic" / "syn_no_fire.in.csv", delimiter=",", ndmin=2)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", fuzzymoor.FisWarning)
        d = fis.diagnostics(x)
    assert d["rows"] == len(x) and d["no_rule_fired"] > 0


def test_clean_eval_does_not_warn(fis5):
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        fis5.eval(grid_inputs(fis5))


def test_to_fis_round_trips_exactly(corpus, fis5):
    files = sorted(corpus.glob("*.fis")) + sorted((corpus / "synthetic").glob("*.fis"))
    checked = 0
    for path in [*files]:
        try:
            fis = fuzzymoor.Fis.read(path)
        except fuzzymoor.FisError:
            continue  # custom functions: cannot load here (tested in test_errors)
        text = fis.to_fis()
        again = fuzzymoor.Fis.from_string(text)
        assert again == fis, path.name
        assert again.to_fis() == text, path.name
        checked += 1
    assert checked == 41  # 44 files minus custtip (custom functions) and the 2 Octave-only ones
    assert fis5 != fuzzymoor.Fis.read(Path(fuzzymoor._native.SOURCE_TREE) / "fis" / "active_mooring_7x7.fis")


def test_pickle_round_trip(fis5):
    again = pickle.loads(pickle.dumps(fis5))
    assert again == fis5
    x = grid_inputs(fis5)
    assert again.eval(x).tobytes() == fis5.eval(x).tobytes()


def test_plot_writes_the_fis_plot_svgs(tmp_path, fis5, root, fis_program):
    import subprocess

    paths = fis5.plot(tmp_path / "py")
    names = sorted(Path(p).name for p in paths)
    assert names == [
        "active_mooring_5x5_input1_SD.svg",
        "active_mooring_5x5_input2_rate.svg",
        "active_mooring_5x5_output1_Damp.svg",
        "active_mooring_5x5_output2_Resilience.svg",
        "active_mooring_5x5_surface1_Damp.svg",
        "active_mooring_5x5_surface2_Resilience.svg",
    ]
    cli = tmp_path / "cli"
    subprocess.run(
        [str(fis_program), "plot", str(root / "fis" / "active_mooring_5x5.fis"), "--out", str(cli)],
        check=True,
        capture_output=True,
    )
    for p in paths:
        assert Path(p).read_bytes() == (cli / Path(p).name).read_bytes(), p
        assert "<svg" in Path(p).read_text()
    with pytest.raises(ValueError, match="two different input numbers"):
        fis5.plot(tmp_path, inputs=(1, 1))


def test_eval_releases_the_gil(fis5):
    """A Python thread keeps running while the main thread is inside eval: with the GIL held
    for the whole call it could not tick between the call's start and end at all."""
    import time

    x = np.random.default_rng(1).uniform([0, -1], [1.5, 1], size=(1_000_000, 2))
    stamps = []
    done = threading.Event()

    def ticker():
        while not done.is_set():
            stamps.append(time.perf_counter())
            done.wait(0.001)

    t = threading.Thread(target=ticker)
    t.start()
    try:
        time.sleep(0.01)
        start = time.perf_counter()
        fis5.eval(x)
        end = time.perf_counter()
    finally:
        done.set()
        t.join()
    inside = [s for s in stamps if start < s < end]
    assert len(inside) >= 3, (len(inside), end - start)


def test_threads_share_one_fis(fis5):
    x = grid_inputs(fis5, 31)
    want = fis5.eval(x)
    out = [None] * 4

    def work(i):
        out[i] = fis5.eval(x)

    ts = [threading.Thread(target=work, args=(i,)) for i in range(4)]
    for t in ts:
        t.start()
    for t in ts:
        t.join()
    assert all(o.tobytes() == want.tobytes() for o in out)


def test_public_names_have_docstrings():
    for name in fuzzymoor.__all__:
        obj = getattr(fuzzymoor, name)
        if isinstance(obj, str):
            continue
        assert (obj.__doc__ or "").strip(), name
    for name in ("read", "from_string", "eval", "diagnostics", "to_fis", "plot", "name", "type",
                 "inputs", "outputs", "input_ranges", "output_ranges", "num_rules"):
        assert (getattr(fuzzymoor.Fis, name).__doc__ or "").strip(), name
    for name in fuzzymoor.harness.__all__:
        assert (getattr(fuzzymoor.harness, name).__doc__ or "").strip(), name
    stub = Path(fuzzymoor.__file__).with_name("_native.pyi")
    assert stub.is_file() and Path(fuzzymoor.__file__).with_name("py.typed").is_file()

"""Errors: malformed models raise FisError (a ValueError) with FILE:LINE:, bad arrays raise
ValueError naming the expected shape, never a crash."""

import re

import numpy as np
import pytest

import fuzzymoor

GOOD = (
    "[System]\nName='t'\nType='mamdani'\nNumInputs=1\nNumOutputs=1\nNumRules=2\n"
    "AndMethod='min'\nOrMethod='max'\nImpMethod='min'\nAggMethod='max'\nDefuzzMethod='centroid'\n\n"
    "[Input1]\nName='x'\nRange=[0 10]\nNumMFs=2\nMF1='lo':'trimf',[-10 0 10]\nMF2='hi':'trimf',[0 10 20]\n\n"
    "[Output1]\nName='y'\nRange=[0 1]\nNumMFs=2\nMF1='lo':'trimf',[-1 0 1]\nMF2='hi':'trimf',[0 1 2]\n\n"
    "[Rules]\n1, 1 (1) : 1\n2, 2 (1) : 1\n"
)


def test_fis_error_is_a_value_error():
    assert issubclass(fuzzymoor.FisError, ValueError)


@pytest.mark.parametrize(
    "bad, line, cause",
    [
        (GOOD.replace("Range=[0 10]", "Range=[0 ten]"), 15, "bad number"),
        (GOOD.replace("MF2='hi':'trimf',[0 10 20]", "MF2='hi':'triangle',[0 10 20]"), 18, "did you mean 'trimf'"),
        (GOOD.replace("2, 2 (1) : 1", "2, 3 (1) : 1"), 29, "index out of range"),
        (GOOD.replace("NumRules=2", "NumRules=two"), 6, "bad"),
        (GOOD.replace("[Rules]", "[Rulez]"), 27, "unknown section"),
    ],
)
def test_malformed_text_names_file_and_line(bad, line, cause):
    with pytest.raises(fuzzymoor.FisError) as e:
        fuzzymoor.Fis.from_string(bad, "model.fis")
    msg = str(e.value)
    assert msg.startswith(f"model.fis:{line}: "), msg
    assert cause in msg, msg


def test_malformed_file_names_its_path(tmp_path):
    p = tmp_path / "broken.fis"
    p.write_text(GOOD.replace("MF1='lo':'trimf',[-10 0 10]", "MF1='lo':'trimf',[10 0 -10]"))
    with pytest.raises(fuzzymoor.FisError) as e:
        fuzzymoor.Fis.read(p)
    assert re.match(re.escape(str(p)) + r":\d+: ", str(e.value)), str(e.value)


def test_missing_file_and_directory(tmp_path):
    with pytest.raises(fuzzymoor.FisError, match="cannot read file"):
        fuzzymoor.Fis.read(tmp_path / "nope.fis")
    with pytest.raises(fuzzymoor.FisError, match="not a regular file"):
        fuzzymoor.Fis.read(tmp_path)


def test_custom_functions_are_a_clear_error(corpus):
    with pytest.raises(fuzzymoor.FisError, match="custom MATLAB functions cannot run here"):
        fuzzymoor.Fis.read(corpus / "custtip.fis")


def test_binary_file_is_a_fis_error(tmp_path):
    p = tmp_path / "x.fis"
    p.write_bytes(b"MATLAB 5.0 MAT-file\x00\x01\x02\xff")
    with pytest.raises(fuzzymoor.FisError, match="not a text .fis file"):
        fuzzymoor.Fis.read(p)


def test_good_text_loads():
    fis = fuzzymoor.Fis.from_string(GOOD)
    assert fis.eval([5.0]).tolist() == pytest.approx([0.5])


@pytest.mark.parametrize(
    "x, what",
    [
        (np.zeros((3, 2)), r"got shape \(3, 2\)"),
        (np.zeros(3), r"got shape \(3,\)"),
        (np.zeros((2, 1, 1)), r"got shape \(2, 1, 1\)"),
        (np.float64(1.0), r"got shape \(\)"),
        ([["a"]], "got dtype <U1"),
        (np.array([[1 + 2j]]), "got dtype complex128"),
        (np.array([[None]], dtype=object), "got dtype object"),
        ([[1.0], [2.0, 3.0]], "cannot read as an array"),
        ("abc", "got dtype <U3"),
    ],
)
def test_bad_arrays_name_the_expected_shape(x, what):
    fis = fuzzymoor.Fis.from_string(GOOD)
    with pytest.raises(ValueError, match=what) as e:
        fis.eval(x)
    assert r"(n, 1) or (1,)" in str(e.value)
    assert not isinstance(e.value, fuzzymoor.FisError)
    with pytest.raises(ValueError, match=what):
        fis.diagnostics(x)

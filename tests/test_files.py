"""Atomic writes: a failed write leaves the old file and no temporary."""

import json
import math
import os

import pytest

from tlfm._files import atomic_write, write_json, write_text


def test_text_and_json_are_written_with_the_usual_permissions(tmp_path):
    text_path, json_path = tmp_path / "a.csv", tmp_path / "m.json"
    write_text(text_path, "x,y\r\n1,2\n")
    write_json(json_path, {"iae": 0.25, "runs": [1, 2]})
    assert text_path.read_bytes() == b"x,y\r\n1,2\n"          # newlines as given
    assert json.loads(json_path.read_text()) == {"iae": 0.25, "runs": [1, 2]}
    mask = os.umask(0)
    os.umask(mask)
    assert (json_path.stat().st_mode & 0o777) == 0o666 & ~mask
    assert sorted(p.name for p in tmp_path.iterdir()) == ["a.csv", "m.json"]


def test_json_refuses_non_finite_numbers_and_keeps_the_old_file(tmp_path):
    path = tmp_path / "metrics.json"
    write_json(path, {"peak": 1.0})
    with pytest.raises(ValueError, match=r"metrics\.json: Out of range float"):
        write_json(path, {"peak": math.inf})
    assert json.loads(path.read_text()) == {"peak": 1.0}
    assert [p.name for p in tmp_path.iterdir()] == ["metrics.json"]


def test_a_write_that_fails_midway_removes_its_temporary(tmp_path):
    path = tmp_path / "fig.png"
    path.write_bytes(b"old")

    def half_then_fail(tmp):
        with open(tmp, "wb") as fh:
            fh.write(b"ha")
        raise OSError("disk full")

    with pytest.raises(OSError, match="disk full"):
        atomic_write(path, half_then_fail)
    assert path.read_bytes() == b"old"
    assert [p.name for p in tmp_path.iterdir()] == ["fig.png"]

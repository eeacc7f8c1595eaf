"""``tlfm replay`` and ``tlfm identify``, and the identified readings of the rig.

The commands are glue: their tests check that the set they write is whole
and holds what the library functions give (the functions' own tests are in
test_replay_identify.py), and that every bad argument is refused before
any work, naming it.  The readings are checked against their recordings:
replayed on the validation window they state, they give the RMS errors
they state.
"""

import json
import math

import numpy as np
import pytest

import tlfm
from tlfm.cli import main
from tlfm.readings import READINGS, READINGS_FOLDER, quanser_reading, write_reading


def test_replay_writes_the_replay_as_one_set(tmp_path, capsys):
    out = tmp_path / "replay"
    assert main(["replay", "quanser-2011-full-state:0-1.5", "--out", str(out)]) == 0
    assert sorted(p.name for p in out.iterdir()) == [
        "metrics.json", "metrics.txt", "replay.png", "run.json", "simulated.npz"]
    rec = tlfm.recordings.quanser_2011_full_state().window(0, 1.5)
    direct = tlfm.replay(rec, tlfm.quanser_lqr_controller())
    written = tlfm.recordings.load(out / "simulated.npz")
    assert written.channels == direct.simulated.channels
    for c in written.channels:
        assert np.array_equal(written[c], direct.simulated[c]), c
    metrics = json.loads((out / "metrics.json").read_text())
    assert metrics["errors"]["theta[0]"]["rms"] == direct.metrics.errors["theta[0]"]["rms"]
    manifest = json.loads((out / "run.json").read_text())
    assert manifest["command"] == "tlfm replay" and "replay.png" in manifest["files"]
    assert direct.metrics.table() in capsys.readouterr().out


def test_identify_writes_parameters_that_load(tmp_path):
    out = tmp_path / "fit"
    status = main(["identify", "quanser-2011-full-state:0-1.5", "--free", "Beq2",
                   "--validate", "quanser-2011-full-state:1.5-3", "--workers", "1",
                   "--out", str(out)])
    assert status == 0
    names = sorted(p.name for p in out.iterdir())
    assert names == ["fit.json", "fit_0.png", "params.json", "report.txt", "run.json",
                     "validation_1.png"]
    params = tlfm.TLFMParameters.load(out / "params.json")
    fit = json.loads((out / "fit.json").read_text())
    assert fit["free"] == ["Beq2"] and params.Beq2 != 1.5
    assert params.replace(Beq2=1.5) == tlfm.TLFMParameters.quanser_2dsfl()
    assert len(fit["validation"]) == 1


@pytest.mark.parametrize("argv, match", [
    (["replay", "no-such-run"], "neither a bundled run"),
    (["replay", "quanser-2011-full-state:5-3"], "window"),
    (["replay", "quanser-2011-full-state:0-99"], "window"),
    (["replay", "quanser-2011-full-state", "--reading", "unit-2011", "--params", "p.json"],
     "not both"),
    (["replay", "quanser-2011-full-state", "--params", "missing.json"], "missing.json"),
    (["identify", "quanser-2011-full-state:0-1", "--free", "Beq9"], "Beq9"),
])
def test_bad_arguments_are_refused_before_any_work(tmp_path, capsys, argv, match):
    out = tmp_path / "never"
    with pytest.raises(SystemExit) as exc:
        main([*argv, "--out", str(out)])
    assert exc.value.code == 2
    assert match in capsys.readouterr().err
    assert not out.exists()


def test_a_bad_controller_name_is_refused_by_the_parser(capsys):
    with pytest.raises(SystemExit) as exc:
        main(["replay", "quanser-2011-full-state", "--controller", "pid"])
    assert exc.value.code == 2 and "--controller" in capsys.readouterr().err


@pytest.mark.parametrize("reading", READINGS[1:])
def test_each_reading_replays_as_its_file_says(reading):
    # The file states the window it was validated on and the RMS errors
    # there; replaying that window with the reading gives them again (the
    # same computation on any machine up to the integrator's rounding: 1e-6
    # of each error), and they are not those of the data sheet.
    document = quanser_reading(reading)
    params = tlfm.TLFMParameters.quanser_2dsfl(reading=reading)
    call = document["validated_on"]["run"]
    t0, t1 = document["validated_on"]["window"]
    assert call == {"unit-2011": "quanser_2011_full_state()",
                    "unit-2026": "unit_2026_full_state()"}[reading]
    rec = getattr(tlfm.recordings, call.rstrip("()"))()
    run = tlfm.replay(rec.window(t0, t1), tlfm.quanser_lqr_controller(), params)
    sheet = tlfm.replay(rec.window(t0, t1), tlfm.quanser_lqr_controller())
    for c, rms in document["validation_rms"].items():
        assert run.metrics.errors[c]["rms"] == pytest.approx(rms, rel=1e-6), c
    assert any(not math.isclose(sheet.metrics.errors[c]["rms"], rms, rel_tol=1e-3)
               for c, rms in document["validation_rms"].items())
    # every fitted field has a positive standard error, and only those differ
    sheet_params = tlfm.TLFMParameters.quanser_2dsfl()
    changed = {f for f in params.field_names()
               if getattr(params, f) != getattr(sheet_params, f)}
    assert changed <= set(document["stderr"])
    assert all(v > 0 for v in document["stderr"].values())


@pytest.mark.parametrize("reading", READINGS[1:])
def test_a_reading_written_again_is_its_file(reading, tmp_path):
    # The bundled file, read and written back, is the same document (read
    # as JSON from the file itself, not through the reader).
    bundled = json.loads((READINGS_FOLDER / f"quanser-2dsfl-{reading}.json").read_text())
    parts = {k: v for k, v in bundled.items()
             if k not in ("format", "parameters", "made_by")}
    path = tmp_path / "reading.json"
    write_reading(path, tlfm.TLFMParameters.quanser_2dsfl(reading=reading),
                  made_by=bundled["made_by"], **parts)
    assert json.loads(path.read_text()) == bundled
    # A part missing or unknown is refused, naming it, and nothing written.
    for bad in ({k: v for k, v in parts.items() if k != "stderr"},
                {**parts, "comment": "no such part"}):
        with pytest.raises(ValueError, match="stderr|comment"):
            write_reading(tmp_path / "bad.json", tlfm.TLFMParameters(),
                          made_by="a test", **bad)
    with pytest.raises(TypeError, match="parameters"):
        write_reading(tmp_path / "bad.json", bundled["parameters"], made_by="a test",
                      **parts)
    assert not (tmp_path / "bad.json").exists()


def test_a_reading_is_refused_with_another_stiffness():
    with pytest.raises(ValueError, match="stiffness"):
        tlfm.TLFMParameters.quanser_2dsfl("experimental", reading="unit-2011")
    with pytest.raises(ValueError, match="reading"):
        tlfm.TLFMParameters.quanser_2dsfl(reading="unit-1999")

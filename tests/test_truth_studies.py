"""The studies and ``tlfm compare`` with a truth arm (``--truth-modes``, ``--truth-shapes``)."""

import numpy as np
import pytest

import tlfm
from tlfm.cli import build_parser
from tlfm.studies.comparison import ComparisonStudy
from tlfm.studies.rig import RigStudy


def test_compare_parses_the_truth_and_refuses_bad_values(capsys):
    args = build_parser().parse_args(["compare", "--truth-modes", "4",
                                      "--truth-shapes", "clamped-mass"])
    assert (args.truth_modes, args.truth_shapes) == (4, "clamped-mass")
    for bad in (["--truth-modes", "0"], ["--truth-shapes", "pinned"]):
        with pytest.raises(SystemExit):
            build_parser().parse_args(["compare", *bad])
        assert bad[0] in capsys.readouterr().err


def test_rig_study_runs_its_laws_on_the_truth():
    study = RigStudy(t_final=3.0, controllers=("pd",), truth_modes=3,
                     truth_shapes="clamped-mass")
    run = study.scenario()
    assert run.scenario.plant().n_modes == 3
    assert run.estimator().model.n_modes == 2
    with pytest.raises(ValueError, match="truth_shapes must be one of"):
        RigStudy(t_final=3.0, truth_shapes="free")
    with pytest.raises(ValueError, match="truth_modes"):
        RigStudy(t_final=3.0, truth_modes=-1)


def test_comparison_study_on_a_four_mode_clamped_mass_arm():
    # The damped law on its 2-mode clamped-free model, on the nominal arm of
    # 4 clamped-mass modes: it tracks as on the 2-mode arm (the page's
    # finding, computed again here).
    truth = tlfm.paper_scenario(t_final=4.0, truth_modes=4, truth_shapes="clamped-mass")
    study = ComparisonStudy(scenario=truth, controllers=("backstepping-damped",))
    today = ComparisonStudy(scenario=tlfm.paper_scenario(t_final=4.0),
                            controllers=("backstepping-damped",))
    sample = {"controller": "backstepping-damped", "disturbance": "none"}
    a, b = study(sample), today(sample)
    assert a["status"] == b["status"] == "completed"
    assert np.isfinite(a["max_error_after_2s"])
    assert a["max_error_after_2s"] < 2 * b["max_error_after_2s"]


def test_comparison_report_names_the_truth():
    from tlfm.studies import comparison_text
    study = ComparisonStudy(scenario=tlfm.paper_scenario(t_final=3.0, truth_modes=3),
                            controllers=("pd",))
    text = comparison_text(tlfm.run_comparison(samples=0, workers=1, study=study))
    assert ("the arm (truth): 3 clamped-free modes per link; the laws on 2 "
            "clamped-free modes") in text
    plain = ComparisonStudy(scenario=tlfm.paper_scenario(t_final=3.0), controllers=("pd",))
    assert "truth" not in comparison_text(tlfm.run_comparison(samples=0, workers=1,
                                                              study=plain))

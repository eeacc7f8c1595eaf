"""The comparison's report: the text ``tlfm compare`` prints, and its files."""

from __future__ import annotations

import os

from .._files import save_figure, write_text
from .._labels import METRICS, STUDY_DISTURBANCES
from .._validation import check_choice
from ..parameters import PERTURBATION_RANGES
from .output import (FIGURE_FORMATS, check_output_directory, run_manifest,
                     staged_directory)
from .tables import csv_text, format_number, format_table

__all__ = ["comparison_text", "write_comparison"]


def comparison_text(result):
    """The report of a comparison: settings, tables and winners, as text.

    Parameters
    ----------
    result : ComparisonResult
        From `run_comparison`.

    Returns
    -------
    str
        What ``tlfm compare`` prints, ending with a newline.

    Examples
    --------
    >>> import tlfm
    >>> from tlfm.studies import comparison_text
    >>> study = tlfm.ComparisonStudy(scenario=tlfm.paper_scenario(t_final=3.0),
    ...                              controllers=("pd",))
    >>> result = tlfm.run_comparison(samples=0, workers=1, study=study)
    >>> print(comparison_text(result).splitlines()[0])
    tlfm compare: the paper scenario (eqs 25-27, Table 2, 3 s) for 1 controllers
    """
    st = result.study
    lines = [
        "tlfm compare: the paper scenario (eqs 25-27, Table 2, "
        f"{st.scenario.t_final:g} s) for {len(st.controllers)} controllers",
        f"solver {st.method}, rtol {st.rtol:g}, atol {st.atol:g}, output "
        f"every {st.step:g} s; {result.workers}; {result.elapsed:.1f} s wall",
        f"disturbances from t = {st.disturbance_start:g} s: step "
        f"{st.disturbance_amplitude:g} N m, sinusoid {st.disturbance_amplitude:g}"
        f" N m at {st.sinusoid_frequency:g} Hz (both joints)",
    ]
    sc = st.scenario
    if sc.has_truth:
        truth = sc.truth_model()
        lines.append(f"the arm (truth): {truth.n_modes} {truth.mode_shape_kind} modes "
                     f"per link; the laws on {sc.n_modes} {sc.mode_shapes} modes, "
                     "reading it through tlfm.modal_projection")
    lines += ["", "Metrics:"]
    lines += [f"  {m:<20s} [{u}] {meaning}" for m, (u, meaning) in METRICS.items()]
    header = ["controller"] + list(METRICS)
    for d in STUDY_DISTURBANCES:
        rows = [r for r in result.nominal_table() if r["disturbance"] == d]
        if not rows:
            continue
        lines += ["", f"Nominal arm, disturbance: {d}", ""]
        lines += format_table(header, [[r["controller"]] + (
            [format_number(r[m]) for m in METRICS] if r["status"] == "completed"
            else [r["status"]] + [""] * (len(METRICS) - 1)) for r in rows])
    robust = result.robustness_table()
    if robust:
        n = robust[0]["arms"]
        ranges = ", ".join(f"{k} +-{100 * r:g} %" for k, r in PERTURBATION_RANGES.items())
        lines += ["", f"Perturbed arms: {n} (seed {result.seed}; uniform: {ranges}); "
                  "median [90th percentile], diverged runs count as inf", ""]
        lines += format_table(["controller", "diverged", "failed"] + list(METRICS), [
            [r["controller"], f"{r['diverged']}/{r['arms']}", str(r["failed"])]
            + [f"{format_number(r[m + '_median'])} [{format_number(r[m + '_p90'])}]" for m in METRICS]
            for r in robust])
    wins = result.winners()
    if wins:
        cases = list(dict.fromkeys(c for c, _ in wins))
        lines += ["", "Best (lowest) per metric", ""]
        lines += format_table(["metric"] + cases, [
            [m] + [wins.get((c, m), "-") for c in cases] for m in METRICS])
    failures = result.failures()
    if failures:
        lines += ["", f"Failed samples: {len(failures)}"]
        lines += [f"  #{f.index} {f.sample}: {f.error}" for f in failures]
    return "\n".join(lines) + "\n"


def write_comparison(result, out, fmt="png", manifest=None):
    """Write the report, the tables (CSV) and the figures into ``out``.

    Files: ``comparison.txt``, ``nominal.csv``, ``robustness.csv``,
    ``runs.csv`` (every sample), ``overlay_<disturbance>.<fmt>``,
    ``boxplots.<fmt>`` and ``run.json`` (what ran, when), written as one set
    (staged beside ``out`` and moved into place, see
    `tlfm.studies.output.staged_directory`).

    Parameters
    ----------
    result : ComparisonResult
        From `run_comparison`.
    out : str or os.PathLike
        Directory (created if needed; a previous set there is replaced).
    fmt : {"png", "pdf", "svg"}, default "png"
        Format of the figures.
    manifest : dict, optional
        The start of ``run.json``; this call's own if None.

    Returns
    -------
    list of str
        The paths written.

    Raises
    ------
    ValueError
        If ``fmt`` is unknown or ``out`` cannot be written.

    Examples
    --------
    >>> import os, tempfile, tlfm
    >>> from tlfm.studies import write_comparison
    >>> study = tlfm.ComparisonStudy(scenario=tlfm.paper_scenario(t_final=3.0),
    ...                              controllers=("pd",))
    >>> result = tlfm.run_comparison(samples=0, workers=1, study=study)
    >>> with tempfile.TemporaryDirectory() as out:
    ...     names = sorted(os.path.basename(p) for p in write_comparison(result, out))
    >>> names[:3]
    ['comparison.txt', 'nominal.csv', 'overlay_none.png']
    """
    import matplotlib.pyplot as plt

    from ..plotting.comparison import plot_comparison_overlay, plot_robustness_boxplots

    check_choice("fmt", fmt, FIGURE_FORMATS)
    out = check_output_directory(out)
    if manifest is None:
        manifest = run_manifest("tlfm.studies.write_comparison",
                                {"out": out, "fmt": fmt}, seed=result.seed)
    texts = {"comparison.txt": comparison_text(result),
             "nominal.csv": csv_text(result.nominal_table()),
             "robustness.csv": csv_text(result.robustness_table()),
             "runs.csv": result.runs.to_csv()}
    figures = {}
    for d in STUDY_DISTURBANCES:
        responses = result.responses(d)
        if responses:
            figures[f"overlay_{d}.{fmt}"] = plot_comparison_overlay(
                responses, title=f"Nominal arm, disturbance: {d}")
    if result.robustness_table():
        figures[f"boxplots.{fmt}"] = plot_robustness_boxplots(result)
    with staged_directory(out, manifest) as stage:
        for name, text in texts.items():
            write_text(os.path.join(stage, name), text)
        for name, fig in figures.items():
            save_figure(fig, os.path.join(stage, name), dpi=120)
            plt.close(fig)
    return [os.path.join(out, name) for name in [*texts, *figures, "run.json"]]

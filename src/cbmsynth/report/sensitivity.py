"""Sensitivity-study outputs: the table (CSV, Parquet), the JSON document and the tornado plot."""

from __future__ import annotations

import json
from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np
from matplotlib.patches import Patch

from ..analysis.sensitivity import SensitivityResult
from ..errors import InputError

FILES = {
    "csv": "sensitivity.csv",
    "parquet": "sensitivity.parquet",
    "json": "sensitivity.json",
    "tornado": "tornado.png",
}
SOURCE_COLOURS = {"paper": "C0", "assumed": "C3", "check": "C7"}


def _panel(ax, rows, title, top):
    rows = rows[:top][::-1]  # largest at the top
    if not rows:
        ax.text(0.5, 0.5, "nothing to rank", ha="center", va="center", transform=ax.transAxes)
        ax.set_title(title, fontsize=10)
        return
    y = np.arange(len(rows))
    values = [r["sensitivity"] for r in rows]
    ax.barh(y, values, color=[SOURCE_COLOURS.get(r["source"], "C7") for r in rows])
    labels = []
    for r in rows:
        where = r["quantity"]
        if "frequency_hz" in r:
            where += f", {r['frequency_hz']:,.0f} Hz"
        else:
            where = where.split(".", 1)[-1]
        labels.append(f"{r['parameter']}  ({where})")
    ax.set_yticks(y, labels, fontsize=7)
    ax.axvline(0, color="k", lw=0.8)
    ax.set_xlabel("normalised sensitivity S = (dy/y)/(dp/p)  at the quantity of largest |S|")
    ax.set_title(title, fontsize=10)
    ax.grid(axis="x", alpha=0.3)


def plot_tornado(result: SensitivityResult, path, top: int = 15):
    """Tornado plot: parameters ranked by their largest ``|S|`` on the channel's line amplitudes
    (left) and on the tracked natural frequencies (right); bar colour: the parameter's source.

    Without line amplitudes in ``result`` only the frequency panel is drawn. The figure is
    written to ``path`` and closed (released from pyplot), and returned, as the evaluation's plots.

    Parameters
    ----------
    result : SensitivityResult
        The study (:func:`cbmsynth.sensitivity_study`).
    path : str or os.PathLike
        The PNG file to write.
    top : int
        How many parameters each panel ranks, the largest ``|S|`` on top.

    Returns
    -------
    matplotlib.figure.Figure
        The figure (closed).
    """
    has_amps = bool(result.amplitude_names)
    n = 2 if has_amps else 1
    fig, axes = plt.subplots(1, n, figsize=(7.5 * n, 7), squeeze=False)
    op = result.operating
    panels = [("frequencies", f"natural frequencies (<= {op.max_freq_hz:,.0f} Hz, MAC-tracked)")]
    if has_amps:
        channel = result.amplitude_names[-1].rsplit(".", 1)[0]
        panels.insert(0, ("amplitudes", f"{channel}: mesh-harmonic line amplitudes and rms"))
    for ax, (what, title) in zip(axes[0], panels, strict=True):
        _panel(ax, result.ranking(what), title, top)
    handles = [Patch(color=c, label=f"source: {s}") for s, c in SOURCE_COLOURS.items()]
    fig.legend(handles=handles, loc="lower center", ncol=3, fontsize=8)
    fig.suptitle(
        f"{result.config_name}: sensitivity at {op.speed_rpm:g} rpm, {op.torque_nm:g} N m, "
        f"central differences +-{100 * result.step:g} %",
        fontsize=11,
    )
    fig.tight_layout(rect=(0, 0.04, 1, 0.97))
    fig.savefig(path, dpi=120)
    plt.close(fig)
    return fig


def write_study(result: SensitivityResult, out_dir, top: int = 15) -> dict[str, Path]:
    """Write the table (CSV and Parquet), the JSON document and the tornado plot into ``out_dir``
    (created if missing); returns the paths by kind (see :data:`FILES`).

    Parameters
    ----------
    result : SensitivityResult
        The study (:func:`cbmsynth.sensitivity_study`).
    out_dir : str or os.PathLike
        The folder to write into; existing files of the same names are overwritten.
    top : int
        How many parameters each panel of the tornado plot ranks.

    Returns
    -------
    dict of str to pathlib.Path
        ``csv``, ``parquet``, ``json`` and ``tornado`` -> the file written.

    Raises
    ------
    InputError
        If ``out_dir`` exists and is not a directory, or cannot be created (field ``--out``).
    """
    out = Path(out_dir)
    if out.exists() and not out.is_dir():
        raise InputError("out", "exists and is not a directory", str(out))
    try:
        out.mkdir(parents=True, exist_ok=True)
    except OSError as err:
        raise InputError("out", f"cannot create the directory: {err.strerror}", str(out)) from None
    paths = {kind: out / name for kind, name in FILES.items()}
    table = result.to_frame()
    table.to_csv(paths["csv"], index=False)
    table.to_parquet(paths["parquet"], index=False)
    paths["json"].write_text(json.dumps(result.to_dict(), indent=2))
    plot_tornado(result, paths["tornado"], top)
    return paths


def summary_lines(result: SensitivityResult, top: int = 8) -> list[str]:
    """A short ranked summary: the top parameters on the amplitudes and on the frequencies.

    Parameters
    ----------
    result : SensitivityResult
        The study (:func:`cbmsynth.sensitivity_study`).
    top : int
        How many parameters each ranking lists.

    Returns
    -------
    list of str
        The lines (without newlines): a heading, the rankings, and a note on the parameter x mode
        pairs not ranked because their MAC tracking fell below the threshold, if any.
    """
    op = result.operating
    lines = [
        f"{result.config_name}: {len(result.parameters)} parameters, step {100 * result.step:g} %, "
        f"{op.speed_rpm:g} rpm, {op.torque_nm:g} N m; {len(result.frequencies_hz)} modes "
        f"<= {op.max_freq_hz:g} Hz"
    ]
    if result.amplitude_names:
        rms = result.amplitude_names[-1]
        lines.append(
            f"largest |S| on the line amplitudes ({rms} nominal "
            f"{result.amplitudes[-1] / 9.80665:.3g} g):"
        )
        for r in result.ranking("amplitudes")[:top]:
            lines.append(
                f"  {r['parameter']:<40} {r['sensitivity']:+8.3f}  {r['quantity']}  [{r['source']}]"
            )
    lines.append("largest |S| on the natural frequencies:")
    for r in result.ranking("frequencies")[:top]:
        lines.append(
            f"  {r['parameter']:<40} {r['sensitivity']:+8.3f}  {r['quantity']} "
            f"({r['frequency_hz']:,.1f} Hz)  [{r['source']}]"
        )
    untracked = int((~result.tracked()).sum())
    if untracked:
        lines.append(
            f"({untracked} parameter x mode pairs tracked with MAC below the threshold: not ranked)"
        )
    return lines

"""Shared helpers of the benchmark suite: timing, sweep specs (in memory and TOML), task plans."""

from __future__ import annotations

import statistics
import time
from pathlib import Path

import numpy as np

import cbmsynth
from cbmsynth.catalog.store import FORMAT_VERSION
from cbmsynth.sweep.engine import DEFAULT_BATCH_SIZE, _labelled, _preflight, config_hash, sweep_plan
from cbmsynth.sweep.spec import CaseTable, parse_spec

MODEL = "oh58c"
#: default measurement settings of the suite: the 3 shaft channels (issue 10's benchmark; the
#: config's casing channels are ``generate_casing``'s), 1 s, 25.6 kHz, noise on
SHAFT_CHANNELS = ["A_input_lateral", "B_bearing_lateral", "C_bearing_lateral"]
SIGNAL = {"fs_hz": 25600.0, "duration_s": 1.0, "noise_g": 0.02, "channels": SHAFT_CHANNELS}

#: the grid of the end-to-end sweeps: 5 x 2 x 2 x 2 = 40 points, times ``replicates``
SWEEP_GRID = {
    "wear_severity": [0.0, 0.25, 0.5, 0.75, 1.0],
    "input_torque_nm": [262.6, 350.1],
    "input_speed_rpm": [5454.0, 6060.0],
    "n_planets": [3, 4],
}
#: the grid of ``generate``: one model (4 planets) at one speed, 5 x 2 = 10 points
GENERATE_GRID = {
    "wear_severity": [0.0, 0.25, 0.5, 0.75, 1.0],
    "input_torque_nm": [262.6, 350.1],
    "input_speed_rpm": [6060.0],
    "n_planets": [4],
}
#: one local fault of each type (``generate_faults``: the grid above, one fault per case)
FAULT_SETS = [
    "crack:pinion:tooth=3:depth=1.5mm",
    "spall:pinion:tooth=7:length=2mm:width=4mm",
    "chip:gear:tooth=20:fraction=0.3",
    "bearing_outer:a_duplex_ball:length=1mm",
    "bearing_inner:b_roller:length=2mm",
    "bearing_element:a_roller:length=0.5mm",
]
#: the ranges of ``generate_random_speed`` (as sweeps/large.toml, one model): every case its own
#: mean speed and a sinusoidal speed fluctuation (2 Hz) of its own amplitude, and a torque ripple
RANDOM_RANGES = {
    "wear_severity": [0.0, 1.5],
    "input_torque_nm": [100.0, 400.0],
    "input_speed_rpm": [5000.0, 6600.0],
    "speed_fluctuation_pct": [0.05, 0.5],
    "torque_fluctuation_pct": [0.0, 5.0],
    "n_planets": [4],
}


def median(values) -> float:
    return float(statistics.median(values))


def timed(func) -> tuple[float, object]:
    t0 = time.perf_counter()
    out = func()
    return time.perf_counter() - t0, out


def spec_data(
    name: str, design: dict, kind: str = "grid", signal: dict | None = None, seed: int = 2026
) -> dict:
    return {
        "name": name,
        "model": MODEL,
        "seed": seed,
        "signal": dict(signal or SIGNAL),
        kind: dict(design),
    }


def _toml_value(v) -> str:
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, str):
        return '"' + v.replace("\\", "\\\\").replace('"', '\\"') + '"'
    if isinstance(v, list | tuple):
        return "[" + ", ".join(_toml_value(x) for x in v) + "]"
    return repr(v)


def write_spec(path: Path, data: dict) -> Path:
    """A spec dict (scalars and one level of tables) as a TOML file."""
    lines = [f"{k} = {_toml_value(v)}" for k, v in data.items() if not isinstance(v, dict)]
    for k, v in data.items():
        if isinstance(v, dict):
            lines += ["", f"[{k}]"] + [f"{kk} = {_toml_value(vv)}" for kk, vv in v.items()]
    path.write_text("\n".join(lines) + "\n")
    parse_spec(data)  # validate what we wrote means what we meant
    return path


def plan_and_rows(data: dict, batch_size: int = DEFAULT_BATCH_SIZE, url: str = "/nonexistent"):
    """What the engine hands its tasks for a spec: the SweepPlan and the labelled rows (dicts).

    Built by the engine's own pre-flight, labels and plan, so the bench runs what a sweep runs."""
    spec = parse_spec(data)
    config = cbmsynth.load_config(spec.model)
    table = CaseTable(spec, config_hash(config), FORMAT_VERSION)
    channels, n_lines, _ = _preflight(config, table, spec)
    cases = _labelled(table, config, np.arange(len(table)), {})
    plan = sweep_plan(spec, config, url, channels, len(table), batch_size, n_lines)
    return plan, cases.to_dict("records"), config


def batches(rows: list, size: int):
    return [rows[i : i + size] for i in range(0, len(rows), size)]

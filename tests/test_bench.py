"""The benchmark suite's task plans are the engine's: ``bench/common.plan_and_rows`` must follow the
engine's API (a bench that no longer runs measures nothing)."""

import sys
from pathlib import Path

import numpy as np

from cbmsynth.sweep.engine import config_hash
from cbmsynth.sweep.spec import CaseTable, parse_spec
from cbmsynth.sweep.worker import simulate_rows

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "bench"))
import common  # noqa: E402


def test_plan_and_rows_are_the_engines_case_table_and_simulate():
    data = common.spec_data("bench-test", {"n": 3, **common.RANDOM_RANGES}, kind="random", seed=5)
    data["signal"] = {**data["signal"], "duration_s": 0.05}
    plan, rows, config = common.plan_and_rows(data, batch_size=2)
    spec = parse_spec(data)
    table = CaseTable(spec, config_hash(config), common.FORMAT_VERSION)
    assert [r["case_id"] for r in rows] == list(table.case_ids(0, len(table)))
    assert (plan.n_cases, plan.batch_size, plan.seed) == (3, 2, spec.seed)
    assert plan.channels == tuple(common.SHAFT_CHANNELS)
    data_, _, columns, status, _, _ = simulate_rows(plan, rows[:1])
    assert list(status) == ["ok"] and np.isfinite(data_).all()
    assert np.isfinite(columns["fm4__A_input_lateral"]).all()

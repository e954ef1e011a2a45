"""Sweep spec: validation, hashing and expansion into cases."""

from __future__ import annotations

import textwrap
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
from pydantic import ValidationError

from cbmsynth.errors import InputError
from cbmsynth.signals.case import Case, SignalSettings
from cbmsynth.signals.profile import OperatingProfile
from cbmsynth.sweep import builtin
from cbmsynth.sweep.spec import (
    CASE_COLUMNS,
    PROFILE_AXES,
    CaseTable,
    ProfileSpec,
    SweepSpec,
    case_from_row,
    expand,
    load_spec,
    model_key_columns,
    parse_spec,
    spec_file,
    spec_hash,
)
from helpers import raises_input_error

GRID_TOML = """
name = "default"
model = "oh58c"
seed = 2026
[signal]
fs_hz = 25600
duration_s = 1.0
noise_g = 0.02
[grid]
wear_severity = [0.0, 0.5, 1.0]
input_torque_nm = [262.6, 350.1]
input_speed_rpm = [5454, 6060]
n_planets = [3, 4]
replicates = 2
"""

RANDOM_TOML = """
name = "rnd"
seed = 7
[random]
n = 50
method = "latin_hypercube"
wear_severity = [0.0, 1.5]
input_torque_nm = [100.0, 400.0]
input_speed_rpm = [5000, 6600]
n_planets = [3, 4]
replicates = 1
"""

MH, FV = "modelhash", 1


def write(tmp_path, text, name="spec.toml"):
    p = tmp_path / name
    p.write_text(textwrap.dedent(text))
    return p


def grid_spec(**grid) -> SweepSpec:
    base = {
        "wear_severity": [0.0, 0.5, 1.0],
        "input_torque_nm": [262.6, 350.1],
        "input_speed_rpm": [5454, 6060],
        "n_planets": [3, 4],
        "replicates": 2,
    }
    return parse_spec({"name": "g", "seed": 2026, "grid": {**base, **grid}})


def random_spec(**rnd) -> SweepSpec:
    base = {
        "n": 40,
        "wear_severity": [0.0, 1.5],
        "input_torque_nm": [100.0, 400.0],
        "input_speed_rpm": [5000, 6600],
        "n_planets": [3, 4],
    }
    return parse_spec({"name": "r", "seed": 11, "random": {**base, **rnd}})


# ------------------------------------------------------------------------------- loading
def test_load_grid_spec(tmp_path):
    spec = load_spec(write(tmp_path, GRID_TOML))
    assert spec.name == "default" and spec.model == "oh58c" and spec.seed == 2026
    assert spec.signal == SignalSettings(fs_hz=25600, duration_s=1.0, noise_g=0.02)
    assert spec.grid.input_speed_rpm == (5454.0, 6060.0)
    assert spec.random is None
    assert spec.n_cases == 3 * 2 * 2 * 2 * 2


def test_load_random_spec(tmp_path):
    spec = load_spec(write(tmp_path, RANDOM_TOML))
    assert spec.random.n == 50 and spec.random.method == "latin_hypercube"
    assert spec.signal == SignalSettings()
    assert spec.n_cases == 50


def test_spec_is_frozen():
    spec = grid_spec()
    with pytest.raises(ValidationError):
        spec.seed = 3


def test_spec_hash_stable_and_sensitive(tmp_path):
    a = load_spec(write(tmp_path, GRID_TOML))
    b = load_spec(write(tmp_path, GRID_TOML.replace("5454", "5454.0"), "b.toml"))
    assert spec_hash(a) == spec_hash(b)
    assert len(spec_hash(a)) == 64 and int(spec_hash(a), 16) >= 0
    c = load_spec(write(tmp_path, GRID_TOML.replace("seed = 2026", "seed = 2027"), "c.toml"))
    assert spec_hash(c) != spec_hash(a)


# ----------------------------------------------------------------------------- expansion
def test_grid_counts_and_columns():
    df = expand(grid_spec(), MH, FV)
    assert list(df.columns) == list(CASE_COLUMNS)
    assert len(df) == 3 * 2 * 2 * 2 * 2
    assert df["case_id"].is_unique
    assert df["case_id"].str.fullmatch(r"[0-9a-f]{16}").all()
    assert df["n_planets"].dtype == np.int64 and df["seed"].dtype == np.int64
    assert df["replicate"].dtype == np.int64 and df["input_speed_rpm"].dtype == np.float64
    assert df["seed"].is_unique and (df["seed"] >= 0).all()
    # every combination, each replicates times
    combos = df.groupby(["input_speed_rpm", "input_torque_nm", "n_planets", "wear_severity"])
    assert combos.ngroups == 24 and (combos.size() == 2).all()


def test_random_counts():
    df = expand(random_spec(n=30, replicates=3), MH, FV)
    assert len(df) == 90
    assert df["case_id"].is_unique and df["point_id"].nunique() == 30


def test_deterministic():
    for spec in (grid_spec(), random_spec(), random_spec(method="uniform")):
        pd.testing.assert_frame_equal(expand(spec, MH, FV), expand(spec, MH, FV))


def test_sorted_by_model_key():
    assert model_key_columns == ("n_planets", "input_speed_rpm")
    for spec in (grid_spec(), random_spec()):
        df = expand(spec, MH, FV)
        keys = list(zip(df["n_planets"], df["input_speed_rpm"], strict=True))
        assert keys == sorted(keys)
        # contiguous groups: a key never reappears after its block ended
        blocks = [k for i, k in enumerate(keys) if i == 0 or k != keys[i - 1]]
        assert len(blocks) == len(set(blocks))


def test_ids_independent_of_value_order():
    a = expand(grid_spec(), MH, FV)
    b = expand(
        grid_spec(wear_severity=[1.0, 0.0, 0.5], n_planets=[4, 3], input_speed_rpm=[6060, 5454]),
        MH,
        FV,
    )
    pd.testing.assert_frame_equal(a, b)


def test_growing_the_grid_keeps_existing_ids_and_seeds():
    small = expand(grid_spec(), MH, FV)
    big = expand(
        grid_spec(wear_severity=[0.0, 0.5, 1.0, 1.5], input_torque_nm=[100.0, 262.6, 350.1]), MH, FV
    )
    assert len(big) == 4 * 3 * 2 * 2 * 2
    merged = small.merge(big, on="case_id", suffixes=("", "_big"))
    assert len(merged) == len(small)
    for col in CASE_COLUMNS[1:]:
        assert (merged[col] == merged[f"{col}_big"]).all(), col
    # more replicates: the first ones keep their ids and seeds too
    more = expand(grid_spec(replicates=3), MH, FV)
    assert set(small["case_id"]) <= set(more["case_id"])


def test_ids_depend_on_model_hash_and_format_version():
    a = expand(grid_spec(), MH, FV)
    assert set(a["case_id"]).isdisjoint(expand(grid_spec(), "other", FV)["case_id"])
    assert set(a["case_id"]).isdisjoint(expand(grid_spec(), MH, FV + 1)["case_id"])
    # the group keys describe the physics only
    b = expand(grid_spec(), "other", FV + 1)
    assert (a["point_id"] == b["point_id"]).all() and (a["seed"] == b["seed"]).all()


def test_ids_depend_on_master_seed_and_signal():
    a = expand(grid_spec(), MH, FV)
    other_seed = parse_spec({**grid_spec().model_dump(), "seed": 1})
    other_signal = parse_spec({**grid_spec().model_dump(), "signal": {"noise_g": 0.1}})
    assert set(a["seed"]).isdisjoint(expand(other_seed, MH, FV)["seed"])
    assert set(a["case_id"]).isdisjoint(expand(other_seed, MH, FV)["case_id"])
    assert set(a["case_id"]).isdisjoint(expand(other_signal, MH, FV)["case_id"])


def test_replicates_differ_in_seed_share_point():
    df = expand(grid_spec(), MH, FV)
    for _, g in df.groupby("point_id"):
        assert len(g) == 2
        assert g["seed"].nunique() == 2 and sorted(g["replicate"]) == [0, 1]
        assert (
            g[["input_speed_rpm", "input_torque_nm", "n_planets", "wear_severity"]].nunique().max()
            == 1
        )
    assert df["point_id"].nunique() == 24


def test_condition_id_shared_by_healthy_and_worn():
    df = expand(grid_spec(), MH, FV)
    assert df["condition_id"].nunique() == 2 * 2 * 2
    for _, g in df.groupby("condition_id"):
        assert sorted(set(g["wear_severity"])) == [0.0, 0.5, 1.0]
        assert g[["input_speed_rpm", "input_torque_nm", "n_planets"]].nunique().max() == 1
    healthy = df[df.wear_severity == 0].set_index("case_id")
    worn = df[df.wear_severity == 1.0]
    assert worn["condition_id"].isin(healthy["condition_id"]).all()


@pytest.mark.parametrize("n", [1, 7, 64])
def test_latin_hypercube_stratified(n):
    rnd = random_spec(n=n)
    df = expand(rnd, MH, FV)
    for axis, (low, high) in [
        ("wear_severity", (0.0, 1.5)),
        ("input_torque_nm", (100.0, 400.0)),
        ("input_speed_rpm", (5000.0, 6600.0)),
    ]:
        x = df[axis].to_numpy()
        assert (x >= low).all() and (x <= high).all()
        bins = np.floor((x - low) / (high - low) * n).astype(int)
        assert sorted(bins) == list(range(n)), axis


def test_uniform_ranges_and_choices():
    df = expand(random_spec(n=400, method="uniform", n_planets=[3, 5]), MH, FV)
    assert df["wear_severity"].between(0.0, 1.5).all()
    assert df["input_torque_nm"].between(100.0, 400.0).all()
    assert df["input_speed_rpm"].between(5000.0, 6600.0).all()
    counts = df["n_planets"].value_counts()
    assert set(counts.index) == {3, 5} and counts.min() > 120
    # not stratified: some bin of 400 is empty
    bins = np.floor(df["wear_severity"] / 1.5 * 400).astype(int)
    assert bins.nunique() < 400


def test_lhs_discrete_choices_balanced():
    df = expand(random_spec(n=90, n_planets=[3, 4, 5]), MH, FV)
    assert (df["n_planets"].value_counts() == 30).all()


def test_random_fixed_axis():
    df = expand(random_spec(n=10, input_speed_rpm=[6060, 6060], n_planets=[4]), MH, FV)
    assert (df["input_speed_rpm"] == 6060.0).all() and (df["n_planets"] == 4).all()
    assert df["case_id"].is_unique


def test_random_depends_on_seed():
    a = expand(random_spec(), MH, FV)
    b = expand(parse_spec({**random_spec().model_dump(), "seed": 12}), MH, FV)
    assert not np.allclose(a["wear_severity"].sort_values(), b["wear_severity"].sort_values())


def test_grid_axis_defaults():
    spec = parse_spec({"name": "x", "grid": {"wear_severity": [0.0, 1.0]}})
    df = expand(spec, MH, FV)
    default = Case()
    assert len(df) == 2 and (df["input_speed_rpm"] == default.input_speed_rpm).all()
    assert (df["n_planets"] == default.n_planets).all()


def test_case_from_row():
    spec = parse_spec(
        {
            "name": "x",
            "seed": 1,
            "signal": {"noise_g": 0.05, "duration_s": 0.5},
            "grid": {"wear_severity": [0.0, 1.0], "n_planets": [3]},
        }
    )
    df = expand(spec, MH, FV)
    for row in [df.iloc[1], df.iloc[1].to_dict(), next(df.itertuples())]:
        case = case_from_row(row, spec)
        assert isinstance(case, Case)
        assert case.signal == spec.signal and case.n_planets == 3
        assert type(case.seed) is int
    case = case_from_row(df.iloc[1], spec)
    assert case.seed == df["seed"].iloc[1] and case.wear_severity == df["wear_severity"].iloc[1]
    with pytest.raises(InputError, match="case.seed"):
        case_from_row({k: v for k, v in df.iloc[0].to_dict().items() if k != "seed"}, spec)


def test_expand_argument_checks():
    with pytest.raises(InputError, match="model_hash"):
        expand(grid_spec(), "", FV)
    with pytest.raises(InputError, match="format_version"):
        expand(grid_spec(), MH, -1)


# ------------------------------------------------------------------------------ bad input
def test_missing_file(tmp_path):
    with pytest.raises(InputError, match="spec: file not found"):
        load_spec(tmp_path / "nope.toml")


def test_malformed_toml(tmp_path):
    with pytest.raises(InputError, match="spec: malformed TOML"):
        load_spec(write(tmp_path, "name = \n[grid"))


GRID = {"input_speed_rpm": [6060], "n_planets": [4]}
RND = {"n": 4, "wear_severity": [0.0, 1.0]}


@pytest.mark.parametrize(
    "data, field",
    [
        ({"name": "x", "grid": GRID, "colour": "red"}, "spec.colour: unknown key"),
        ({"name": "x", "grid": {**GRID, "speed": [1]}}, "spec.grid.speed: unknown key"),
        ({"name": "x", "random": {**RND, "bins": 3}}, "spec.random.bins: unknown key"),
        ({"name": "x", "signal": {"fs": 1}, "grid": GRID}, "spec.signal.fs: unknown key"),
        ({"grid": GRID}, "spec.name"),
        ({"name": "bad/name", "grid": GRID}, "spec.name"),
        ({"name": "x", "seed": "1", "grid": GRID}, "spec.seed"),
        ({"name": "x", "seed": -1, "grid": GRID}, "spec.seed"),
        ({"name": "x", "model": 3, "grid": GRID}, "spec.model"),
        ({"name": "x"}, "spec: give exactly one of [grid] or [random]"),
        (
            {"name": "x", "grid": GRID, "random": RND},
            "spec: give exactly one of [grid] or [random]",
        ),
        ({"name": "x", "grid": {"input_speed_rpm": []}}, "spec.grid.input_speed_rpm"),
        ({"name": "x", "grid": {"wear_severity": []}}, "spec.grid.wear_severity"),
        ({"name": "x", "grid": {"n_planets": []}}, "spec.grid.n_planets"),
        ({"name": "x", "grid": {"input_speed_rpm": [6060, 0]}}, "spec.grid.input_speed_rpm"),
        ({"name": "x", "grid": {"input_speed_rpm": [-5]}}, "spec.grid.input_speed_rpm"),
        ({"name": "x", "grid": {"input_speed_rpm": ["fast"]}}, "spec.grid.input_speed_rpm"),
        ({"name": "x", "grid": {"input_speed_rpm": 6060}}, "spec.grid.input_speed_rpm"),
        ({"name": "x", "grid": {"input_torque_nm": [-1.0]}}, "spec.grid.input_torque_nm"),
        ({"name": "x", "grid": {"wear_severity": [-0.5]}}, "spec.grid.wear_severity"),
        ({"name": "x", "grid": {"wear_severity": [0.0, 0.0]}}, "spec.grid.wear_severity"),
        ({"name": "x", "grid": {"wear_severity": [float("nan")]}}, "spec.grid.wear_severity"),
        ({"name": "x", "grid": {"n_planets": [0]}}, "spec.grid.n_planets"),
        ({"name": "x", "grid": {"n_planets": [3.5]}}, "spec.grid.n_planets"),
        ({"name": "x", "grid": {"n_planets": [True]}}, "spec.grid.n_planets"),
        ({"name": "x", "grid": {**GRID, "replicates": 0}}, "spec.grid.replicates"),
        ({"name": "x", "grid": {**GRID, "replicates": 1.5}}, "spec.grid.replicates"),
        ({"name": "x", "random": {**RND, "n": 0}}, "spec.random.n"),
        ({"name": "x", "random": {"wear_severity": [0.0, 1.0]}}, "spec.random.n"),
        ({"name": "x", "random": {**RND, "method": "sobol"}}, "spec.random.method"),
        ({"name": "x", "random": {**RND, "replicates": 0}}, "spec.random.replicates"),
        (
            {"name": "x", "random": {**RND, "wear_severity": [1.0, 0.5]}},
            "spec.random.wear_severity: low > high",
        ),
        (
            {"name": "x", "random": {**RND, "input_speed_rpm": [6600, 5000]}},
            "spec.random.input_speed_rpm: low > high",
        ),
        (
            {"name": "x", "random": {**RND, "input_speed_rpm": [0, 5000]}},
            "spec.random.input_speed_rpm",
        ),
        (
            {"name": "x", "random": {**RND, "input_torque_nm": [-1, 5]}},
            "spec.random.input_torque_nm",
        ),
        ({"name": "x", "random": {**RND, "wear_severity": [1.0]}}, "spec.random.wear_severity"),
        ({"name": "x", "random": {**RND, "wear_severity": [0, 1, 2]}}, "spec.random.wear_severity"),
        ({"name": "x", "random": {**RND, "n_planets": []}}, "spec.random.n_planets"),
        ({"name": "x", "random": {**RND, "n_planets": [0, 3]}}, "spec.random.n_planets"),
        ({"name": "x", "random": {"n": 3}}, "spec.random: every axis is fixed"),
        ({"name": "x", "signal": {"fs_hz": -1}, "grid": GRID}, "spec.signal.fs_hz"),
        # the operating-profile axes and the [profile] table
        (
            {"name": "x", "grid": {**GRID, "speed_fluctuation_pct": [-0.5]}},
            "spec.grid.speed_fluctuation_pct.0: Input should be greater than or equal to 0",
        ),
        (
            {"name": "x", "grid": {**GRID, "speed_fluctuation_pct": [0.0, 100.0]}},
            "spec.grid.speed_fluctuation_pct.1: Input should be less than 100",
        ),
        (
            {"name": "x", "grid": {**GRID, "torque_fluctuation_pct": ["5"]}},
            "spec.grid.torque_fluctuation_pct.0: Input should be a valid number",
        ),
        (
            {"name": "x", "grid": {**GRID, "torque_fluctuation_pct": 5.0}},
            "spec.grid.torque_fluctuation_pct: expected a list",
        ),
        (
            {"name": "x", "grid": {**GRID, "speed_fluctuation_pct": [0.5, 0.5]}},
            "spec.grid.speed_fluctuation_pct: duplicate value",
        ),
        (
            {"name": "x", "grid": {**GRID, "speed_fluctuation_pct": [float("inf")]}},
            "spec.grid.speed_fluctuation_pct",
        ),
        (
            {"name": "x", "random": {**RND, "speed_fluctuation_pct": [1.0, 0.5]}},
            "spec.random.speed_fluctuation_pct: low > high",
        ),
        (
            {"name": "x", "random": {**RND, "torque_fluctuation_pct": [-1.0, 5.0]}},
            "spec.random.torque_fluctuation_pct.0",
        ),
        (
            {"name": "x", "random": {**RND, "torque_fluctuation_pct": [0.0, 120.0]}},
            "spec.random.torque_fluctuation_pct.1: Input should be less than 100",
        ),
        (
            {"name": "x", "random": {**RND, "speed_fluctuation_pct": "0.5"}},
            "spec.random.speed_fluctuation_pct: expected a [low, high] range",
        ),
        (
            {"name": "x", "random": {**RND, "speed_fluctuation_pct": [0.5]}},
            "spec.random.speed_fluctuation_pct: expected a [low, high] range",
        ),
        (
            {"name": "x", "grid": GRID, "profile": {"speed_fluctuation_pct": 0.5}},
            "spec.profile: speed_fluctuation_pct is a sweep axis",
        ),
        (
            {"name": "x", "grid": GRID, "profile": {"torque_fluctuation_pct": 0.5}},
            "spec.profile: torque_fluctuation_pct is a sweep axis",
        ),
        (
            {"name": "x", "grid": GRID, "profile": {"speed_fluctuation": "square"}},
            "spec.profile.speed_fluctuation",
        ),
        (
            {"name": "x", "grid": GRID, "profile": {"speed_fluctuation_hz": "2"}},
            "spec.profile.speed_fluctuation_hz: Input should be a valid number",
        ),
        (
            {"name": "x", "grid": GRID, "profile": {"speed_fluctuation_hz": 0}},
            "spec.profile.speed_fluctuation_hz",
        ),
        ({"name": "x", "grid": GRID, "profile": {"ramp_to_rpm": -1}}, "spec.profile.ramp_to_rpm"),
        (
            {"name": "x", "grid": GRID, "profile": {"torque_mast_pct": 100}},
            "spec.profile.torque_mast_pct",
        ),
        ({"name": "x", "grid": GRID, "profile": {"n_blades": 2.0}}, "spec.profile.n_blades"),
        ({"name": "x", "grid": GRID, "profile": {"blades": 2}}, "spec.profile.blades: unknown key"),
        ({"name": "x", "grid": GRID, "profile": "sine"}, "spec.profile"),
        (
            {
                "name": "x",
                "grid": {**GRID, "torque_fluctuation_pct": [10.0, 60.0]},
                "profile": {"torque_mast_pct": 40.0},
            },
            "spec: grid.torque_fluctuation_pct 60 % + profile.torque_mast_pct 40 % takes the torque",
        ),
        ({"name": "x", "signal": {"noise_g": 0.1, "snr_db": 20}, "grid": GRID}, "spec.signal"),
    ],
)
def test_bad_input(data, field):
    with pytest.raises(InputError) as info:
        parse_spec(data)
    msg = str(info.value)
    assert msg.startswith(field), msg
    assert "\n" not in msg


def test_bad_input_from_file(tmp_path):
    path = write(tmp_path, GRID_TOML.replace("[5454, 6060]", "[5454, 0]"))
    with pytest.raises(InputError, match=r"^spec\.grid\.input_speed_rpm"):
        load_spec(path)
    path = write(tmp_path, GRID_TOML + "\n[random]\nn = 3\nwear_severity = [0.0, 1.0]\n")
    with pytest.raises(InputError, match="exactly one of"):
        load_spec(path)
    path = write(tmp_path, GRID_TOML.replace("replicates = 2", 'replicates = "2"'))
    with pytest.raises(InputError, match=r"^spec\.grid\.replicates"):
        load_spec(path)


def test_not_a_table():
    with pytest.raises(InputError, match="^spec"):
        parse_spec([1, 2])


def test_a_design_beyond_the_case_limit_is_refused():
    from cbmsynth.sweep.spec import MAX_CASES, parse_spec

    with pytest.raises(InputError, match="more than the"):
        parse_spec(
            {
                "name": "huge",
                "random": {"n": MAX_CASES, "replicates": 2, "input_speed_rpm": [5000, 6000]},
            }
        )


# ------------------------------------------------------------------- operating-profile axes
def fluct_spec(**grid) -> SweepSpec:
    base = {
        "wear_severity": [0.0, 1.0],
        "input_speed_rpm": [6060],
        "n_planets": [4],
        "speed_fluctuation_pct": [0.0, 0.5],
        "replicates": 2,
    }
    return parse_spec({"name": "f", "seed": 3, "grid": {**base, **grid}})


def test_profile_axes_default_to_a_constant_profile():
    df = expand(grid_spec(), MH, FV)
    assert (df["speed_fluctuation_pct"] == 0.0).all() and (
        df["torque_fluctuation_pct"] == 0.0
    ).all()
    assert df["speed_fluctuation_pct"].dtype == np.float64
    assert case_from_row(df.iloc[0], grid_spec()).profile == OperatingProfile()


def test_speed_fluctuation_axis_gives_distinct_cases():
    spec = fluct_spec()
    df = expand(spec, MH, FV)
    assert spec.n_cases == len(df) == 2 * 2 * 2
    assert df["case_id"].is_unique and df["seed"].is_unique
    assert sorted(set(df["speed_fluctuation_pct"])) == [0.0, 0.5]
    # a fluctuation is part of the operating point and condition: two conditions, healthy and worn
    # cases of one fluctuation share theirs
    assert df["point_id"].nunique() == 4 and df["condition_id"].nunique() == 2
    for _, g in df.groupby("condition_id"):
        assert g["speed_fluctuation_pct"].nunique() == 1
        assert sorted(set(g["wear_severity"])) == [0.0, 1.0]
    # the zero-fluctuation cases are those of the spec without the axis
    plain = expand(fluct_spec(speed_fluctuation_pct=[0.0]), MH, FV)
    assert set(plain["case_id"]) == set(df.loc[df["speed_fluctuation_pct"] == 0, "case_id"])
    # the row's case carries the amplitude
    for _, row in df.iterrows():
        case = case_from_row(row, spec)
        assert case.profile.speed_fluctuation_pct == row["speed_fluctuation_pct"]
        assert case.profile.torque_fluctuation_pct == 0.0


def test_torque_fluctuation_axis_and_sorting():
    df = expand(fluct_spec(torque_fluctuation_pct=[5.0, 0.0]), MH, FV)
    assert len(df) == 16 and df["condition_id"].nunique() == 4
    keys = list(
        zip(
            df["speed_fluctuation_pct"],
            df["torque_fluctuation_pct"],
            df["wear_severity"],
            strict=True,
        )
    )
    assert keys == sorted(keys)  # one speed and planet count: sorted by the profile axes, then wear


def test_the_profile_table_enters_every_id():
    a = expand(fluct_spec(), MH, FV)
    for profile in (
        {"speed_fluctuation": "random"},
        {"speed_fluctuation_hz": 3.0},
        {"ramp_to_rpm": 6000.0},
        {"torque_mast_pct": 1.0},
        {"n_blades": 4},
    ):
        spec = parse_spec({**fluct_spec().model_dump(), "profile": profile})
        b = expand(spec, MH, FV)
        for col in ("case_id", "point_id", "condition_id", "seed"):
            assert set(a[col]).isdisjoint(b[col]), (profile, col)
        case = case_from_row(b.iloc[-1], spec)
        ((key, value),) = profile.items()
        assert getattr(case.profile, key) == value
        assert case.profile.speed_fluctuation_pct == b["speed_fluctuation_pct"].iloc[-1]
    # the defaults written out are the same spec
    same = parse_spec({**fluct_spec().model_dump(), "profile": ProfileSpec().model_dump()})
    pd.testing.assert_frame_equal(a, expand(same, MH, FV))
    assert spec_hash(same) == spec_hash(fluct_spec())


def test_profile_spec_is_the_operating_profile_less_the_axes():
    """[profile] and the two axes together give every field of OperatingProfile, each once."""
    fixed = set(ProfileSpec.model_fields)
    assert fixed.isdisjoint(PROFILE_AXES)
    assert fixed | set(PROFILE_AXES) == set(OperatingProfile.model_fields)
    defaults = OperatingProfile()
    for name in fixed:
        assert getattr(ProfileSpec(), name) == getattr(defaults, name), name


def test_profile_from_toml(tmp_path):
    spec = load_spec(
        write(
            tmp_path,
            GRID_TOML.replace("replicates = 2", "replicates = 2\nspeed_fluctuation_pct = [0, 0.5]")
            + '\n[profile]\nspeed_fluctuation = "random"\nspeed_fluctuation_hz = 4\n',
        )
    )
    assert spec.profile == ProfileSpec(speed_fluctuation="random", speed_fluctuation_hz=4.0)
    assert spec.grid.speed_fluctuation_pct == (0.0, 0.5)
    assert spec.n_cases == 2 * (3 * 2 * 2 * 2 * 2)
    df = expand(spec, MH, FV)
    case = case_from_row(df[df["speed_fluctuation_pct"] == 0.5].iloc[0], spec)
    assert case.profile == OperatingProfile(
        speed_fluctuation="random", speed_fluctuation_hz=4.0, speed_fluctuation_pct=0.5
    )


def test_random_profile_axes_are_sampled_in_range_and_stratified():
    n = 32
    df = expand(
        random_spec(n=n, speed_fluctuation_pct=[0.0, 2.0], torque_fluctuation_pct=[1.0, 5.0]),
        MH,
        FV,
    )
    for axis, (low, high) in (
        ("speed_fluctuation_pct", (0.0, 2.0)),
        ("torque_fluctuation_pct", (1.0, 5.0)),
    ):
        x = df[axis].to_numpy()
        assert (x >= low).all() and (x <= high).all()
        assert sorted(np.floor((x - low) / (high - low) * n).astype(int)) == list(range(n)), axis
    # only the profile axes widened: the design is not "all fixed"
    one = expand(
        random_spec(
            n=5,
            input_speed_rpm=[6060, 6060],
            input_torque_nm=[350.1, 350.1],
            wear_severity=[0.0, 0.0],
            n_planets=[4],
            speed_fluctuation_pct=[0.0, 1.0],
        ),
        MH,
        FV,
    )
    assert one["case_id"].is_unique and one["speed_fluctuation_pct"].nunique() == 5


@pytest.mark.parametrize("method", ["latin_hypercube", "uniform"])
def test_random_profile_axes_leave_the_other_draws_unchanged(method):
    """The profile axes have a random stream of their own: the speed, torque, wear and planet
    draws are those of the spec without them, and those cbmsynth drew before they existed."""
    cols = ["input_speed_rpm", "input_torque_nm", "n_planets", "wear_severity"]
    plain = expand(random_spec(method=method), MH, FV)
    wide = expand(
        random_spec(method=method, speed_fluctuation_pct=[0, 1], torque_fluctuation_pct=[0, 5]),
        MH,
        FV,
    )
    key = cols + ["replicate"]
    np.testing.assert_array_equal(
        plain.sort_values(key)[cols].to_numpy(), wide.sort_values(key)[cols].to_numpy()
    )
    # the first draws of this spec, as format 1 (cbmsynth before the profile axes) drew them
    before = {
        "latin_hypercube": {
            "input_speed_rpm": [5179.631597865819, 5335.137056710124],
            "input_torque_nm": [226.6765122367514, 250.08796934063272],
            "n_planets": [3, 3],
            "wear_severity": [0.08643120194782486, 1.398485137379351],
        },
        "uniform": {
            "input_speed_rpm": [5164.485434296925, 5167.964145775551],
            "input_torque_nm": [196.429480732032, 293.0826957186801],
            "n_planets": [3, 3],
            "wear_severity": [1.125940903968997, 1.11890679886731],
        },
    }[method]
    assert plain[cols].head(2).to_dict("list") == before


def test_case_of_in_the_worker_equals_case_from_row():
    from cbmsynth.sweep.worker import case_of

    spec = parse_spec(
        {
            **fluct_spec(torque_fluctuation_pct=[0.0, 3.0]).model_dump(),
            "profile": {"speed_fluctuation": "random", "torque_mast_pct": 1.5},
            "signal": {"duration_s": 0.2},
        }
    )
    df = expand(spec, MH, FV)
    signal, profile = spec.signal.model_dump(mode="json"), spec.profile.model_dump(mode="json")
    for row in df.to_dict("records"):
        assert case_of(row, signal, profile) == case_from_row(row, spec)


def test_case_from_row_needs_the_profile_columns():
    spec = fluct_spec()
    row = expand(spec, MH, FV).iloc[0].to_dict()
    del row["torque_fluctuation_pct"]
    with pytest.raises(InputError, match="^case.torque_fluctuation_pct: missing from the row"):
        case_from_row(row, spec)


def test_a_profile_that_stops_the_shaft_is_a_one_line_case_error():
    """A random fluctuation this large takes the speed below 0 somewhere in the record: the case
    (not the spec) is invalid, with a one-line reason the worker records as the case's error."""
    from cbmsynth.sweep.spec import case_from_values
    from cbmsynth.sweep.worker import case_of

    spec = parse_spec(
        {
            "name": "x",
            "grid": {"speed_fluctuation_pct": [60.0]},
            "profile": {"speed_fluctuation": "random"},
        }
    )
    row = expand(spec, MH, FV).iloc[0].to_dict()
    signal, profile = spec.signal.model_dump(mode="json"), spec.profile.model_dump(mode="json")
    for build in (
        lambda: case_from_row(row, spec),
        lambda: case_from_values(row, spec.signal, spec.profile),
        lambda: case_of(row, signal, profile),
    ):
        with pytest.raises(InputError, match="^case: the speed profile takes the input speed") as e:
            build()
        assert "\n" not in str(e.value)


@pytest.mark.parametrize(
    "name, n_cases",
    [("default", 672), ("fluctuation", 216), ("paper", None), ("large", 100_000), ("pod", 160)],
)
def test_the_shipped_sweep_specs_load(name, n_cases):
    """Every spec in sweeps/ loads; those whose comment states a case count have it."""
    shipped = {p.stem for p in (Path(__file__).parents[2] / "sweeps").glob("*.toml")}
    assert shipped == {"default", "fluctuation", "paper", "large", "pod"}  # each one tested
    spec = load_spec(Path(__file__).parents[2] / "sweeps" / f"{name}.toml")
    if n_cases is not None:
        assert spec.n_cases == n_cases
    assert load_spec(name) == spec  # the same spec by its built-in name


def test_the_checkout_sweeps_are_links_to_the_packaged_specs():
    """One copy of each spec: the package's (it ships in the wheel); sweeps/*.toml link to it."""
    root = Path(__file__).parents[2]
    shipped = sorted((root / "sweeps").glob("*.toml"))
    assert [p.stem for p in shipped] == builtin.names()
    for path in shipped:
        assert path.is_symlink(), f"{path} is a copy, not a link to the packaged spec"
        assert path.resolve() == builtin.path(path.stem).resolve()
        assert path.resolve().is_relative_to(root / "src" / "cbmsynth" / "sweep" / "builtin")


def test_a_spec_by_name_or_path(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    assert spec_file("pod") == builtin.path("pod")
    (tmp_path / "pod").write_text("")  # a built-in name wins, as for configs
    assert spec_file("pod") == builtin.path("pod")
    (tmp_path / "mine").write_text(GRID_TOML)  # a file of another bare name is a file
    assert load_spec("mine").name == "default"
    raises_input_error(lambda: load_spec("defualt"), "spec: not a built-in sweep (default, "
                       "fluctuation, large, paper, pod) or a TOML file (got 'defualt')")
    raises_input_error(lambda: load_spec("sweeps/defualt.toml"), "spec: file not found")
    raises_input_error(lambda: load_spec("defualt.toml"), "spec: file not found")


# ------------------------------------------------------------------------------- units
def test_grid_units_count_crosses_every_point():
    plain = expand(grid_spec(), MH, FV)
    units = expand(grid_spec(units=3), MH, FV)
    assert len(units) == 3 * len(plain)
    assert sorted(units["unit_id"].unique()) == [0, 1, 2]
    assert (plain["unit_id"] == -1).all()
    # one point per (unit, ...): replicates of a point share its unit
    assert units.groupby("point_id")["unit_id"].nunique().max() == 1
    # the condition excludes the unit: a condition holds every unit
    assert units.groupby("condition_id")["unit_id"].nunique().min() == 3
    # rows of one unit are contiguous within a planet count (one unit's dynamics per batch)
    for _, g in units.groupby("n_planets"):
        assert (np.diff(g["unit_id"].to_numpy()) >= 0).all()


def test_grid_unit_list_and_ids_stable():
    a = expand(grid_spec(units=[4, 7]), MH, FV)
    b = expand(grid_spec(units=[7, 4, 9]), MH, FV)
    assert sorted(a["unit_id"].unique()) == [4, 7]
    common = b[b["unit_id"].isin([4, 7])].sort_values("case_id")
    assert a.sort_values("case_id")["case_id"].tolist() == common["case_id"].tolist()
    assert a.sort_values("case_id")["seed"].tolist() == common["seed"].tolist()


def test_a_spec_without_units_keeps_its_ids():
    """Adding the units axis left every id and seed of a spec without it unchanged."""
    df = expand(grid_spec(), MH, FV)
    other = expand(grid_spec(units=2), MH, FV)
    assert not set(df["case_id"]) & set(other["case_id"])
    first = df.iloc[0]
    assert (first["unit_id"], first["input_speed_rpm"], first["wear_severity"]) == (-1, 5454.0, 0.0)


def test_random_units_are_drawn_balanced_and_leave_other_draws():
    cols = ["input_speed_rpm", "input_torque_nm", "n_planets", "wear_severity"]
    plain = expand(random_spec(), MH, FV)
    units = expand(random_spec(units=8), MH, FV)
    counts = units["unit_id"].value_counts()
    assert sorted(counts.index) == list(range(8)) and counts.max() - counts.min() <= 1
    key = cols + ["replicate"]
    np.testing.assert_array_equal(
        plain.sort_values(key)[cols].to_numpy(), units.sort_values(key)[cols].to_numpy()
    )


def test_case_from_row_carries_the_unit():
    spec = grid_spec(units=[5])
    row = expand(spec, MH, FV).iloc[0]
    assert case_from_row(row, spec).unit == 5
    plain = grid_spec()
    assert case_from_row(expand(plain, MH, FV).iloc[0], plain).unit is None


@pytest.mark.parametrize(
    "units, where",
    [(0, "spec.grid.units"), (-3, "spec.grid.units"), ([1, 1], "spec.grid.units"),
     ([], "spec.grid.units"), ([-1], "spec.grid.units"), ("8", "spec.grid.units")],
)
def test_bad_units_are_one_line(units, where):
    with pytest.raises(InputError) as info:
        grid_spec(units=units)
    msg = str(info.value)
    assert msg.startswith(where) and "\n" not in msg, msg


def test_bad_random_unit_count():
    with pytest.raises(InputError, match="spec.random.units"):
        random_spec(units=0)


# ------------------------------------------------------------------------------- faults
CRACK = "crack:pinion:tooth=3:depth=1mm"
OUTER = "bearing_outer:a_duplex_ball:length=1mm"


def test_grid_faults_cross_every_point_and_share_its_condition():
    plain = expand(grid_spec(), MH, FV)
    faulty = expand(grid_spec(faults=["none", CRACK, OUTER]), MH, FV)
    assert len(faulty) == 3 * len(plain)
    assert sorted(faulty["faults"].unique()) == sorted([CRACK, OUTER, "none"])
    assert (plain["faults"] == "none").all()
    assert faulty.groupby("point_id")["faults"].nunique().max() == 1
    assert faulty.groupby("condition_id")["faults"].nunique().min() == 3
    # the axis is in the ids only when the spec has it (a spec without keeps every id)
    assert not set(plain["case_id"]) & set(faulty["case_id"])
    again = expand(grid_spec(faults=[OUTER, CRACK, "none"]), MH, FV)
    pd.testing.assert_frame_equal(faulty, again)


def test_grid_fault_sets_are_canonical():
    a = expand(grid_spec(faults=["crack:pinion:depth=1mm:tooth=3+" + OUTER]), MH, FV)
    b = expand(grid_spec(faults=[OUTER + "+" + CRACK]), MH, FV)
    assert a["faults"].iloc[0] == f"{OUTER}+{CRACK}"
    assert list(a["case_id"]) == list(b["case_id"])


def test_random_fault_choices_draw_sizes_in_their_range():
    df = expand(random_spec(faults=["none", "crack:pinion:tooth=3:depth=0.2..2mm"]), MH, FV)
    counts = df["faults"].eq("none").value_counts()
    assert abs(counts[True] - counts[False]) <= 1  # stratified choice
    depths = [Case(faults=f).faults[0].size for f in df["faults"] if f != "none"]
    assert len(set(depths)) == len(depths) and min(depths) >= 0.2 and max(depths) <= 2.0
    # the other axes' draws do not depend on the faults axis
    cols = ["input_speed_rpm", "input_torque_nm", "n_planets", "wear_severity"]
    plain = expand(random_spec(), MH, FV)
    key = cols + ["replicate"]
    np.testing.assert_array_equal(
        plain.sort_values(key)[cols].to_numpy(), df.sort_values(key)[cols].to_numpy()
    )


def test_case_from_row_carries_the_faults():
    spec = grid_spec(faults=[CRACK])
    case = case_from_row(expand(spec, MH, FV).iloc[0], spec)
    assert case.faults == Case(faults=CRACK).faults


@pytest.mark.parametrize(
    "grid, words",
    [({"faults": ["none", "none"]}, "duplicate"),
     ({"faults": []}, "at least one"),
     ({"faults": "none"}, "list of fault sets"),
     ({"faults": ["crack:pinion:depth=0.2..2mm"]}, "needs [random]"),
     ({"faults": ["crack:carrier:depth=1mm"]}, "no teeth"),
     ({"faults": [1.5]}, "expected fault text")],
)
def test_bad_fault_axes_are_one_line(grid, words):
    with pytest.raises(InputError) as info:
        grid_spec(**grid)
    msg = str(info.value)
    assert msg.startswith("spec.grid.faults") and "\n" not in msg and words in msg, msg


def test_bad_random_fault_ranges():
    for choice, words in [("crack:pinion:depth=2..0.2mm", "low < high"),
                          ("crack:pinion:depth=0..1mm", "greater than 0")]:
        with pytest.raises(InputError) as info:
            random_spec(faults=[choice])
        assert str(info.value).startswith("spec.random.faults") and words in str(info.value)


def test_the_hash_templates_write_the_canonical_json():
    """The expansion hashes each case's dicts through templates (the keys sorted once, the
    constants encoded once): the text is exactly the canonical JSON of the whole dict, for floats
    of every magnitude, ints, strings with escapes, '%' and non-ASCII, nested constants."""
    from cbmsynth.sweep.spec import _canonical, _json_scalar, _Template

    rng = np.random.default_rng(5)
    constants = {"kind": "case", "profile": {"kind": "sine %", "hz": 2.0, "list": [1, 2.5]},
                 "model_hash": "abc", "format_version": 6}
    keys = ("input_speed_rpm", "n_planets", "wear_severity", "faults", "unit", "seed")
    template = _Template(constants, keys)
    for _ in range(200):
        values = {"input_speed_rpm": float(rng.uniform(0, 1e4)), "n_planets": int(rng.integers(9)),
                  "wear_severity": float(rng.choice([0.0, 1e-17, 1.5, 3e300, 0.1 + 0.2])),
                  "faults": rng.choice(["none", 'crack:"x"%s\\é']), "unit": int(rng.integers(-1, 50)),
                  "seed": int(rng.integers(2**53))}
        values["faults"] = str(values["faults"])
        text = template.format([_json_scalar(values[k]) for k in keys])
        assert text == _canonical({**constants, **values})


# ------------------------------------------------------------------- the table, slice by slice
TABLE_SPECS = {
    "grid with units and faults": lambda: grid_spec(
        units=[4, 1], faults=["none", "chip:gear:tooth=20:fraction=0.3"], replicates=3),
    "grid with fluctuations": lambda: grid_spec(speed_fluctuation_pct=[0.5, 0.0],
                                                torque_fluctuation_pct=[0.0, 2.0]),
    "random with units, faults and healthy points": lambda: random_spec(
        n=120, units=3, replicates=2, healthy_fraction=0.25,
        faults=["none", "crack:pinion:tooth=3:depth=0.2..2mm"]),
    "random at one speed": lambda: random_spec(n=60, input_speed_rpm=[6060, 6060],
                                               n_planets=[4], input_torque_nm=[300, 300]),
    # every point ties on every axis but its fault: the drawn texts order the table
    "random faults at one operating point": lambda: random_spec(
        n=50, input_speed_rpm=[6060, 6060], n_planets=[4], input_torque_nm=[300, 300],
        wear_severity=[0, 0], units=2,
        faults=["crack:pinion:tooth=3:depth=0.2..2mm", "chip:gear:tooth=20:fraction=0.1..0.5"]),
}


@pytest.mark.parametrize("name", TABLE_SPECS)
def test_the_case_table_gives_the_expanded_table_slice_by_slice(name):
    """Any slice or any rows of a CaseTable are those rows of the whole table, which is sorted
    by its documented keys; each condition's first row is where drop_duplicates finds it."""
    spec = TABLE_SPECS[name]()
    full = expand(spec, MH, FV)
    table = CaseTable(spec, MH, FV)
    assert len(table) == len(full) == spec.n_cases
    keys = ["n_planets", "unit_id", "input_speed_rpm", "input_torque_nm", "speed_fluctuation_pct",
            "torque_fluctuation_pct", "wear_severity", "faults", "replicate"]
    pd.testing.assert_frame_equal(full.sort_values(keys, kind="stable"), full)
    rng = np.random.default_rng(3)
    for start in [0, len(full) - 5, *rng.integers(0, len(full), 4)]:
        pd.testing.assert_frame_equal(table.rows(start, start + 7), full.iloc[start:start + 7])
    rows = np.sort(rng.choice(len(full), 9, replace=False))
    pd.testing.assert_frame_equal(table.frame(rows), full.iloc[rows])
    assert table.case_ids(5, 9) == full["case_id"].iloc[5:9].tolist()
    first = full.drop_duplicates("condition_id").index.to_numpy()
    np.testing.assert_array_equal(table.condition_rows, first)
    if name.startswith("random at one") or name.endswith("one operating point"):
        assert len(first) == 1  # one condition: the other axes vary


def test_a_million_case_table_holds_nothing_per_case():
    """A grid's table computes its rows from their index: a million cases (the most one catalog
    holds) cost no memory until a slice is asked for (the expanded table took ~1.8 KiB a case)."""
    import tracemalloc

    spec = grid_spec(replicates=41_666)  # 24 points: 999,984 cases
    tracemalloc.start()
    try:
        table = CaseTable(spec, MH, FV)
        last = table.rows(len(table) - 16, len(table))
        conditions = table.condition_rows
        peak = tracemalloc.get_traced_memory()[1]
    finally:
        tracemalloc.stop()
    assert len(table) == 999_984 and len(last) == 16 and len(conditions) == 8
    assert last["replicate"].tolist() == list(range(41_650, 41_666))
    assert peak < 2**20, peak


def test_a_table_of_a_million_points_holds_only_its_conditions():
    """A grid of a million points (a thousand speeds by a thousand torques) holds one row number
    per operating condition: 8 MB, not the ~2 GB the expanded table took."""
    import tracemalloc

    spec = grid_spec(input_speed_rpm=list(np.linspace(4000.0, 7000.0, 1000)),
                     input_torque_nm=list(np.linspace(100.0, 400.0, 1000)),
                     n_planets=[4], wear_severity=[0.0], replicates=1)
    tracemalloc.start()
    try:
        table = CaseTable(spec, MH, FV)
        conditions = table.condition_rows
        rows = table.rows(500_000, 500_016)
        peak = tracemalloc.get_traced_memory()[1]
    finally:
        tracemalloc.stop()
    assert len(table) == len(conditions) == 1_000_000
    assert rows["input_speed_rpm"].nunique() == 1 and rows["input_torque_nm"].is_monotonic_increasing
    assert peak < 3 * conditions.nbytes, peak

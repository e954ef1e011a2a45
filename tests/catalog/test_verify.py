"""Catalog verification: a clean catalog passes; each injected fault is found and names its batch;
--repair removes what a resumed sweep regenerates, after which the catalog verifies and resumes to
the original bytes; CLI exit codes."""

from __future__ import annotations

import hashlib
import io
import json
import shutil
from pathlib import Path

import numpy as np
import pyarrow as pa
import pyarrow.parquet as pq
import pytest
import zarr
from click.testing import CliRunner

from cbmsynth.catalog.store import FORMAT_VERSION
from cbmsynth.catalog.verify import verify
from cbmsynth.cli import main
from cbmsynth.errors import InputError
from cbmsynth.sweep.engine import run_sweep
from helpers import tree_digest

SPEC = Path(__file__).parents[1] / "data" / "specs" / "small.toml"
BATCH = 4


@pytest.fixture(scope="module")
def original(tmp_path_factory):
    path = tmp_path_factory.mktemp("verify") / "small"
    run_sweep(str(SPEC), catalog=str(path), workers=1, batch_size=BATCH, progress=False)
    return path


@pytest.fixture
def cat(original, tmp_path):
    path = tmp_path / "small"
    shutil.copytree(original, path)
    return path


def chunk(path: Path, b: int) -> Path:
    return path / "signals.zarr" / "acceleration" / "c" / str(b) / "0" / "0"


def tacho_chunk(path: Path, b: int) -> Path:
    return path / "signals.zarr" / "tachometer" / "c" / str(b) / "0" / "0"


def marker(path: Path, b: int) -> Path:
    return path / "commits" / f"batch-{b:06d}.json"


def fragment(path: Path, b: int) -> Path:
    return path / "cases" / f"part-{b:06d}.parquet"


def flip_byte(p: Path, pos: int | None = None) -> None:
    data = bytearray(p.read_bytes())
    pos = len(data) // 2 if pos is None else pos
    data[pos] ^= 0xFF
    p.write_bytes(bytes(data))


def problems_of(path: Path, batch: int) -> list[str]:
    return [p for p in verify(str(path)).problems if p.startswith(f"batch {batch}:")]


def write_fragment(p: Path, table: pa.Table) -> str:
    sink = io.BytesIO()
    pq.write_table(table, sink, compression="zstd")
    p.write_bytes(sink.getvalue())
    return hashlib.sha256(sink.getvalue()).hexdigest()


def test_clean_catalog_verifies(cat):
    report = verify(str(cat))
    assert report.ok and report.problems == [] and report.repaired == []
    assert report.n_batches == 4 and report.n_committed == 4
    before = tree_digest(cat)
    assert verify(str(cat), repair=True).repaired == []
    assert tree_digest(cat) == before  # a clean catalog is never touched


def test_flipped_byte_in_signals_chunk(cat):
    """The chunk's crc32c catches it at decode (a value changed and re-encoded is the marker's
    sha256's to catch: test_altered_tachometer_value_is_found_and_repaired)."""
    flip_byte(chunk(cat, 1))
    found = problems_of(cat, 1)
    assert any("signals chunk signals.zarr/acceleration/c/1/0/0 is unreadable" in p
               and "checksum do not match" in p for p in found), found
    others = [p for p in verify(str(cat)).problems if not p.startswith("batch 1:")]
    assert others == []


def test_undecodable_signals_chunk(cat):
    flip_byte(chunk(cat, 2), pos=20)  # inside the zstd frame header: cannot be decoded
    found = problems_of(cat, 2)
    assert any(
        "signals chunk signals.zarr/acceleration/c/2/0/0 is unreadable" in p for p in found
    ), found


def test_deleted_chunk_of_committed_batch(cat):
    chunk(cat, 2).unlink()
    found = problems_of(cat, 2)
    assert any("signals chunk signals.zarr/acceleration/c/2/0/0 is missing" in p for p in found), (
        found
    )
    assert any("sha256 does not match" in p for p in found), found


def test_fill_values_in_ok_rows_despite_matching_checksum(cat):
    """A region whose checksum was (re)computed over NaNs: ok rows must not hold fill values."""
    arr = zarr.open_array(str(cat / "signals.zarr" / "acceleration"), mode="r+")
    region = arr[8:12]
    region[1, 0, :10] = np.nan
    arr[8:12] = region
    m = json.loads(marker(cat, 2).read_text())
    m["signals_sha256"] = hashlib.sha256(region.tobytes()).hexdigest()
    marker(cat, 2).write_text(json.dumps(m))
    found = problems_of(cat, 2)
    assert found == ["batch 2: signals rows [9] have status ok but hold fill values"], found


def test_flipped_byte_in_tachometer_chunk(cat):
    flip_byte(tacho_chunk(cat, 1))
    found = problems_of(cat, 1)
    assert any(
        "tachometer region 4..7 sha256 does not match" in p
        or "tachometer chunk signals.zarr/tachometer/c/1/0/0 is unreadable" in p
        for p in found
    ), found
    assert not any("signals region" in p for p in found), found  # the acceleration is intact
    others = [p for p in verify(str(cat)).problems if not p.startswith("batch 1:")]
    assert others == []


def test_altered_tachometer_value_is_found_and_repaired(original, cat):
    """A decodable chunk with one sample changed: only the marker's tachometer_sha256 catches it;
    repair uncommits the batch (marker first) and a resume restores the original bytes."""
    before = tree_digest(cat)
    arr = zarr.open_array(str(cat / "signals.zarr" / "tachometer"), mode="r+")
    region = arr[12:16]
    region[2, 0, 100] += 0.25
    arr[12:16] = region
    assert problems_of(cat, 3) == [
        "batch 3: tachometer region 12..15 sha256 does not match its commit marker"
    ]
    report = verify(str(cat), repair=True)
    assert report.ok, report.problems
    assert "removed commits/batch-000003.json" in report.repaired
    assert "removed signals.zarr/tachometer/c/3/0/0" in report.repaired
    assert "removed signals.zarr/acceleration/c/3/0/0" in report.repaired
    resumed = run_sweep(str(SPEC), catalog=str(cat), workers=1, batch_size=BATCH, progress=False)
    assert resumed.batches_run == 1
    assert tree_digest(cat) == before == tree_digest(original)


def test_deleted_tachometer_chunk_of_committed_batch(cat):
    tacho_chunk(cat, 2).unlink()
    found = problems_of(cat, 2)
    assert any("tachometer chunk signals.zarr/tachometer/c/2/0/0 is missing" in p for p in found), (
        found
    )
    assert any("tachometer region 8..11 sha256 does not match" in p for p in found), found


def test_fill_values_in_ok_tachometer_rows(cat):
    arr = zarr.open_array(str(cat / "signals.zarr" / "tachometer"), mode="r+")
    region = arr[0:4]
    region[3, 0, -5:] = np.nan
    arr[0:4] = region
    m = json.loads(marker(cat, 0).read_text())
    m["tachometer_sha256"] = hashlib.sha256(region.tobytes()).hexdigest()
    marker(cat, 0).write_text(json.dumps(m))
    assert problems_of(cat, 0) == [
        "batch 0: tachometer rows [3] have status ok but hold fill values"
    ]


def test_marker_without_tachometer_hash(cat):
    m = json.loads(marker(cat, 2).read_text())
    del m["tachometer_sha256"]
    marker(cat, 2).write_text(json.dumps(m))
    found = problems_of(cat, 2)
    assert "batch 2: commit marker has no tachometer_sha256" in found, found


def test_orphan_tachometer_chunk_of_an_uncommitted_batch(cat):
    marker(cat, 1).unlink()
    found = problems_of(cat, 1)
    assert any(
        "tachometer chunk signals.zarr/tachometer/c/1/0/0 exists but the batch is not committed"
        in p
        for p in found
    ), found
    report = verify(str(cat), repair=True)
    assert report.ok and "removed signals.zarr/tachometer/c/1/0/0" in report.repaired
    assert not tacho_chunk(cat, 1).exists()


def test_tachometer_array_must_match_manifest(cat):
    m = json.loads((cat / "manifest.json").read_text())
    m["tachometers"] = ["tacho_A", "tacho_B"]
    (cat / "manifest.json").write_text(json.dumps(m))
    problems = verify(str(cat)).problems
    assert any(
        p.startswith(
            "signals.zarr/tachometer: shape (16, 1, 2560) is not (16, 2, 2560); chunks "
            "(4, 1, 2560) are not (4, 2, 2560)"
        )
        for p in problems
    ), problems
    assert not any(p.startswith("batch ") for p in problems), problems  # acceleration checks ran
    m["tachometers"] = "tacho_A"
    (cat / "manifest.json").write_text(json.dumps(m))
    assert verify(str(cat)).problems == [
        "manifest.json: invalid tachometers; nothing else can be checked"
    ]


def test_missing_tachometer_array(cat):
    shutil.rmtree(cat / "signals.zarr" / "tachometer")
    problems = verify(str(cat)).problems
    assert problems == [
        "signals.zarr/tachometer: missing (no zarr.json); tachometer checks skipped"
    ], problems


def test_a_format_1_catalog_is_refused_with_a_clear_message(cat):
    from cbmsynth.catalog.reader import Catalog

    m = json.loads((cat / "manifest.json").read_text())
    m["format_version"] = 1
    (cat / "manifest.json").write_text(json.dumps(m))
    text = (f"format version 1: this cbmsynth writes and reads {FORMAT_VERSION}; regenerate the "
            "catalog")
    assert verify(str(cat)).problems == [
        f"manifest.json: {text} (cbmsynth sweep <spec> "
        "--catalog <path> --overwrite); nothing else can be checked"
    ]
    with pytest.raises(InputError, match=f"^catalog: {text}"):
        Catalog.open(str(cat))
    before = tree_digest(cat)
    with pytest.raises(InputError, match=f"^catalog: {text}"):
        run_sweep(str(SPEC), catalog=str(cat), workers=1, batch_size=BATCH, progress=False)
    assert tree_digest(cat) == before  # refused before anything was written
    res = CliRunner().invoke(main, ["info", str(cat)])
    assert res.exit_code == 2 and text in res.output


@pytest.mark.parametrize("how", ["truncate", "alter"])
def test_truncated_or_altered_fragment(cat, how):
    p = fragment(cat, 3)
    if how == "truncate":
        p.write_bytes(p.read_bytes()[:-100])
    else:  # a valid Parquet file with one value changed
        table = pq.read_table(p)
        col = table.schema.get_field_index("wear_severity")
        values = table.column(col).to_numpy().copy()
        values[0] += 0.5
        write_fragment(p, table.set_column(col, "wear_severity", pa.array(values)))
    found = problems_of(cat, 3)
    assert any("fragment cases/part-000003.parquet sha256 does not match" in p for p in found), (
        found
    )
    if how == "truncate":
        assert any("is unreadable" in p for p in found), found


def test_fragment_rows_must_match_marker(cat):
    """A fragment re-written with wrong row numbers and a forged checksum is still caught."""
    table = pq.read_table(fragment(cat, 1))
    col = table.schema.get_field_index("row")
    table = table.set_column(col, "row", pa.array(np.arange(4, dtype=np.int64)))
    m = json.loads(marker(cat, 1).read_text())
    m["fragment_sha256"] = write_fragment(fragment(cat, 1), table)
    marker(cat, 1).write_text(json.dumps(m))
    assert problems_of(cat, 1) == ["batch 1: fragment rows are not 4..7"]


def test_deleted_marker_leaves_orphans(cat):
    marker(cat, 0).unlink()
    found = problems_of(cat, 0)
    assert any("fragment cases/part-000000.parquet has no commit marker" in p for p in found)
    assert any(
        "signals chunk signals.zarr/acceleration/c/0/0/0 exists but the batch is not committed" in p
        for p in found
    ), found
    report = verify(str(cat))
    assert any("status is 'complete' but only 3 of 4" in p for p in report.problems)
    assert report.n_committed == 3


def test_tmp_files_anywhere(cat):
    (cat / "cases" / "part-000002.parquet.0123456789ab.tmp").write_bytes(b"half")
    (cat / "signals.zarr" / "junk.tmp").write_bytes(b"")
    report = verify(str(cat))
    assert any(
        p.startswith("batch 2: cases/part-000002.parquet.0123456789ab.tmp: leftover temporary file")
        for p in report.problems
    ), report.problems
    assert any("signals.zarr/junk.tmp: leftover temporary file" in p for p in report.problems)
    assert len(report.problems) == 2


def test_unknown_files_in_cases_and_commits(cat):
    (cat / "cases" / "notes.txt").write_text("x")
    (cat / "commits" / "batch-1.json").write_text("{}")
    problems = verify(str(cat), repair=True).problems  # not ours to delete
    assert "cases/notes.txt: unknown file (not part-NNNNNN.parquet)" in problems
    assert "commits/batch-1.json: unknown file (not batch-NNNNNN.json)" in problems
    assert (cat / "cases" / "notes.txt").exists()


def test_invalid_marker_json(cat):
    marker(cat, 3).write_text("{not json")
    found = problems_of(cat, 3)
    assert any("commit marker commits/batch-000003.json is not valid JSON" in p for p in found)


def test_duplicate_case_id_is_found_and_not_repaired(cat):
    """Batch 3's fragment re-written with a case id of batch 0, under a forged marker."""
    dup = json.loads(marker(cat, 0).read_text())["case_ids"][0]
    table = pq.read_table(fragment(cat, 3))
    col = table.schema.get_field_index("case_id")
    ids = table.column(col).to_pylist()
    ids[0] = dup
    m = json.loads(marker(cat, 3).read_text())
    m["fragment_sha256"] = write_fragment(
        fragment(cat, 3), table.set_column(col, "case_id", pa.array(ids))
    )
    m["case_ids"] = ids
    marker(cat, 3).write_text(json.dumps(m, indent=2, sort_keys=True))
    report = verify(str(cat))
    assert report.problems == [
        "signals.zarr/case: the ids of batch 3 are not its commit marker's (not repairable: "
        "regenerate with --overwrite)",
        f"batch 3: case id {dup} is also in committed batch 0 (duplicate; "
        "not repaired: find which batch is wrong)",
    ]
    before = tree_digest(cat)
    again = verify(str(cat), repair=True)
    assert not again.ok and again.repaired == [] and tree_digest(cat) == before


def test_forged_copy_under_another_batch_name(cat):
    """Batch 1's fragment copied over batch 3's with a marker forged to match it."""
    shutil.copy(fragment(cat, 1), fragment(cat, 3))
    m = json.loads(marker(cat, 1).read_text())
    m.update(batch=3, start=12, stop=16)
    m["signals_sha256"] = json.loads(marker(cat, 3).read_text())["signals_sha256"]
    marker(cat, 3).write_text(json.dumps(m))
    found = problems_of(cat, 3)
    assert any("is also in committed batch 1 (duplicate" in p for p in found), found
    assert any("fragment rows are not 12..15" in p for p in found), found


@pytest.mark.parametrize(
    "content", [b'{"format_version": 1, ', b"\x00\xff", b"[]", b'{"format_version": 7}']
)
def test_corrupt_manifest(cat, content):
    (cat / "manifest.json").write_bytes(content)
    report = verify(str(cat))
    assert not report.ok and report.problems[0].startswith("manifest.json: ")
    before = tree_digest(cat)
    assert verify(str(cat), repair=True).repaired == [] and tree_digest(cat) == before


@pytest.mark.parametrize("content", [b'{"format_version": 6, ', b"[]", b'{"name": "small"}'])
def test_rerunning_the_sweep_regenerates_an_unreadable_manifest(cat, content):
    """The manifest derives from the spec and the config: the same sweep, rerun, writes it again
    when its commit markers list exactly the spec's case ids (which hash every parameter, the
    config and the format version), and the tree is byte-identical; with one marker that is not
    the spec's the resume is refused in one line."""
    before = tree_digest(cat)
    (cat / "manifest.json").write_bytes(content)
    assert "regenerates it from its spec" in verify(str(cat)).problems[0]
    run_sweep(str(SPEC), catalog=str(cat), workers=1, batch_size=BATCH, progress=False)
    assert tree_digest(cat) == before and verify(str(cat)).ok
    (cat / "manifest.json").write_bytes(content)
    m = json.loads(marker(cat, 2).read_text())
    m["case_ids"][0] = "0" * 16
    marker(cat, 2).write_text(json.dumps(m))
    with pytest.raises(InputError, match="no commit marker shows the batches are this sweep's"):
        run_sweep(str(SPEC), catalog=str(cat), workers=1, batch_size=BATCH, progress=False)


def test_manifest_inconsistent_counts(cat):
    m = json.loads((cat / "manifest.json").read_text())
    m["n_batches"] = 5
    (cat / "manifest.json").write_text(json.dumps(m))
    assert verify(str(cat)).problems == [
        "manifest.json: n_batches 5 is not ceil(n_cases 16 / batch_size 4) = 4; nothing else can "
        "be checked"
    ]
    del m["channels"]
    (cat / "manifest.json").write_text(json.dumps(m))
    assert "missing keys channels" in verify(str(cat)).problems[0]


def test_signals_array_must_match_manifest(cat):
    m = json.loads((cat / "manifest.json").read_text())
    m["n_samples"] = 1000
    (cat / "manifest.json").write_text(json.dumps(m))
    problems = verify(str(cat)).problems
    c = len(m["channels"])
    assert any(
        p.startswith(f"signals.zarr/acceleration: shape (16, {c}, 2560) is not (16, {c}, 1000)")
        for p in problems
    ), problems


def test_fsspec_url(original):
    """The same checks and repairs through fsspec (memory://), not only local folders."""
    import fsspec

    fs = fsspec.filesystem("memory")
    fs.put(str(original), "/verify-mem", recursive=True)
    try:
        assert verify("memory://verify-mem").ok
        fs.rm("/verify-mem/signals.zarr/acceleration/c/1/0/0")
        assert any(
            p.startswith("batch 1: signals chunk signals.zarr/acceleration/c/1/0/0 is missing")
            for p in verify("memory://verify-mem").problems
        )
        report = verify("memory://verify-mem", repair=True)
        assert report.ok and "removed commits/batch-000001.json" in report.repaired
    finally:
        fs.rm("/verify-mem", recursive=True)


def test_not_a_catalog(tmp_path):
    with pytest.raises(InputError, match="not a cbmsynth catalog"):
        verify(str(tmp_path / "missing"))
    (tmp_path / "empty").mkdir()
    with pytest.raises(InputError, match="not a cbmsynth catalog"):
        verify(str(tmp_path / "empty"))


def test_repair_then_resume_gives_the_original_bytes(original, cat):
    before = tree_digest(cat)
    flip_byte(chunk(cat, 1))  # checksum mismatch
    p = fragment(cat, 2)
    p.write_bytes(p.read_bytes()[:-50])  # truncated fragment
    marker(cat, 0).unlink()  # orphan fragment + chunk
    (cat / "cases" / "part-000000.parquet.0123456789ab.tmp").write_bytes(b"half")
    (cat / "commits" / "batch-000001.json.0123456789ab.tmp").write_bytes(b"{")
    untouched = {k: v for k, v in before.items() if "000003" in k or "/3/" in k}
    assert len(untouched) >= 3  # batch 3: marker, fragment, signals and reference chunks

    report = verify(str(cat), repair=True)
    assert report.ok, report.problems
    assert {"batch 0", "batch 1", "batch 2"} <= {p.split(":")[0] for p in report.found}
    assert "removed commits/batch-000001.json" in report.repaired
    assert "removed cases/part-000002.parquet" in report.repaired
    assert "removed signals.zarr/acceleration/c/0/0/0" in report.repaired
    assert not any("000003" in r or "/3/" in r for r in report.repaired)
    after = tree_digest(cat)
    assert {k: after.get(k) for k in untouched} == untouched  # the valid batch is never touched
    assert not any(k.endswith(".tmp") for k in after)
    assert verify(str(cat)).ok

    resumed = run_sweep(str(SPEC), catalog=str(cat), workers=1, batch_size=BATCH, progress=False)
    assert resumed.batches_run == 3
    assert tree_digest(cat) == before == tree_digest(original)
    assert verify(str(cat)).ok


def test_cli_exit_codes_and_json(cat, tmp_path):
    runner = CliRunner()
    res = runner.invoke(main, ["verify", str(cat)])
    assert res.exit_code == 0, res.output
    assert res.output.strip().endswith("ok (4/4 batches committed)")

    chunk(cat, 2).unlink()
    res = runner.invoke(main, ["verify", str(cat)])
    assert res.exit_code == 1
    assert "batch 2: signals chunk signals.zarr/acceleration/c/2/0/0 is missing" in res.output
    assert "repairable with --repair" in res.output.splitlines()[-1]

    res = runner.invoke(main, ["verify", str(cat), "--json"])
    assert res.exit_code == 1
    data = json.loads(res.output)
    assert data["ok"] is False and any(p.startswith("batch 2:") for p in data["problems"])

    res = runner.invoke(main, ["verify", str(cat), "--repair"])
    assert res.exit_code == 0, res.output
    assert "repair: removed commits/batch-000002.json" in res.output
    assert runner.invoke(main, ["verify", str(cat)]).exit_code == 0

    (tmp_path / "plain").mkdir()
    (tmp_path / "plain" / "a.txt").write_text("x")
    for target in (tmp_path / "plain", tmp_path / "nope"):
        res = runner.invoke(main, ["verify", str(target)])
        assert res.exit_code == 2 and "not a cbmsynth catalog" in res.output


def _coordinate_chunk(path: Path, group: str, name: str) -> Path:
    return path / group / name / "c" / "0"


@pytest.mark.parametrize(
    "group, name",
    [("signals.zarr", "case"), ("signals.zarr", "time"), ("signals.zarr", "severity_class"),
     ("references.zarr", "input_speed_rpm")],
)
def test_a_flipped_byte_in_a_coordinate_is_found(cat, group, name):
    """The coordinates carry crc32c checksums: a flipped byte (which would silently mislabel
    cases) fails the decode and verify names the array."""
    flip_byte(_coordinate_chunk(cat, group, name))
    found = verify(str(cat)).problems
    assert any(p.startswith(f"{group}/{name}: coordinate does not decode") for p in found), found


def test_a_flipped_byte_in_a_reference_chunk_is_found_and_repaired(original, cat):
    rel = cat / "references.zarr" / "line_amplitude" / "c" / "0" / "0" / "0"  # conditions 0-3
    flip_byte(rel)
    found = verify(str(cat)).problems
    assert any("reference chunk references.zarr/line_amplitude/c/0/0/0 (conditions 0..3) does not "
               "decode" in p for p in found), found
    report = verify(str(cat), repair=True)
    assert report.ok, report.problems
    run_sweep(str(SPEC), catalog=str(cat), workers=1, batch_size=BATCH, progress=False)
    assert tree_digest(cat) == tree_digest(original)


def test_a_flipped_byte_in_conditions_parquet_is_found(cat):
    p = cat / "conditions.parquet"
    data = bytearray(p.read_bytes())
    data[len(b"PAR1") + 40] ^= 0xFF  # inside the first data page
    p.write_bytes(bytes(data))
    found = verify(str(cat)).problems
    assert any(x.startswith("conditions.parquet: unreadable") for x in found), found


def test_edited_units_attribute_is_found(cat):
    meta = cat / "signals.zarr" / "acceleration" / "zarr.json"
    doc = json.loads(meta.read_text())
    doc["attributes"]["units"] = "g"
    meta.write_text(json.dumps(doc))
    found = verify(str(cat)).problems
    assert any("attribute units is 'g', not the spec's 'm s-2'" in p for p in found), found


def test_an_edited_dataset_card_is_rewritten_by_repair(original, cat):
    (cat / "README.md").write_text("# my notes\n")
    assert any(p.startswith("README.md: the dataset card is not") for p in verify(str(cat)).problems)
    report = verify(str(cat), repair=True)
    assert report.ok and "rewrote README.md" in report.repaired
    assert (cat / "README.md").read_bytes() == (original / "README.md").read_bytes()


def test_an_edited_spec_in_a_valid_manifest_is_found(cat):
    m = json.loads((cat / "manifest.json").read_text())
    m["spec"]["seed"] += 1  # still a valid manifest; no longer the sweep its ids were made from
    (cat / "manifest.json").write_text(json.dumps(m))
    found = verify(str(cat)).problems
    assert any(p.startswith("manifest.json: its spec does not hash to its spec_hash")
               for p in found), found

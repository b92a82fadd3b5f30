"""The dataset format has one owner: rvfault.datasets.schema; datasets/README.md matches it, and
the files written follow it."""

import json
import re
from pathlib import Path

import pyarrow.parquet as pq
import pytest

from rvfault.datasets import schema

ROOT = Path(__file__).resolve().parents[2]
README = ROOT / "datasets" / "README.md"


def readme_tables() -> dict:
    """{table: [(column, type, unit, meaning)]} of the column tables in datasets/README.md."""
    text = README.read_text(encoding="utf-8")
    out = {}
    for table in schema.TABLES:
        m = re.search(rf"^## {table}\n(.*?)(?=^## |\Z)", text, re.S | re.M)
        assert m, f"datasets/README.md has no '## {table}' section"
        rows = [line for line in m.group(1).splitlines() if line.startswith("| ")]
        head = rows.index("| column | type | unit | meaning |")
        cells = []
        for line in rows[head + 1:]:
            parts = [c.strip() for c in line.strip().strip("|").split("|")]
            if len(parts) != 4 or parts[0] == "channel" and parts[1] == "unit":
                break                                   # the next table (channels) begins
            cells.append(tuple(parts))
        out[table] = cells
    return out


@pytest.mark.parametrize("table", schema.TABLES)
def test_readme_column_table_matches_the_schema(table):
    want = [(c.name, c.dtype, c.unit, c.meaning) for c in schema.COLUMNS[table]]
    assert readme_tables()[table] == want, (
        f"datasets/README.md '## {table}' differs from rvfault.datasets.schema.COLUMNS; "
        f"regenerate it with schema.markdown_table({table!r})")


def test_readme_states_the_schema_version_and_manifest_keys():
    text = README.read_text(encoding="utf-8")
    assert f"schema {schema.SCHEMA_VERSION}" in text.splitlines()[0]
    manifest_section = text.split("## manifest.json", 1)[1].split("## ", 1)[0]
    for key in schema.MANIFEST_KEYS:
        assert f"`{key}`" in manifest_section, f"manifest key {key} is not documented"


def test_written_files_follow_the_schema(tiny_dataset):
    from rvfault.dynamics.defects.error_sources import ERROR_SOURCES

    m = json.loads((tiny_dataset / schema.MANIFEST_FILE).read_text())
    assert tuple(sorted(m)) == tuple(sorted(schema.MANIFEST_KEYS))
    assert m["format"] == schema.FORMAT and m["schema_version"] == schema.SCHEMA_VERSION
    sources = [s.name for s in ERROR_SOURCES]
    for table in schema.TABLES:
        for b, s in enumerate(m["shards"][table]):
            assert s["path"] == schema.shard_path(table, b)
            got = pq.read_schema(tiny_dataset / s["path"])
            assert got.equals(schema.arrow_schema(table, sources, 2)), table
    assert m["n_runs"] == sum(s["rows"] for s in m["shards"]["runs"])


def test_parquet_bytes_are_deterministic_and_readable(tmp_path):
    import numpy as np

    x = np.arange(2 * 3 * 5, dtype=np.float32).reshape(2, 3, 5)
    t = schema.signals_table([4, 5], ["a", "b", "c"], ["V", "V", "rad"], 100.0, x)
    data = schema.parquet_bytes(t)
    assert data == schema.parquet_bytes(t)           # same table, same bytes
    (tmp_path / "s.parquet").write_bytes(data)
    back = pq.read_table(tmp_path / "s.parquet")
    assert back.column("run_id").to_pylist() == [4, 4, 4, 5, 5, 5]
    # run-major rows: row (run 5, channel c) holds x[1, 2]
    assert back.column("values")[5].as_py() == x[1, 2].tolist()


def test_shard_path_rejects_an_unknown_table():
    from rvfault.errors import ParameterError

    with pytest.raises(ParameterError, match="unknown table"):
        schema.shard_path("signal", 0)

"""The results table: rows appended whole, a row cut by a kill ignored, the CSV's cells."""

import csv
import io
import json

from apo_kb.batch.table import COLUMNS, ResultsLog, csv_text, read_rows

ROW = {"item": "data/a", "command": "run", "status": "ok", "exit_status": 0, "steps": 2,
       "relations": ["3d-a", None], "models": [["s-to-a"], ["s-to-a", "a-to-c"]], "seconds": 1.5, "error": None}


def test_a_row_cut_short_by_a_kill_is_ignored_and_the_next_starts_a_line(tmp_path):
    path = tmp_path / "results.jsonl"
    path.write_text(json.dumps(ROW) + '\n{"item": "data/b", "stat')
    assert list(read_rows(path)) == ["data/a"]
    with ResultsLog(path) as log:
        log.append(dict(ROW, item="data/b"))
    assert list(read_rows(path)) == ["data/a", "data/b"]
    assert path.read_text().splitlines()[1] == '{"item": "data/b", "stat'


def test_the_last_row_of_an_item_wins(tmp_path):
    path = tmp_path / "results.jsonl"
    path.write_text(json.dumps(dict(ROW, status="timeout")) + "\n" + json.dumps(ROW) + "\n")
    assert read_rows(path)["data/a"]["status"] == "ok"
    assert read_rows(tmp_path / "none.jsonl") == {}


def test_the_csv_has_every_column_and_flat_cells():
    rows = list(csv.reader(io.StringIO(csv_text([ROW]))))
    assert tuple(rows[0]) == COLUMNS
    cells = dict(zip(rows[0], rows[1]))
    assert cells["relations"] == "3d-a -"   # a step not recognised
    assert cells["models"] == "s-to-a; s-to-a -> a-to-c"
    assert cells["error"] == "" and cells["exit_status"] == "0"

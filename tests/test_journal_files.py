"""tamp.files' JSON-lines journals: a torn last line is dropped, a damaged one elsewhere named."""

from __future__ import annotations

import pytest

from tamp.errors import TampError
from tamp.files import append_record, read_records


def test_a_torn_last_line_is_dropped_and_appends_go_on_after_it(tmp_path):
    p = tmp_path / "j.jsonl"
    append_record(p, {"a": 1})
    p.write_text(p.read_text() + '{"a": ')
    assert read_records(p) == [{"a": 1}]
    append_record(p, {"a": 2})
    assert read_records(p) == [{"a": 1}, {"a": 2}]
    assert read_records(tmp_path / "none.jsonl") == []


def test_a_damaged_line_before_the_last_names_the_file_and_line(tmp_path):
    p = tmp_path / "j.jsonl"
    p.write_text('{"a": 1}\nnot json\n{"a": 3}\n')
    with pytest.raises(TampError, match=r"j.jsonl: line 2 is not JSON"):
        read_records(p)
    assert p.read_text() == '{"a": 1}\nnot json\n{"a": 3}\n'     # nothing lost

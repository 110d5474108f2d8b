"""Reading input files: regular files only, a size limit, one message for every
path that cannot be used."""

import os

import pytest

from apo_kb import InputError
from apo_kb.files import reading
from apo_kb.files.reading import read_bytes

ONE = "expected a readable YAML file; found none that can be used"


def test_a_regular_file_is_read(tmp_path):
    f = tmp_path / "a.yaml"
    f.write_bytes(b"kind: scene\n")
    assert read_bytes(f, "YAML file") == b"kind: scene\n"


def test_missing_unreadable_folder_fifo_and_device_read_alike(tmp_path, monkeypatch):
    os.mkfifo(tmp_path / "fifo")
    paths = [tmp_path / "missing", tmp_path, tmp_path / "fifo", "/dev/zero"]
    for p in paths:
        with pytest.raises(InputError, match=f"^{p}: {ONE}$"):
            read_bytes(p, "YAML file")
    secret = tmp_path / "secret.yaml"
    secret.write_text("x")

    def refuse(*args, **kwargs):
        raise PermissionError(13, "Permission denied")

    monkeypatch.setattr(reading.os, "open", refuse)  # root reads everything; pretend it cannot
    with pytest.raises(InputError, match=f"^{secret}: {ONE}$"):
        read_bytes(secret, "YAML file")


def test_a_file_over_the_limit_is_refused_before_it_is_read(tmp_path):
    f = tmp_path / "big.yaml"
    f.write_bytes(b"x" * 1001)
    with pytest.raises(InputError, match="expected a YAML file of at most 1000 bytes; found 1001 bytes"):
        read_bytes(f, "YAML file", limit=1000)

import shutil

import pytest

from apo_kb.kb.loader import builtin_dirs


@pytest.fixture
def kb_copy(tmp_path):
    """A writable copy of the shipped knowledge: tmp/task_models, tmp/surface_rules."""
    for d in builtin_dirs():
        shutil.copytree(d, tmp_path / d.name)
    return tmp_path


def edit(path, old, new, count=1):
    text = path.read_text()
    assert old in text, f"{old!r} not in {path}"
    path.write_text(text.replace(old, new, count))

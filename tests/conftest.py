import shutil
import sys
from pathlib import Path

import pytest
from hypothesis import settings

# Property tests are seeded: the same examples on every run and machine.
settings.register_profile("apo_kb", derandomize=True, deadline=None, print_blob=True)
settings.load_profile("apo_kb")

# tests/ holds shared helpers (normal_sets.py, helpers.py) imported by several test modules.
sys.path.insert(0, str(Path(__file__).parent))

from apo_kb.files.knowledge_files import builtin_dirs  # noqa: E402


@pytest.fixture
def kb_copy(tmp_path):
    """A writable copy of the shipped knowledge: tmp/task_models, tmp/surface_rules."""
    for d in builtin_dirs():
        shutil.copytree(d, tmp_path / d.name)
    return tmp_path


@pytest.fixture
def disk_cache(tmp_path, monkeypatch):
    """A disk cache folder of the test's own (APO_KB_CACHE_DIR), turned on."""
    monkeypatch.setenv("APO_KB_CACHE_DIR", str(tmp_path / "cache"))
    monkeypatch.delenv("APO_KB_NO_CACHE", raising=False)
    return tmp_path / "cache"

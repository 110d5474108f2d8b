"""Helpers shared by the test modules."""

from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
SCENES = REPO / "scenes"


def edit(path, old, new, count=1):
    """Replace ``old`` by ``new`` in the file at ``path``; ``old`` must be there."""
    text = path.read_text()
    assert old in text, f"{old!r} not in {path}"
    path.write_text(text.replace(old, new, count))


def write(tmp_path, text, name="bad.yaml"):
    p = tmp_path / name
    p.write_text(text)
    return p


HEAD = "kind: scene\nmanipulated: block\nobjects:\n" \
       "  - {id: table, fixed: true, shape: {box: {size: [200, 200, 20]}}, pose: {position: [0, 0, -10]}}\n"

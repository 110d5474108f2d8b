"""The items of a batch: what a search finds, their names, their digests."""

import os
import shutil

import pytest

from apo_kb.batch.items import digest_of, find_items
from apo_kb.errors import InputError
from helpers import SCENES

CASTLE = SCENES / "papers" / "001_castle"


@pytest.fixture
def data(tmp_path):
    """data/a (a demonstration.yaml), data/more/b.demonstration.yaml, data/rec (a
    recording), data/scenes (scenes only), data/notes.txt."""
    d = tmp_path / "data"
    shutil.copytree(CASTLE, d / "a")
    (d / "more").mkdir(parents=True)
    for f in CASTLE.glob("s*.yaml"):
        shutil.copy(f, d / "more" / f.name)
    shutil.copy(CASTLE / "demonstration.yaml", d / "more" / "b.demonstration.yaml")
    (d / "rec" / "truth").mkdir(parents=True)
    (d / "rec" / "recording.json").write_text("{}")
    (d / "rec" / "truth" / "demonstration.yaml").write_text("kind: demonstration\n")
    shutil.copytree(CASTLE, d / "scenes", ignore=shutil.ignore_patterns("demonstration.yaml"))
    (d / "notes.txt").write_text("not an item\n")
    return d


def names(items):
    return [(i.name, i.kind) for i in items]


def test_a_search_finds_demonstrations_and_recordings_by_name(data):
    assert names(find_items([data], "run")) == [
        ("data/a", "demonstration"), ("data/more/b.demonstration", "demonstration"), ("data/rec", "recording")]


def test_each_command_takes_its_kind(data):
    assert names(find_items([data / "rec"], "observe")) == [("rec", "recording")]
    with pytest.raises(InputError, match=r"expected a demonstration for 'batch simulate'; found a recording"):
        find_items([data], "simulate")


def test_a_folder_of_scenes_given_itself_is_one_item(data):
    assert names(find_items([data / "scenes"], "run")) == [("scenes", "demonstration")]


def test_a_list_file_names_items_relative_to_itself(data):
    lst = data / "list.txt"
    lst.write_text("# the two castles\na/demonstration.yaml\n\nmore   # a folder\n")
    assert names(find_items([lst], "run")) == [("a", "demonstration"), ("more/b.demonstration", "demonstration")]
    lst.write_text("a\nnowhere\n")
    with pytest.raises(InputError, match=r"list.txt:2:1: expected a demonstration or recording; found no such "
                                         r"path 'nowhere'"):
        find_items([lst], "run")


def test_an_item_is_taken_once_and_names_stay_unique(data, tmp_path):
    shutil.copytree(CASTLE, tmp_path / "other" / "a")
    items = find_items([data / "a", data / "a" / "demonstration.yaml", tmp_path / "other" / "a"], "run")
    assert [i.name for i in items] == ["a", "a-2"]


def test_the_batch_output_folder_and_links_are_not_searched(data):
    shutil.copytree(CASTLE, data / "results" / "items" / "x")
    os.symlink(data, data / "loop")
    assert [i.name for i in find_items([data], "run", exclude=data / "results")] == [
        "data/a", "data/more/b.demonstration", "data/rec"]


@pytest.mark.parametrize("bad, message", [
    ("nowhere", "found no such path 'nowhere'"),
    ("empty", "expected at least one demonstration or recording under .*empty; found none"),
    ("scene.yaml", "expected a demonstration file .kind: demonstration. or a list of paths; found a YAML file"),
])
def test_what_is_not_a_batch_is_refused(tmp_path, monkeypatch, bad, message):
    monkeypatch.chdir(tmp_path)
    (tmp_path / "empty").mkdir()
    shutil.copy(CASTLE / "s1_castle_on_table.yaml", tmp_path / "scene.yaml")
    with pytest.raises(InputError, match=message):
        find_items([bad], "run")


def test_the_digest_follows_the_inputs_and_nothing_else(data):
    a, b = find_items([data / "a", data / "more"], "run")
    before = digest_of(a, "run")
    assert digest_of(a, "run") == before
    assert digest_of(a, "run --keep-going") != before
    (data / "more" / "s1_castle_on_table.yaml").write_text("changed")   # another item's scene
    (data / "a" / "truth").mkdir()
    (data / "a" / "truth" / "poses.json").write_text("{}")              # never an input
    assert digest_of(a, "run") == before
    scene = data / "a" / "s1_castle_on_table.yaml"
    scene.write_text(scene.read_text() + "\n")
    assert digest_of(a, "run") != before

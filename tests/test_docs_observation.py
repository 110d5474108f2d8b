"""The documented commands of the castle recorded, observed and run from its frames (README, cli.md, observation.md), run
as written; a file of its own so that another worker takes it."""

from documented_commands import run_documented


def test_the_documented_observation_commands_run_as_written(tmp_path, monkeypatch, capsys):
    assert run_documented("observation", tmp_path, monkeypatch, capsys) >= 2

"""The documented commands of the castle simulated, with its GIF and frames (README, simulation.md), run
as written; a file of its own so that another worker takes it."""

from documented_commands import run_documented


def test_the_documented_simulation_commands_run_as_written(tmp_path, monkeypatch, capsys):
    assert run_documented("simulation", tmp_path, monkeypatch, capsys) >= 2

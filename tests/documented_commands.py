"""Every ``apo-kb`` command of the README's and the docs' shell blocks, and a
runner that runs them as written, in the pages' order, one chain of commands
(those that read what earlier ones of the chain wrote) in one folder."""

from __future__ import annotations

import re
import shlex
import shutil
from pathlib import Path

from apo_kb.cli import main

DOCS = Path(__file__).resolve().parents[1] / "docs"
MY_KB = DOCS / "tutorial" / "my_kb"


def documented_commands():
    """Every ``apo-kb`` command of the README's and the docs' shell blocks, in
    order, as written (continuations joined, ``&&`` chains split, comments, pipes
    into other programs and redirections left out): (page, command, exit status)."""
    pages = [DOCS.parent / "README.md"] + sorted(DOCS.glob("*.md"))
    for page in pages:
        for block in re.findall(r"```sh\n(.*?)```", page.read_text(), flags=re.S):
            for line in block.replace("\\\n", " ").splitlines():
                line, _, comment = line.partition(" #")
                # a command documented to fail says so: "# exits 4 ..."
                status = re.search(r"exits (\d)", comment)
                for part in line.strip().split("&&"):
                    part = part.split("|")[0].split(">")[0].strip()
                    if part.startswith("apo-kb "):
                        yield page.name, part, int(status.group(1)) if status else 0


def chain_of(command: str) -> str:
    """The chain a command belongs to: a recording and what reads it
    (observation), a simulation (each writes only its own files), the rest."""
    if "castle_rec" in command or "castle_observed" in command:
        return "observation"
    if command.startswith("apo-kb simulate"):
        return "simulation"
    return "other"


def run_documented(chain: str, tmp_path, monkeypatch, capsys) -> int:
    """Run the chain's commands as written in a folder with the repository's
    scenes and docs and the tutorial's folder; each must exit as documented.
    Returns how many ran."""
    for name in ("scenes", "docs"):
        (tmp_path / name).symlink_to(DOCS.parent / name)
    shutil.copytree(MY_KB, tmp_path / "my_kb")  # the tutorial's folder, as its steps leave it
    monkeypatch.chdir(tmp_path)
    ran, done = 0, set()
    for page, command, expected in documented_commands():
        if command in done or chain_of(command) != chain:  # documented on several pages: one run
            continue
        done.add(command)
        status = main(shlex.split(command)[1:])
        err = capsys.readouterr().err
        assert status == expected, f"{page}: {command}: {err}"
        ran += 1
    return ran

"""Writing a proposed task model (:mod:`apo_kb.reasoning.proposal`) as knowledge files.

``DIR/task_models/ID.yaml`` holds the model, ``DIR/task_models/ID.macro.yaml``
its macro; both are checked with the knowledge they join before anything is
written, and neither overwrites a file.
"""

from __future__ import annotations

import tempfile
from datetime import date
from pathlib import Path

import yaml

from .. import __version__
from ..errors import ApoInternalError, InputError
from .knowledge_files import validate
from .outputs import write_output_set

__all__ = ["proposal_texts", "write_proposal"]


def _dump(data) -> str:
    return yaml.safe_dump(data, sort_keys=False, default_flow_style=None, width=100, allow_unicode=True)


def proposal_texts(proposal) -> dict:
    """The two files of a proposal, name -> YAML text."""
    head = (f"# Proposed by apo-kb propose on {date.today().isoformat()} (apo_kb {__version__}).\n"
            + "".join(f"# {line}\n" for line in proposal.notes)
            + "# Edit freely: widen the classes, drop a condition, change the macro's motion.\n")
    return {f"{proposal.id}.yaml": head + _dump({"kind": "task_models", "models": [proposal.model]}),
            f"{proposal.id}.macro.yaml": head + _dump({"kind": "macros", "macros": [proposal.macro]})}


def write_proposal(proposal, out, kb) -> list[Path]:
    """Write ``proposal`` into ``out/task_models/`` and return the files written.

    Raises
    ------
    InputError
        A file of that name exists already (nothing is written).
    ApoInternalError
        The proposal does not validate with ``kb``'s files (a defect of apo_kb).
    """
    folder = Path(out) / "task_models"
    texts = proposal_texts(proposal)
    for name in texts:
        if (folder / name).exists() or (folder / name).is_symlink():
            raise InputError(f"{folder / name}: expected a new file; found one already (nothing written; "
                             f"give another --id or --out)")
    with tempfile.TemporaryDirectory() as tmp:
        for name, text in texts.items():
            (Path(tmp) / name).write_text(text, encoding="utf-8")
        problems = validate(list(kb.sources) + [tmp], builtin=False)
    if problems:
        raise ApoInternalError(f"the proposed model {proposal.id} does not validate: {problems[0].message}")
    write_output_set(folder, texts)
    return [folder / name for name in texts]

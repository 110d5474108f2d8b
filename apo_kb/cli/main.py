"""``apo-kb``: query the knowledge base, classify contacts, recognise steps,
and run any of them over a batch.

Exit status: 0 done, 2 bad input (arguments, knowledge, scenes, numbers), 3 an
internal error (a bug: please report it with the command line), 4 a valid
observation that is not recognised. No traceback is shown unless ``--debug`` is
given.
"""

from __future__ import annotations

import sys

from .batch_command import cmd_batch
from .dispatch import run_command

__all__ = ["main"]


def main(argv=None) -> int:
    """Run the command line; returns the exit status."""
    return run_command(sys.argv[1:] if argv is None else argv, {"batch": cmd_batch})

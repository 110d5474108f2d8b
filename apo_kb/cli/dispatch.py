"""Running one ``apo-kb`` command: its arguments parsed, its handler called,
its errors mapped to one line and an exit status.

Exit status: 0 done, 2 bad input (arguments, knowledge, scenes, numbers), 3 an
internal error (a bug: please report it with the command line), 4 a valid
observation that is not recognised. No traceback is shown unless ``--debug`` is
given.
"""

from __future__ import annotations

import argparse
import json
import logging
import os
import sys

from ..errors import ApoError, ApoInternalError, RecognitionError, ValidationFailed
from ..files.outputs import check_output
from .completion import completion_script
from .import_command import cmd_import
from .locate_command import cmd_locate
from .knowledge_commands import cmd_classify, cmd_init, cmd_models, cmd_propose, cmd_transitions, cmd_validate
from .picture_commands import cmd_plot, cmd_report
from .output import EscapingStream, one_line, terminal_write
from .parser import (EXIT_BAD_INPUT, EXIT_INTERNAL, EXIT_NOT_RECOGNISED, EXIT_OK, OUTPUTS, UsageError, build_parser,
                     move_global_options, protect_vectors, split_batch_options)
from .observe_commands import cmd_observe, cmd_record
from .simulate_command import cmd_simulate
from .step_commands import cmd_contacts, cmd_demo, cmd_recognize, cmd_run, cmd_scene

__all__ = ["run_command", "HANDLERS", "fail", "say"]

#: The function of each command.
HANDLERS = {
    "transitions": cmd_transitions, "models": cmd_models, "classify": cmd_classify,
    "validate": cmd_validate, "init": cmd_init, "propose": cmd_propose, "import": cmd_import, "contacts": cmd_contacts, "scene": cmd_scene,
    "recognize": cmd_recognize, "run": cmd_run, "simulate": cmd_simulate, "record": cmd_record,
    "observe": cmd_observe, "locate": cmd_locate, "demo": cmd_demo, "plot": cmd_plot, "report": cmd_report,
    "completion": lambda args: _completion(args),
}


def _completion(args) -> int:
    """The completion script, with the task model ids and relation names of the
    knowledge (the shipped one, plus --kb and APO_KB_PATH)."""
    # imported here: a command that is not this one must not pay for them
    from ..geometry.relations import RELATIONS
    from .output import _kb

    kb = _kb(args)
    relations = sorted(set(RELATIONS) | {r.split("-", 1)[1] for r in RELATIONS if r.startswith("3d-")})
    sys.stdout.write(completion_script(args.shell, models=sorted(kb.models), relations=relations))
    return EXIT_OK


def run_command(argv, handlers=None) -> int:
    """Run the command line ``argv`` (without the program's name); returns the
    exit status. ``handlers`` adds commands to :data:`HANDLERS` (the batch,
    which runs the others)."""
    handlers = dict(HANDLERS, **(handlers or {}))
    argv, item_options = split_batch_options(argv)
    parser = build_parser()
    argv = move_global_options(argv)
    wants_json = argparse.Namespace(json="--json" in argv)
    try:
        args = parser.parse_args(protect_vectors(argv))
    except SystemExit as exc:  # argparse: --help or --version
        return int(exc.code or 0)
    except UsageError as exc:
        return fail(wants_json, exc, EXIT_BAD_INPUT)
    args.item_options = item_options
    if not getattr(args, "command", None):
        return fail(wants_json, UsageError(f"expected a command, one of {', '.join(handlers)}; found none "
                                           "(see 'apo-kb --help')"), EXIT_BAD_INPUT)
    streams = sys.stdout, sys.stderr
    sys.stdout, sys.stderr = EscapingStream(sys.stdout), EscapingStream(sys.stderr)
    try:
        return _run(args, handlers)
    finally:
        sys.stdout, sys.stderr = streams


def _run(args, handlers) -> int:
    level = logging.WARNING - 10 * min(args.verbose, 2)
    logging.basicConfig(level=level, format="%(name)s: %(message)s", stream=sys.stderr)
    # Python warnings (numpy's overflow, a library's deprecation) are for -v,
    # not a second message beside the one an error gets.
    logging.captureWarnings(True)
    logging.getLogger("py.warnings").setLevel(logging.INFO if args.verbose else logging.ERROR)
    try:
        _check_outputs(args)
        return handlers[args.command](args)
    except ValidationFailed as exc:
        more = len(exc.problems) - 1
        first = exc.problems[0]
        return fail(args, first, EXIT_BAD_INPUT, f"{one_line(first)}" + (
            f" (and {more} more problem(s); run 'apo-kb validate' for the full list)" if more else ""))
    except RecognitionError as exc:
        return fail(args, exc, EXIT_NOT_RECOGNISED)
    except ApoInternalError as exc:
        if args.debug:
            raise
        return fail(args, exc, EXIT_INTERNAL, f"internal error: {exc} (run again with --debug and report it)")
    except ApoError as exc:
        return fail(args, exc, EXIT_BAD_INPUT)
    except BrokenPipeError:  # `apo-kb ... | head`
        return EXIT_OK
    except KeyboardInterrupt:
        return 130
    except Exception as exc:  # a bug: one line, unless --debug
        if args.debug:
            raise
        say(f"internal error: {type(exc).__name__}: {exc} (run again with --debug and report it)")
        return EXIT_INTERNAL


def _check_outputs(args) -> None:
    """Every output the command will write can be written: refused before the work."""
    for (command, option), (kind, suffixes) in OUTPUTS.items():
        value = getattr(args, option, None) if command == args.command else None
        if value and value != "-":
            check_output(value, kind, suffixes, option=f"--{option}" if option != "folder" else "")


def fail(args, exc, status: int, message: str | None = None) -> int:
    """Report an error: one line on stderr and, under --json, an error object on
    stdout (``{"error": {"kind", "message", "file", "line", "column", "exit_status"}}``)."""
    text = str(exc) if message is None else message
    say(text)
    if getattr(args, "json", False):
        print(json.dumps({"error": {"kind": type(exc).__name__, "message": one_line(getattr(exc, "message", text)),
                                    "file": getattr(exc, "file", None), "line": getattr(exc, "line", None),
                                    "column": getattr(exc, "column", None), "exit_status": status}}, indent=2))
    return status


def say(message: str) -> None:
    """The one line of an error on stderr; ``apo-kb:`` in red on a terminal, unless NO_COLOR is set."""
    prefix = "apo-kb:"
    if sys.stderr.isatty() and not os.environ.get("NO_COLOR"):
        prefix = f"\033[31m{prefix}\033[0m"
    terminal_write(prefix)
    print(f" {one_line(message)}", file=sys.stderr)

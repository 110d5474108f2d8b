"""Running ``apo-kb`` on hostile input the way an attacker's file would meet it:
its own process, a memory limit, a timeout, no terminal."""

from __future__ import annotations

import resource
import subprocess
import sys
from dataclasses import dataclass

MEMORY_LIMIT = 3 << 30   # bytes of address space per case
TIME_LIMIT = 300         # seconds per case: a limit for a hang, not a speed test (cases take under 5 s)


@dataclass
class Outcome:
    returncode: int | None
    stdout: str
    stderr: str
    timed_out: bool = False

    @property
    def clean(self) -> bool:
        """Exit 0, 2 or 4; at most one line on stderr; no traceback."""
        lines = [ln for ln in self.stderr.splitlines() if ln.strip()]
        return (not self.timed_out and self.returncode in (0, 2, 4) and len(lines) <= 1
                and "Traceback" not in self.stderr)


def _limit():
    resource.setrlimit(resource.RLIMIT_AS, (MEMORY_LIMIT, MEMORY_LIMIT))


def run_cli(*args, cwd=None, env=None) -> Outcome:
    try:
        p = subprocess.run([sys.executable, "-m", "apo_kb.cli", *map(str, args)], capture_output=True,
                           text=True, timeout=TIME_LIMIT, preexec_fn=_limit, stdin=subprocess.DEVNULL,
                           cwd=cwd, env=env)
    except subprocess.TimeoutExpired as exc:
        return Outcome(None, exc.stdout or "", exc.stderr or "", timed_out=True)
    return Outcome(p.returncode, p.stdout, p.stderr)

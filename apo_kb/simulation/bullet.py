"""The one door to pybullet: a quiet lazy import and a headless session.

pybullet's C module prints its build time on standard error when it is first
imported; a command's stderr carries one line per error and nothing else, so
the import runs with file descriptors 1 and 2 pointed at /dev/null. The import is lazy so that
``import apo_kb`` and knowledge queries never pay for it.

Imports inside functions: scipy, manifold3d, pybullet and the simulation are heavy,
and a knowledge query must not pay for them.
"""

from __future__ import annotations

import contextlib
import logging
import os
import sys

from ..errors import InputError

__all__ = ["pybullet_module", "session"]

#: Contacts are made within this gap, m. pybullet's default of 2 cm let the
#: solver push back across a 0.3 mm gap at the speed of a moving hand (a head
#: hung on its studs' rims, a tenth of a millimetre clear of them). The castle's
#: block pushed against the castle is sensitive to it (0.2 mm off at 1 and 1.5 mm,
#: 1.5 to 20 mm off at 0.8, 2, 3 and 5 mm): an honest sign of how fragile
#: the end of a guarded push is here.
CONTACT_THRESHOLD_M = 0.0015

log = logging.getLogger("apo_kb.simulation")

_MODULE = None


def pybullet_module():
    """``(pybullet, pybullet_data)``, imported once, without their banner."""
    global _MODULE
    if _MODULE is None:
        sys.stdout.flush()
        sys.stderr.flush()
        saved = [os.dup(1), os.dup(2)]
        try:
            with open(os.devnull, "wb") as null:
                os.dup2(null.fileno(), 1)
                os.dup2(null.fileno(), 2)
                import pybullet
                import pybullet_data
        finally:
            for fd, old in zip((1, 2), saved):
                os.dup2(old, fd)
                os.close(old)
        _MODULE = (pybullet, pybullet_data)
    return _MODULE


@contextlib.contextmanager
def session(gui: bool = False, time_step: float = 1.0 / 240.0, solver_iterations: int = 150):
    """A pybullet physics client (DIRECT, or GUI where a display exists),
    gravity on, disconnected on exit.

    Yields
    ------
    client : int
        The client id for every pybullet call.
    """
    p, data = pybullet_module()
    if gui and not os.environ.get("DISPLAY"):
        raise InputError("--gui needs a display (DISPLAY is not set); leave it out to simulate headless")
    client = p.connect(p.GUI if gui else p.DIRECT)
    if client < 0:
        raise InputError("pybullet could not start a physics server")
    try:
        p.setAdditionalSearchPath(data.getDataPath(), physicsClientId=client)
        p.setGravity(0, 0, -9.81, physicsClientId=client)
        p.setPhysicsEngineParameter(fixedTimeStep=time_step, numSolverIterations=solver_iterations,
                                    contactBreakingThreshold=CONTACT_THRESHOLD_M, physicsClientId=client)
        log.debug("pybullet client %d (%s)", client, "GUI" if gui else "DIRECT")
        yield client
    finally:
        p.disconnect(physicsClientId=client)

"""Child processes that die with their parent: the trial children (`eval/deadline.py`) and
the OMPL solves (`planning/sampling.py`) are forked, and a parent killed with SIGKILL must
not leave them running, even while they are stuck in C code."""

from __future__ import annotations

import ctypes
import os
import signal
import sys
import threading
import time
from contextlib import suppress

_PR_SET_PDEATHSIG = 1  # linux/prctl.h


def die_with_parent(parent: int) -> None:
    """In a forked child: be killed when `parent` (a pid) dies. On Linux the kernel does it
    (`prctl(PR_SET_PDEATHSIG, SIGKILL)`), even in C code; elsewhere a thread watches, which
    works while the child runs Python code."""
    if sys.platform.startswith("linux"):
        with suppress(OSError, AttributeError):
            ctypes.CDLL(None, use_errno=True).prctl(_PR_SET_PDEATHSIG, signal.SIGKILL)
    else:

        def watch() -> None:
            while os.getppid() == parent:
                time.sleep(1.0)
            os._exit(1)

        threading.Thread(target=watch, name="parent-watch", daemon=True).start()
    if os.getppid() != parent:  # the parent died before the request above took effect
        os._exit(1)

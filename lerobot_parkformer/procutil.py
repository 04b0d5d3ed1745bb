"""Process helpers shared by the recorder's and the benchmark's worker pools."""

from __future__ import annotations

import os
import threading
import time


def _alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:  # exists, owned by someone else
        return True
    return True


def parent_alive(parent_pid: int) -> bool:
    """Whether ``parent_pid``, the process that started this worker (directly or through a fork server), lives.

    A direct child is re-parented by the kernel the moment its parent exits, so ``getppid() == parent_pid`` is
    exact. Otherwise (a fork server in between, or already orphaned) the pid is probed with signal 0.
    """
    return os.getppid() == parent_pid or _alive(parent_pid)


def exit_with_parent(parent_pid: int, poll_s: float = 0.5) -> threading.Thread:
    """End this worker process as soon as ``parent_pid`` (the process that made the pool) is gone.

    Pool workers outlive a parent killed by SIGTERM or SIGKILL (no Python clean-up runs in the parent then). A
    recorder's orphaned worker would go on writing into its segment's ``.partial`` folder, which the resumed run
    deletes and records again: two writers in one folder. So every worker checks its parent from a daemon thread
    and exits (status 1, no clean-up; its unfinished segment stays ``.partial``) once it is gone. The pid comes
    from the parent (``os.getpid()`` there, passed to the pool's initializer), not from ``os.getppid()`` here:
    a parent that dies before the worker starts is then noticed too. Polling is the portable way; Linux's
    ``PR_SET_PDEATHSIG`` is not in the standard library.

    Returns the watcher thread (a daemon: it never keeps the worker alive).
    """
    if poll_s <= 0:
        raise ValueError(f"poll_s must be > 0, got {poll_s}")

    def _watch() -> None:
        while parent_alive(parent_pid):
            time.sleep(poll_s)
        os._exit(1)

    thread = threading.Thread(target=_watch, name="exit-with-parent", daemon=True)
    thread.start()
    return thread

"""exit_with_parent: a worker whose parent is killed (SIGKILL: no clean-up in the parent) ends on its own."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time

import pytest

from lerobot_parkformer.procutil import exit_with_parent, parent_alive

pytestmark = pytest.mark.skipif(sys.platform != "linux", reason="orphan re-parenting checked on Linux")

# The child is told its parent's pid on the command line, as a pool's initializer is.
CHILD = (
    "import sys, time\n"
    "from lerobot_parkformer.procutil import exit_with_parent\n"
    "if sys.argv[2] == 'watch':\n"
    "    exit_with_parent(int(sys.argv[1]), poll_s=0.1)\n"
    "print('ready', flush=True)\n"
    "time.sleep(60)\n"
)
PARENT = (
    "import os, subprocess, sys, time\n"
    "child = subprocess.Popen([sys.executable, '-c', sys.argv[1], str(os.getpid()), sys.argv[2]])\n"
    "print(child.pid, flush=True)\n"
    "time.sleep(60)\n"
)


def _gone(pid: int) -> bool:
    try:
        with open(f"/proc/{pid}/stat") as f:
            return f.read().rsplit(")", 1)[1].split()[0] == "Z"  # a zombie has exited
    except FileNotFoundError:
        return True


def _wait_gone(pid: int, timeout_s: float) -> bool:
    deadline = time.monotonic() + timeout_s
    while not _gone(pid) and time.monotonic() < deadline:
        time.sleep(0.05)
    return _gone(pid)


def _kill_parent(mode: str, wait_ready: bool) -> int:
    parent = subprocess.Popen([sys.executable, "-c", PARENT, CHILD, mode], stdout=subprocess.PIPE, text=True)
    child_pid = int(parent.stdout.readline())
    if wait_ready:  # the child shares the parent's stdout: 'ready' once it has imported and is watching
        assert parent.stdout.readline().strip() == "ready"
    parent.send_signal(signal.SIGKILL)
    parent.wait()
    return child_pid


def test_worker_exits_when_parent_is_killed() -> None:
    child_pid = _kill_parent("watch", wait_ready=True)
    assert _wait_gone(child_pid, 10), "the worker outlived its killed parent"


def test_worker_exits_when_parent_died_before_it_started_watching() -> None:
    child_pid = _kill_parent("watch", wait_ready=False)  # killed while the child still imports
    assert _wait_gone(child_pid, 30), "a worker whose parent died early kept running"


def test_without_the_watcher_the_orphan_lives_on() -> None:
    # The control: the failure exit_with_parent exists for is real (otherwise the tests above prove nothing).
    child_pid = _kill_parent("none", wait_ready=True)
    try:
        assert not _wait_gone(child_pid, 1.5)
    finally:
        os.kill(child_pid, signal.SIGKILL)


def test_parent_alive() -> None:
    assert parent_alive(os.getppid())
    done = subprocess.run(
        [sys.executable, "-c", "import os; print(os.getpid())"], capture_output=True, text=True
    )
    assert not parent_alive(int(done.stdout))  # exited and reaped


def test_poll_must_be_positive() -> None:
    with pytest.raises(ValueError, match="poll_s"):
        exit_with_parent(os.getpid(), poll_s=0)

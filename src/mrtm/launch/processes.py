"""A child process in its own process group, with its output in a log file."""
from __future__ import annotations

import os
import random
import signal
import socket
import subprocess
import time
from pathlib import Path


def free_port() -> int:
    """A TCP port on 127.0.0.1 that nothing listens on right now, below the kernel's
    ephemeral range: a port the kernel hands out for ``bind(0)`` or an outgoing connection
    (a roslaunch's own server, a client's source port) is never one picked here."""
    low = _ephemeral_low()
    for _ in range(100):
        port = random.randrange(10000, low)
        with socket.socket() as s:
            try:
                s.bind(("127.0.0.1", port))
            except OSError:
                continue
            return port
    raise RuntimeError(f"no free port in 10000-{low - 1}")


def _ephemeral_low() -> int:
    try:
        low = int(Path("/proc/sys/net/ipv4/ip_local_port_range").read_text().split()[0])
    except (OSError, ValueError, IndexError):
        low = 32768
    return max(low, 10001)


class ManagedProcess:
    """Start a command in a new session; stop it and every child it made.

    Output (stdout and stderr) goes to ``log_path`` so a failing test can show it.
    """

    def __init__(self, argv, log_path: Path, env=None, cwd=None, stdin=None):
        self.argv = [str(a) for a in argv]
        self.log_path = Path(log_path)
        self.env = env
        self.cwd = cwd
        self.stdin = stdin
        self.proc: subprocess.Popen | None = None

    def start(self) -> "ManagedProcess":
        self.log_path.parent.mkdir(parents=True, exist_ok=True)
        self._log = open(self.log_path, "ab")
        self.proc = subprocess.Popen(self.argv, stdout=self._log, stderr=subprocess.STDOUT,
                                     stdin=self.stdin if self.stdin is not None else subprocess.DEVNULL,
                                     env=self.env, cwd=self.cwd, start_new_session=True)
        return self

    @property
    def pid(self) -> int:
        return self.proc.pid

    def alive(self) -> bool:
        return self.proc is not None and self.proc.poll() is None

    def output(self) -> str:
        try:
            return self.log_path.read_text(errors="replace")
        except FileNotFoundError:
            return ""

    def wait_for_output(self, text: str, timeout: float = 10.0) -> None:
        """Wait until ``text`` appears in the output; raise with the log if it does not."""
        end = time.monotonic() + timeout
        while time.monotonic() < end:
            if text in self.output():
                return
            if not self.alive():
                raise RuntimeError(f"{self.argv[0]} exited ({self.proc.returncode}) before "
                                   f"printing {text!r}:\n{self.output()[-3000:]}")
            time.sleep(0.05)
        raise TimeoutError(f"{self.argv[0]} did not print {text!r} within {timeout} s:\n"
                           f"{self.output()[-3000:]}")

    def stop(self, sig=signal.SIGINT, grace: float = 10.0) -> int | None:
        """Signal the whole process group, wait, then SIGKILL what is left."""
        if self.proc is None:
            return None
        if self.proc.poll() is None:
            _signal_group(self.proc.pid, sig)
            try:
                self.proc.wait(grace)
            except subprocess.TimeoutExpired:
                _signal_group(self.proc.pid, signal.SIGKILL)
                self.proc.wait(5)
        # children that outlived the leader (roscore's rosmaster and rosout) go too
        _signal_group(self.proc.pid, signal.SIGKILL)
        self._log.close()
        return self.proc.returncode

    def signal(self, sig) -> None:
        """Signal the whole process group (nothing when it has not started or has ended)."""
        if self.proc is not None and self.proc.poll() is None:
            _signal_group(self.proc.pid, sig)

    def kill(self) -> None:
        """Die at once, as a robot losing power: SIGKILL to the whole group."""
        self.stop(sig=signal.SIGKILL, grace=5)

    def __enter__(self):
        return self.start()

    def __exit__(self, *exc):
        self.stop()


def _signal_group(pgid: int, sig) -> None:
    try:
        os.killpg(pgid, sig)
    except ProcessLookupError:
        pass


def stop_all(procs, sig=signal.SIGINT, grace: float = 5.0) -> None:
    """Stop several processes at once: signal every group, give them ``grace`` seconds
    together, then stop each (SIGKILL for what is left). A process slow to close (a Zenoh
    session waiting on peers already gone) then costs its grace once, not once each."""
    procs = list(procs)
    for p in procs:
        p.signal(sig)
    end = time.monotonic() + grace
    for p in procs:
        if p.proc is not None and p.proc.poll() is None:
            try:
                p.proc.wait(max(0.0, end - time.monotonic()))
            except subprocess.TimeoutExpired:
                pass
    for p in procs:
        p.stop(signal.SIGKILL, grace=5)

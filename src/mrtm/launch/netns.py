"""Several hosts on one machine: network namespaces joined by a bridge, with faults.

Run inside ``launch_scripts/isolated`` (root in a private network namespace). Each
``Host`` is a network namespace held open by a ``sleep`` process started with
``unshare --net``; its veth ``eth0`` (10.99.0.N/24, multicast on, 224.0.0.0/4 routed
through it) is plugged into a bridge in the test's own namespace, so a multicast packet
with ttl=1 floods to every host. Snooping is off on the bridge, so every group floods.

Why not ``ip netns add``: it needs ``/run/netns``, which only a private mount namespace
(``unshare -m`` plus a tmpfs) keeps from leaking onto the machine, and the pytest process
cannot change its own mount namespace. A namespace held by a process needs no mount and
no name: it is gone once its last process exits, and so are its veth, addresses, routes
and iptables rules. Commands enter it with ``nsenter --net=/proc/PID/ns/net``; Python code
enters it on a thread of its own (``Host.call``: ``setns`` is per thread), so sockets,
xmlrpc proxies and child processes made there belong to the host.

Faults: ``cut``/``heal`` unplug and replug the host's veth from the bridge (the host's
link stays up, its packets just go nowhere); ``drop`` adds iptables rules in the host that
drop a random fraction of the UDP packets arriving from other hosts. Loss is applied where
packets are received: an OUTPUT DROP rule would make ``sendto`` fail with EPERM, which is
a send error, not a lost packet.
"""
from __future__ import annotations

import ctypes
import os
import signal
import subprocess
import threading
import time
from pathlib import Path

from mrtm.core.errors import MrtmError
from mrtm.launch.processes import ManagedProcess, stop_all
from mrtm.launch.ros import Roscore, start_node

__all__ = ["Network", "Host", "HostRoscore", "NetnsError", "enter_netns",
           "kill_netns", "netns_inode", "leave_for_private_netns"]

CLONE_NEWNET = 0x40000000
SUBNET = "10.99.0"
_libc = ctypes.CDLL(None, use_errno=True)
_networks = iter(range(1, 1 << 30))


class NetnsError(MrtmError, RuntimeError):
    """A namespace, link or rule could not be made (the message has the command's output)."""


def _ip(*args, check=True) -> subprocess.CompletedProcess:
    return _run(["ip", *args], check)


def _run(argv, check=True) -> subprocess.CompletedProcess:
    run = subprocess.run([str(a) for a in argv], capture_output=True, text=True, timeout=30)
    if check and run.returncode != 0:
        raise NetnsError(f"{' '.join(map(str, argv))}: {run.stderr.strip() or run.returncode}")
    return run


def enter_netns(path, name: str) -> None:
    """Move the calling thread into the network namespace at ``path`` (``setns`` is per
    thread: sockets and processes it makes from now on belong there)."""
    fd = os.open(path, os.O_RDONLY)
    try:
        if _libc.setns(fd, CLONE_NEWNET) != 0:
            raise NetnsError(f"setns into {name}: {os.strerror(ctypes.get_errno())}")
    finally:
        os.close(fd)


def leave_for_private_netns() -> None:
    """Move the calling thread into a new network namespace of its own, its loopback up and
    carrying multicast (as ``launch_scripts/isolated`` makes one): each worker of a
    parallel test run gets its own ports, multicast groups and bridges. Call it from the
    main thread before anything opens a socket; threads and processes started from it
    afterwards are in the new namespace."""
    if _libc.unshare(CLONE_NEWNET) != 0:
        raise NetnsError(f"unshare(CLONE_NEWNET): {os.strerror(ctypes.get_errno())}")
    _ip("link", "set", "lo", "up", "multicast", "on")
    _ip("route", "add", "224.0.0.0/4", "dev", "lo")


def kill_netns(inode: int, spare: int | None = None) -> None:
    """SIGKILL every process in the network namespace ``inode`` but ``spare``."""
    for entry in os.listdir("/proc"):
        if entry.isdigit() and int(entry) != spare and netns_inode(int(entry)) == inode:
            try:
                os.kill(int(entry), signal.SIGKILL)
            except ProcessLookupError:
                pass


def netns_inode(pid: int) -> int | None:
    """The inode of ``pid``'s network namespace; None once it is gone."""
    try:
        return os.stat(f"/proc/{pid}/ns/net").st_ino
    except (FileNotFoundError, ProcessLookupError, PermissionError):
        return None


class Host:
    """One host: a network namespace with ``eth0`` at ``ip`` on the network's bridge."""

    def __init__(self, network: "Network", name: str, index: int):
        self.network = network
        self.name = name
        self.ip = f"{SUBNET}.{index}"
        self.port = f"v{network.id % 1000}h{index}"        # the bridge-side veth
        self.processes: list[ManagedProcess] = []
        self._holder = subprocess.Popen(["unshare", "--net", "--", "sleep", "infinity"],
                                        start_new_session=True)
        self.pid = self._holder.pid
        end = time.monotonic() + 5
        while netns_inode(self.pid) == network.inode:   # unshare has not exec'd yet
            if time.monotonic() > end or self._holder.poll() is not None:
                raise NetnsError(f"unshare --net for host {name} did not start")
            time.sleep(0.01)
        self.inode = netns_inode(self.pid)
        self.netns = f"/proc/{self.pid}/ns/net"

    def _plug(self) -> None:
        net = self.network
        _ip("link", "add", self.port, "type", "veth", "peer", "name", "eth0",
            "netns", self.pid)
        _ip("link", "set", self.port, "master", net.bridge, "multicast", "on", "up")
        for argv in (["ip", "link", "set", "lo", "up", "multicast", "on"],
                     ["ip", "link", "set", "eth0", "up", "multicast", "on"],
                     ["ip", "addr", "add", f"{self.ip}/24", "dev", "eth0"],
                     ["ip", "route", "add", "224.0.0.0/4", "dev", "eth0"]):
            self.run(argv, check=True)

    # -- running things in the host ---------------------------------------------------

    def argv(self, argv) -> list[str]:
        """``argv`` wrapped so that it runs in this host's network namespace."""
        return ["nsenter", f"--net={self.netns}", "--", *[str(a) for a in argv]]

    def run(self, argv, env=None, timeout: float = 30, check: bool = False,
            ) -> subprocess.CompletedProcess:
        """Run ``argv`` in the host and wait (output captured, text)."""
        run = subprocess.run(self.argv(argv), env=env, capture_output=True, text=True,
                             timeout=timeout)
        if check and run.returncode != 0:
            raise NetnsError(f"{self.name}: {' '.join(map(str, argv))}: "
                             f"{run.stderr.strip() or run.returncode}")
        return run

    def popen(self, argv, log_path: Path, env=None, cwd=None) -> ManagedProcess:
        """Start ``argv`` in the host as a ManagedProcess; the network stops it at close."""
        proc = ManagedProcess(self.argv(argv), log_path, env=env, cwd=cwd).start()
        self.processes.append(proc)
        return proc

    def call(self, fn, *args, **kwargs):
        """``fn(*args, **kwargs)`` on a new thread inside this host's network namespace.

        Sockets (LCM, xmlrpc) and child processes it makes stay in the host. LCM opens
        its receive socket at the first ``subscribe``: subscribe inside ``fn`` too."""
        box: dict = {}

        def body():
            enter_netns(self.netns, self.name)
            try:
                box["value"] = fn(*args, **kwargs)
            except BaseException as exc:  # handed back to the caller's thread
                box["error"] = exc

        t = threading.Thread(target=body, name=f"netns-{self.name}")
        t.start()
        t.join()
        if "error" in box:
            raise box["error"]
        return box.get("value")

    def roscore(self, workdir: Path) -> "HostRoscore":
        core = HostRoscore(self, workdir)
        self.call(core.start)
        self.processes.append(core.process)
        return core

    def start_node(self, core: "HostRoscore", node: str, *args, **kw) -> ManagedProcess:
        """``rosrun mrtm NODE`` in this host against ``core`` (see testing.start_node)."""
        proc = self.call(start_node, core, node, *args, **kw)
        self.processes.append(proc)
        return proc

    # -- faults ------------------------------------------------------------------------

    def cut(self) -> None:
        """Unplug the host from the bridge: nothing in or out, its own link stays up."""
        _ip("link", "set", self.port, "nomaster")

    def heal(self) -> None:
        _ip("link", "set", self.port, "master", self.network.bridge)
        self.network._apply_multicast(self)

    def drop(self, percent: float, proto: str = "udp") -> None:
        """Drop ``percent`` % of the ``proto`` (udp, tcp) packets arriving from other hosts
        (iptables statistic, random mode); ``drop(0)`` removes the rule."""
        self._drop_rules(delete=True)
        if percent > 0:
            self._drop_spec = ["-i", "eth0", "!", "-s", self.ip, "-p", proto, "-m",
                               "statistic", "--mode", "random", "--probability",
                               f"{percent / 100:.4f}", "-j", "DROP"]
            self.run(["iptables", "-A", "INPUT", *self._drop_spec], check=True)

    def _drop_rules(self, delete: bool) -> None:
        spec = getattr(self, "_drop_spec", None)
        if spec and delete:
            self.run(["iptables", "-D", "INPUT", *spec], check=True)
            self._drop_spec = None

    def dropped(self) -> int:
        """Packets the drop rule has dropped so far."""
        out = self.run(["iptables", "-L", "INPUT", "-v", "-n", "-x"], check=True).stdout
        return sum(int(line.split()[0]) for line in out.splitlines()
                   if "statistic mode random" in line)

    # -- teardown ----------------------------------------------------------------------

    def close(self) -> None:
        """Stop its processes, then everything else left in its namespace, then it."""
        stop_all(reversed(self.processes), grace=5)
        self.processes.clear()
        kill_netns(self.inode, spare=self.pid)
        if self._holder.poll() is None:
            self._holder.kill()
        self._holder.wait(5)


class HostRoscore(Roscore):
    """A roscore in ``host``, on the host's own address."""

    def __init__(self, host: Host, workdir: Path):
        super().__init__(workdir)
        self.host = host
        self.uri = f"http://{host.ip}:{self.port}"
        self.env.update(ROS_MASTER_URI=self.uri, ROS_IP=host.ip)
        self.process = ManagedProcess(host.argv(["roscore", "-p", self.port]),
                                      self.workdir / "roscore.log", env=self.env)

    def services(self) -> list[str]:
        return self.host.call(super().services)


class Network:
    """Hosts on one bridge in the calling (test) namespace; ``close`` removes it all."""

    def __init__(self):
        self.id = next(_networks) + os.getpid() * 7
        self.bridge = f"mrtmbr{self.id % 1000}"
        self.inode = netns_inode(os.getpid())
        self.hosts: dict[str, Host] = {}
        self.multicast = True
        _ip("link", "add", self.bridge, "type", "bridge", "mcast_snooping", "0")
        try:
            _ip("link", "set", self.bridge, "multicast", "on", "up")
        except NetnsError:
            self.close()
            raise

    def add_host(self, name: str) -> Host:
        host = Host(self, name, len(self.hosts) + 1)
        self.hosts[name] = host
        host._plug()
        self._apply_multicast(host)
        return host

    def block_multicast(self) -> None:
        """The network stops carrying multicast between hosts (as Wi-Fi that drops or
        isolates it); each host's own multicast, on its loopback, still works."""
        self.multicast = False
        for host in self.hosts.values():
            self._apply_multicast(host)

    def _apply_multicast(self, host: Host) -> None:
        _run(["bridge", "link", "set", "dev", host.port, "mcast_flood",
              "on" if self.multicast else "off"])

    def __getitem__(self, name: str) -> Host:
        return self.hosts[name]

    def close(self) -> None:
        stop_all([p for host in self.hosts.values() for p in reversed(host.processes)],
                 grace=5)
        errors = []
        for host in reversed(list(self.hosts.values())):
            try:
                host.close()
            except (OSError, subprocess.SubprocessError) as exc:
                errors.append(f"{host.name}: {exc}")
        for host in self.hosts.values():   # a veth goes with its namespace; make sure
            _ip("link", "del", host.port, check=False)
        _ip("link", "del", self.bridge, check=False)
        if errors:
            raise NetnsError("; ".join(errors))

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()

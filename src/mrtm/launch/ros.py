"""A real roscore on a free port, ROS nodes started with rosrun, CoBots with roslaunch."""
from __future__ import annotations

import os
import signal
import time
import xmlrpc.client
from pathlib import Path

import yaml

from mrtm.paths import config_path
from mrtm.launch.processes import ManagedProcess, free_port


class Roscore:
    """A roscore with its own port, ROS_HOME and log folder; ``env`` points clients at it."""

    #: Ports tried: a free port may be taken by another process before roscore binds it.
    TRIES = 3

    def __init__(self, workdir: Path):
        self.workdir = Path(workdir)
        self._on(free_port())

    def _on(self, port: int) -> None:
        self.port = port
        self.uri = f"http://127.0.0.1:{self.port}"
        home = self.workdir / "ros_home"
        self.env = dict(os.environ, ROS_MASTER_URI=self.uri, ROS_HOME=str(home),
                        ROS_LOG_DIR=str(home / "log"), ROS_IP="127.0.0.1")
        self.env.pop("ROS_HOSTNAME", None)
        self.process = ManagedProcess(["roscore", "-p", self.port],
                                      self.workdir / "roscore.log", env=self.env)

    def start(self, timeout: float = 30.0) -> "Roscore":
        for attempt in range(self.TRIES):
            self.process.start()
            end = time.monotonic() + timeout
            while time.monotonic() < end:
                if self.online() and self._has_node("/rosout"):
                    return self
                if not self.process.alive():
                    break
                time.sleep(0.1)
            out = self.process.output()
            self.process.stop()
            if attempt + 1 == self.TRIES:
                raise RuntimeError(f"roscore on port {self.port} did not come up:\n"
                                   f"{out[-3000:]}")
            # Another server took the port first (it may have closed again since): a new one.
            self._on(free_port())

    def _answer(self) -> bool | None:
        """Who answers on the port: True a master, False another XML-RPC server (a node's
        or a roslaunch's), None nobody."""
        try:
            code, _, _ = self._master().getPid("/mrtm_test")
            return code == 1
        except xmlrpc.client.Fault:
            return False
        except OSError:
            return None

    def online(self) -> bool:
        """Whether a master answers on the port."""
        return self._answer() is True

    def _master(self):
        return xmlrpc.client.ServerProxy(self.uri)

    def _has_node(self, name: str) -> bool:
        code, _, state = self._master().getSystemState("/mrtm_test")
        return code == 1 and any(name in nodes for _, nodes in state[0])

    def services(self) -> list[str]:
        code, _, state = self._master().getSystemState("/mrtm_test")
        return sorted(name for name, _ in state[2])

    def stop(self) -> None:
        self.process.stop()

    def __enter__(self):
        return self.start()

    def __exit__(self, *exc):
        self.stop()


def wait_for_service(master_uri: str, service: str, timeout: float = 15.0,
                     process: ManagedProcess | None = None) -> str:
    """Wait until ``service`` is registered with the master; return its URI."""
    master = xmlrpc.client.ServerProxy(master_uri)
    end = time.monotonic() + timeout
    while time.monotonic() < end:
        try:
            code, _, uri = master.lookupService("/mrtm_test", service)
        except OSError:             # no master yet (roslaunch is starting one)
            code = uri = None
        if code == 1:
            return uri
        if process is not None and not process.alive():
            raise RuntimeError(f"node exited before offering {service}:\n"
                               f"{process.output()[-3000:]}")
        time.sleep(0.05)
    detail = f":\n{process.output()[-3000:]}" if process is not None else ""
    raise TimeoutError(f"service {service} did not appear within {timeout} s{detail}")


def start_node(roscore: Roscore, node: str, *args, namespace: str = "/",
               services=(), timeout: float = 20.0, log_dir: Path | None = None,
               env: dict | None = None) -> ManagedProcess:
    """``rosrun mrtm NODE ARGS`` against ``roscore``; wait for its services (names
    relative to ``namespace``)."""
    node_env = dict(roscore.env, ROS_NAMESPACE=namespace, PYTHONUNBUFFERED="1")
    node_env.update(env or {})
    log_dir = Path(log_dir or roscore.workdir)
    name = f"{namespace.strip('/').replace('/', '_') or 'root'}_{node}"
    proc = ManagedProcess(["rosrun", "mrtm", node, *args], log_dir / f"{name}.log",
                          env=node_env).start()
    try:
        for service in services:
            full = service if service.startswith("/") else \
                "/" + "/".join(p for p in (namespace.strip("/"), service) if p)
            wait_for_service(roscore.uri, full, timeout, proc)
    except Exception:
        proc.stop()
        raise
    return proc


class LaunchedProcess(ManagedProcess):
    """A roslaunch: its nodes run in sessions of their own, so stopping or killing it also
    SIGKILLs whatever of them outlives it (a node slow to exit, or a robot losing power)."""

    def stop(self, sig=signal.SIGINT, grace: float = 10.0) -> int | None:
        nodes = _descendants(self.proc.pid) if self.proc is not None else []
        if sig == signal.SIGKILL:           # power off: the nodes first, then roslaunch
            _kill(nodes)
        code = super().stop(sig, grace)
        _kill(nodes)
        return code

    def node(self, name: str) -> int:
        """The pid of the node this launch started as ``name`` (its ``__name:=``)."""
        for pid, _ in _descendants(self.proc.pid) if self.proc is not None else []:
            try:
                args = Path(f"/proc/{pid}/cmdline").read_bytes().split(b"\0")
            except OSError:
                continue
            if f"__name:={name}".encode() in args:
                return pid
        raise LookupError(f"no node {name!r} under launch {self.proc and self.proc.pid}")


def _descendants(pid: int) -> list[tuple[int, str]]:
    """(pid, start time) of every process below ``pid``."""
    children: dict[int, list[int]] = {}
    starts = {}
    for entry in Path("/proc").iterdir():
        if not entry.name.isdigit():
            continue
        try:
            stat = (entry / "stat").read_text()
        except OSError:
            continue
        fields = stat[stat.rindex(")") + 2:].split()
        children.setdefault(int(fields[1]), []).append(int(entry.name))
        starts[int(entry.name)] = fields[19]
    out, todo = [], [pid]
    while todo:
        for child in children.get(todo.pop(), []):
            out.append((child, starts[child]))
            todo.append(child)
    return out


def _kill(processes: list[tuple[int, str]]) -> None:
    for pid, start in processes:
        try:
            stat = Path(f"/proc/{pid}/stat").read_text()
            if stat[stat.rindex(")") + 2:].split()[19] == start:   # not a reused pid
                os.kill(pid, signal.SIGKILL)
        except (OSError, ValueError):
            pass


def start_cobot(roscore: Roscore, robot: str, config, *, services=("mrtm/Escort/escort",),
                params: dict | None = None, timeout: float = 30.0, log_dir: Path | None = None,
                env: dict | None = None, **args) -> ManagedProcess:
    """``roslaunch mrtm cobot.launch robot:=ROBOT config:=CONFIG ARGS`` against ``roscore``
    (``guide`` and ``speech`` default to false here); ``params`` overrides the nodes'
    private parameters of config/cobot_params.yaml ({node: {name: value}}). Waits for
    ``services`` (relative to the robot's namespace)."""
    log_dir = Path(log_dir or roscore.workdir)
    log_dir.mkdir(parents=True, exist_ok=True)
    args = {"guide": False, "speech": False, **args}
    if params:
        merged = yaml.safe_load(config_path("cobot_params.yaml").read_text())
        for node, values in params.items():
            merged.setdefault(node, {}).update(values)
        path = log_dir / f"{robot}-params.yaml"
        path.write_text(yaml.safe_dump(merged))
        args["params"] = path
    argv = ["roslaunch", "--skip-log-check", "mrtm", "cobot.launch", f"robot:={robot}",
            f"config:={config}",
            *(f"{k}:={str(v).lower() if isinstance(v, bool) else v}" for k, v in args.items())]
    proc = LaunchedProcess(argv, log_dir / f"{robot}-launch.log",
                          env=dict(roscore.env, PYTHONUNBUFFERED="1", **(env or {}))).start()
    try:
        for service in services:
            wait_for_service(roscore.uri, f"/{robot}/{service}", timeout, proc)
    except Exception:
        proc.stop()
        raise
    return proc

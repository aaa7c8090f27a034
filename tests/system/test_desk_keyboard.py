"""A person at Tank's keyboard, as the README tells them: ``launch_scripts/receptionist`` in
a terminal (tmux, Debian's), started from the person's own shell (here the test's network,
so the session makes its own namespace), answering each question when it is asked; the
page whose URL it prints opens out here; Ctrl-D ends it and stops every robot."""
import os
import re
import subprocess
import time
import urllib.request
from pathlib import Path

from mrtm.launch.netns import kill_netns, netns_inode

ROOT = Path(__file__).resolve().parents[2]


class Terminal:
    """A tmux session of its own (its own server socket) running one command."""

    def __init__(self, folder: Path, command: str):
        self.socket = folder / "tmux.sock"
        self._tmux("new-session", "-d", "-s", "desk", "-x", "160", "-y", "50", command)
        self.pid = int(self._tmux("display-message", "-p", "-t", "desk",
                                  "#{pane_pid}").strip())

    def _tmux(self, *args) -> str:
        run = subprocess.run(["tmux", "-S", str(self.socket), *args], capture_output=True,
                             text=True, timeout=30)
        assert run.returncode == 0, run.stderr
        return run.stdout

    def screen(self) -> str:
        return self._tmux("capture-pane", "-p", "-J", "-S", "-1000", "-t", "desk")

    def wait_for(self, text: str, timeout: float = 30.0, after: int = 0) -> str:
        """The screen once ``text`` shows up past its first ``after`` characters."""
        end = time.monotonic() + timeout
        while time.monotonic() < end:
            screen = self.screen()
            if text in screen[after:]:
                return screen
            time.sleep(0.2)
        raise AssertionError(f"{text!r} not on the screen within {timeout} s:\n{self.screen()}")

    def answer(self, question: str, text: str, timeout: float = 30.0) -> None:
        """Wait until Tank asks ``question`` again after the last answer, then type ``text``."""
        self.wait_for(question, timeout, after=getattr(self, "_mark", 0))
        self._mark = len(self.screen().rstrip())
        self._tmux("send-keys", "-t", "desk", "-l", text)
        self._tmux("send-keys", "-t", "desk", "Enter")

    def keys(self, *keys: str) -> None:
        self._tmux("send-keys", "-t", "desk", *keys)

    def child_pids(self) -> list[int]:
        out = subprocess.run(["ps", "-o", "pid=", "--ppid", str(self.pid)], capture_output=True,
                             text=True).stdout
        return [int(p) for p in out.split()]

    def close(self) -> None:
        subprocess.run(["tmux", "-S", str(self.socket), "kill-server"], capture_output=True,
                       timeout=30)


def test_a_person_plays_a_visit_at_the_keyboard(tmp_path, isolated):
    out = tmp_path / "desk"
    command = (f"cd {ROOT} && env -u MRTM_ISOLATED launch_scripts/receptionist --out {out} "
               "--port 0 --host-port 0; echo SESSION-ENDED-$?; sleep 600")
    term = Terminal(tmp_path, command)
    robots_netns = None
    try:
        screen = term.wait_for("English, español or français?", timeout=180)
        robots_netns = next(n for n in map(netns_inode, term.child_pids())
                            if n != netns_inode(os.getpid()))
        url = re.search(r"open (http://127\.0\.0\.1:\d+/) in your browser", screen).group(1)
        with urllib.request.urlopen(url + "login", timeout=10) as page:   # out here
            assert page.status == 200 and b"secret" in page.read()
        term.answer("English, español or français?", "en")
        term.answer("What is your name?", "Ed")
        term.answer("visit someone, or for a tour?", "visit")
        term.answer("Whom are you visiting?", "Nemo")
        term.wait_for("TANK: I am sorry, I cannot find Nemo in the directory.")
        term.answer("A first name or a surname will do", "manuela")
        term.answer("Shall a robot escort you there?", "yes")
        screen = term.wait_for("and take you to Office-7002.")
        assert "TANK: Manuela Veloso is in Office-7002." in screen
        screen = term.wait_for("walks to the elevator")
        assert re.search(r"\(Ed walks to the elevator; cobot[12] takes them to Office-7002\)",
                         screen)
        # and the desk greets the next visitor
        screen = term.wait_for("English, español or français?",
                               after=screen.index("walks to the elevator"))
        assert not [w for w in ("NotFound", "(12)", "No one called") if w in screen], screen
        term.keys("C-d")
        screen = term.wait_for("SESSION-ENDED-0", timeout=90)
        assert re.search(r"cobot[12]: group -; topic -;", screen)
    finally:
        term.close()
        if robots_netns is not None:
            kill_netns(robots_netns)
    assert "No one called 'Nemo' is in the directory." in (out / "logs/desk.log").read_text()

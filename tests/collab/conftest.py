"""Prints, at the session end, the protocol interleavings the property tests ran."""
from collab_sim import INTERLEAVINGS


def pytest_terminal_summary(terminalreporter):
    if INTERLEAVINGS:
        terminalreporter.section("mrtm.collab interleavings")
        for name, n in sorted(INTERLEAVINGS.items()):
            terminalreporter.write_line(f"{name}: {n}")

"""Counts the protocol interleavings the property tests ran; printed at the session end."""
from collections import Counter

INTERLEAVINGS = Counter()


def pytest_terminal_summary(terminalreporter):
    if INTERLEAVINGS:
        terminalreporter.section("mrtm.collab interleavings")
        for name, n in sorted(INTERLEAVINGS.items()):
            terminalreporter.write_line(f"{name}: {n}")

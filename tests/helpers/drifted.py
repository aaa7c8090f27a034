"""Run an MRTM module as if it were built from a different catalogue for some methods.

Usage: python tests/helpers/drifted.py Interface.method[,..] MODULE [ARGS...]; the named
methods get another wire fingerprint, as a robot with other srv/LCM types would have."""
import runpy
import sys

from mrtm.wire import codec

drifted = set(sys.argv[1].split(","))
real = codec.wire_fingerprints


def wire_fingerprints(interfaces=None):
    fps = real(interfaces)
    return {q: ("0ld" + fp[3:] if q in drifted else fp) for q, fp in fps.items()}


codec.wire_fingerprints = wire_fingerprints
module = sys.argv[2]
sys.argv = sys.argv[2:]
runpy.run_module(module, run_name="__main__", alter_sys=True)

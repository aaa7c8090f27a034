"""Tank's speech: serves Speech.say on the robot's local LCM bus.

``mrtm-lcm-speech --bus URL --target speech [--config ROBOT.yaml] [--wav-dir DIR] [--echo]``

``--config`` is the robot's bridge config: its team key opens the sentences that arrive
sealed (a guide seals what it says, which may name a visitor); without it a sealed sentence
is refused.

``--echo`` prints every sentence spoken on standard output, as a screen beside the speaker
would show it (off by default: a sentence may name a visitor, and what is said is never
logged).
"""
from __future__ import annotations

import argparse
import logging
import signal
import sys
import threading

from mrtm.behaviours.speech import VOICES, Speaker
from mrtm.bridge.config import load_config
from mrtm.bridge.rpc import RpcEndpoint
from mrtm.lcmbus.local import serve_behaviour
from mrtm.lcmbus.transport import LcmTransport
from mrtm.teambus import channels
from mrtm.wire.opener import config_sealer


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(prog="mrtm-lcm-speech", description=__doc__.splitlines()[0])
    parser.add_argument("--bus", required=True, help="the robot's local LCM URL")
    parser.add_argument("--target", default="speech", help="LCM target id to serve as")
    parser.add_argument("--prefix", default=channels.LOCAL_PREFIX, help="local channel prefix")
    parser.add_argument("--config", help="the robot's bridge config (its team key opens "
                        "sealed sentences)")
    parser.add_argument("--wav-dir", help="render each message to a WAV file here")
    parser.add_argument("--echo", action="store_true",
                        help="print every sentence spoken on stdout (a display, not a log)")
    args = parser.parse_args(argv)
    logging.basicConfig(level=logging.INFO, format="%(asctime)s %(name)s: %(message)s")
    sealer = config_sealer(load_config(args.config)) if args.config else None
    transport = LcmTransport(args.bus)
    speaker = Speaker(args.target, args.wav_dir,
                      echo=(lambda text, language: print(
                          f"SAYS [{language}, voice {VOICES[language]}]: {text}", flush=True))
                      if args.echo
                      else None, sealer=sealer)
    serve_behaviour(RpcEndpoint(transport, args.target, prefix=args.prefix), "Speech", speaker)
    done = threading.Event()
    for sig in (signal.SIGINT, signal.SIGTERM):
        signal.signal(sig, lambda *_: done.set())
    print(f"speech {args.target} up on {args.bus}", flush=True)
    done.wait()
    transport.close()
    return 0


if __name__ == "__main__":
    sys.exit(main())

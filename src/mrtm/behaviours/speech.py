"""Speech.say: speak a message (where espeak-ng is installed, to a WAV file). A sentence may
name the visitor it speaks to: it travels sealed from the guide that wrote it to here, where
it is opened to be spoken, and what is said is never logged nor kept, only counted."""
from __future__ import annotations

import itertools
import logging
import shutil
import subprocess
from pathlib import Path

from mrtm.catalogue import method
from mrtm.core.errors import BadArguments
from mrtm.wire.codec import open_args

__all__ = ["Speaker"]

log = logging.getLogger(__name__)
_SAY = method("Speech", "say")


class Speaker:
    """Says messages. With ``wav_dir``, each message is also rendered by espeak-ng into
    ``wav_dir/say-NNNN.wav`` (skipped, with one warning, when espeak-ng is missing). A
    sealed message is opened with ``sealer`` (the robot's, ``mrtm.wire.opener.config_sealer``);
    without one it is refused (BadArguments)."""

    def __init__(self, robot: str, wav_dir=None, espeak: str | None = None, echo=None,
                 sealer=None):
        self.robot = robot
        self.sealer = sealer
        self.echo = echo            # shows each sentence (a display beside the speaker)
        self.wav_dir = Path(wav_dir) if wav_dir else None
        self.espeak = espeak or shutil.which("espeak-ng")
        self.said = 0
        self._n = itertools.count(1)
        if self.wav_dir and not self.espeak:
            log.warning("espeak-ng not found: %s will only log what it says", robot)

    def say(self, message: str) -> dict:
        message = open_args(_SAY, {"message": message}, self.sealer)["message"]
        if not message.strip():
            raise BadArguments("Speech.say: the message is empty")
        self.said += 1
        log.info("%s says sentence %d (%d characters)", self.robot, self.said, len(message))
        if self.echo is not None:
            self.echo(message)
        if self.wav_dir and self.espeak:
            self.wav_dir.mkdir(parents=True, exist_ok=True)
            wav = self.wav_dir / f"say-{next(self._n):04d}.wav"
            # on stdin, never an argument: a sentence starting with '-' is no option
            subprocess.run([self.espeak, "-w", str(wav), "--stdin"], input=message.encode(),
                           check=True, capture_output=True, timeout=30)
        return {}

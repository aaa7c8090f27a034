"""Speech.say: log the message and, where espeak-ng is installed, speak it to a WAV file."""
from __future__ import annotations

import itertools
import logging
import shutil
import subprocess
from pathlib import Path

from mrtm.core.errors import BadArguments, clip

__all__ = ["Speaker"]

log = logging.getLogger(__name__)


class Speaker:
    """Says messages. With ``wav_dir``, each message is also rendered by espeak-ng into
    ``wav_dir/say-NNNN.wav`` (skipped, with one warning, when espeak-ng is missing)."""

    def __init__(self, robot: str, wav_dir=None, espeak: str | None = None):
        self.robot = robot
        self.wav_dir = Path(wav_dir) if wav_dir else None
        self.espeak = espeak or shutil.which("espeak-ng")
        self.said: list[str] = []
        self._n = itertools.count(1)
        if self.wav_dir and not self.espeak:
            log.warning("espeak-ng not found: %s will only log what it says", robot)

    def say(self, message: str) -> dict:
        if not message.strip():
            raise BadArguments("Speech.say: the message is empty")
        log.info("%s says: %s", self.robot, clip(message, 500))
        self.said.append(message)
        if self.wav_dir and self.espeak:
            self.wav_dir.mkdir(parents=True, exist_ok=True)
            wav = self.wav_dir / f"say-{next(self._n):04d}.wav"
            subprocess.run([self.espeak, "-w", str(wav), message], check=True,
                           capture_output=True, timeout=30)
        return {}

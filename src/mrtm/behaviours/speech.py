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
from mrtm.core.languages import SPOKEN
from mrtm.wire.codec import open_args

__all__ = ["Speaker", "VOICES"]

log = logging.getLogger(__name__)
_SAY = method("Speech", "say")
#: The espeak-ng voice of each language a speaker may speak (a language code is checked
#: against these before it becomes an argument).
VOICES = {"en": "en-gb", "es": "es", "fr": "fr-fr"}


class Speaker:
    """Says messages. With ``wav_dir``, each message is also rendered by espeak-ng into
    ``wav_dir/say-NNNN.wav`` (skipped, with one warning, when espeak-ng is missing). A
    sealed message is opened with ``sealer`` (the robot's, ``mrtm.wire.opener.config_sealer``);
    without one it is refused (BadArguments). It speaks ``languages`` (codes of ``VOICES``),
    the first when a call names none; another is refused (BadArguments)."""

    def __init__(self, robot: str, wav_dir=None, espeak: str | None = None, echo=None,
                 sealer=None, languages=tuple(SPOKEN)):
        unknown = [lang for lang in languages if lang not in VOICES]
        if unknown or not languages:
            raise ValueError(f"no voice for {unknown or 'no language'}: a speaker speaks "
                             f"some of {', '.join(VOICES)}")
        self.robot = robot
        self.sealer = sealer
        self.languages = tuple(languages)
        self.echo = echo            # shows each sentence (a display beside the speaker)
        self.wav_dir = Path(wav_dir) if wav_dir else None
        self.espeak = espeak or shutil.which("espeak-ng")
        self.said = 0
        self._n = itertools.count(1)
        if self.wav_dir and not self.espeak:
            log.warning("espeak-ng not found: %s will only log what it says", robot)

    def say(self, message: str, language: str = "") -> dict:
        message = open_args(_SAY, {"message": message, "language": language},
                            self.sealer)["message"]
        if not message.strip():
            raise BadArguments("Speech.say: the message is empty")
        language = language or self.languages[0]
        if language not in self.languages:
            raise BadArguments(f"Speech.say: {self.robot} speaks "
                               f"{', '.join(self.languages)}, not {language[:16]!r}")
        self.said += 1
        log.info("%s says sentence %d (%d characters, %s)", self.robot, self.said,
                 len(message), language)
        if self.echo is not None:
            self.echo(message, language)
        if self.wav_dir and self.espeak:
            self.wav_dir.mkdir(parents=True, exist_ok=True)
            wav = self.wav_dir / f"say-{next(self._n):04d}.wav"
            # on stdin, never an argument: a sentence starting with '-' is no option; the
            # voice is one of VOICES
            subprocess.run([self.espeak, "-v", VOICES[language], "-w", str(wav), "--stdin"],
                           input=message.encode(), check=True, capture_output=True, timeout=30)
        return {}

"""Directory.people2office: a person -> office table read from YAML."""
from __future__ import annotations

from pathlib import Path

import yaml

from mrtm.core.errors import BadArguments, ConfigError, NotFound, clip

__all__ = ["Directory"]


class Directory:
    """The people2office behaviour over a fixed table."""

    def __init__(self, offices: dict[str, str]):
        self._offices = {_key(name): office for name, office in offices.items()}

    @classmethod
    def load(cls, path) -> "Directory":
        """Read ``offices: {person: office}``; ValueError names the file and the entry."""
        path = Path(path)
        data = yaml.safe_load(path.read_text()) or {}
        offices = data.get("offices") if isinstance(data, dict) else None
        if not isinstance(offices, dict):
            raise ConfigError(f"{path}: key 'offices' must map person names to offices")
        for name, office in offices.items():
            if not isinstance(office, str) or not office:
                raise ConfigError(f"{path}: offices.{name}: office must be a non-empty string")
        return cls({str(k): v for k, v in offices.items()})

    def people2office(self, personName: str) -> dict:
        """``{"office": ...}``; NotFound for a name it does not know, BadArguments for
        an empty one (texts a visitor may be shown)."""
        if not personName.strip():
            raise BadArguments("Directory.people2office: the person's name is empty")
        try:
            return {"office": self._offices[_key(personName)]}
        except KeyError:
            raise NotFound(f"No one called {clip(personName.strip())!r} is in the "
                           "directory.") from None

    def __len__(self):
        return len(self._offices)


def _key(name: str) -> str:
    return " ".join(name.split()).casefold()

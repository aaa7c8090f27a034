"""The demo's operator at the Robot Guide Interface's API (a bearer token, as a script
would): removing a visitor from a tour, publishing a content change."""
from __future__ import annotations

import json
import urllib.error
import urllib.request
from pathlib import Path

__all__ = ["interface_api"]


def interface_api(url: str, secret_file: Path, path: str, body=None,
                  timeout: float = 30.0) -> tuple[int, dict]:
    """``(status, JSON)`` of ``path`` on the interface at ``url``: a GET, or a POST of
    ``body`` as JSON; the operator secret of ``secret_file`` as the bearer token."""
    req = urllib.request.Request(
        url.rstrip("/") + path, data=None if body is None else json.dumps(body).encode(),
        headers={"Authorization": f"Bearer {Path(secret_file).read_text().strip()}",
                 **({"Content-Type": "application/json"} if body is not None else {})})
    try:
        with urllib.request.urlopen(req, timeout=timeout) as res:
            return res.status, json.load(res)
    except urllib.error.HTTPError as exc:
        return exc.code, json.load(exc)

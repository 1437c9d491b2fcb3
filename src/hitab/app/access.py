"""Who may use the trainer: the bind, the ``Host`` and ``Origin`` checks, and the access token.

The trainer drives the user's library, so a web page the user happens to visit must not be able
to drive it. Two attacks matter (Jupyter guards against both the same way):

- **Cross-site requests** (cross-site WebSocket hijacking): any page may open
  ``ws://127.0.0.1:8765/ws``; the browser then sends that page's ``Origin``. A request whose
  ``Origin`` is not the trainer's own (or one allowed with ``--allow-origin``) is refused;
  ``Origin: null`` (sandboxed frames, ``file:`` pages) is refused too. A request without
  ``Origin`` is not from a web page's script (browsers always send it on WebSockets and
  cross-origin requests), so it goes on to the token check.
- **DNS rebinding**: a page at ``http://evil.example:8765`` whose name is made to resolve to
  127.0.0.1 is same-origin with itself, so its requests pass an origin check; but they carry
  ``Host: evil.example:8765``. The ``Host`` must therefore be one of the trainer's names with its
  port: ``localhost``, a loopback address, the host it was bound to, the hosts of the allowed
  origins, and (when it listens beyond this machine, with a token) any IP address, which no
  rebinding can forge.

Beyond this machine, an access token is required (:func:`check_bind`); it is compared in
constant time, as bytes, so any text a client sends is simply wrong, never an error.
"""

from __future__ import annotations

import hmac
import ipaddress
import re
from collections.abc import Mapping
from dataclasses import dataclass, field
from urllib.parse import urlsplit

from hitab.errors import HitabError

LOCAL_NAMES = ("localhost", "127.0.0.1", "::1")
"""Names of this machine every trainer answers to."""

TOKEN_PATTERN = re.compile(r"[A-Za-z0-9._~-]+")
"""Characters of an access token: the URL-safe ones (``secrets.token_urlsafe`` makes such
tokens), so that it goes into an address and a cookie unchanged."""

CLOSE_UNAUTHORISED = 4401
"""WebSocket close code: missing or wrong access token."""
CLOSE_FORBIDDEN = 4403
"""WebSocket close code: a foreign ``Origin`` or ``Host``."""

_HOST_RE = re.compile(r"(\[[0-9A-Fa-f:.]+\]|[A-Za-z0-9.\-]+)(?::([0-9]{1,5}))?")


def _ip(name: str) -> ipaddress.IPv4Address | ipaddress.IPv6Address | None:
    try:
        return ipaddress.ip_address(name)
    except ValueError:
        return None


def is_local(host: str) -> bool:
    """Whether ``host`` only accepts connections from this machine."""
    if host == "localhost":
        return True
    ip = _ip(host)
    return ip is not None and ip.is_loopback


def check_token(token: str) -> str:
    """Return ``token`` if it is a usable access token.

    Raises:
        HitabError: empty, or a character outside :data:`TOKEN_PATTERN`.
    """
    if not TOKEN_PATTERN.fullmatch(token):
        raise HitabError(
            "an access token is made of letters, digits and - _ . ~ only (got "
            f"{len(token)} characters, not all of them allowed); make one with: "
            'python3 -c "import secrets; print(secrets.token_urlsafe(24))"'
        )
    return token


def check_bind(host: str, token: str | None) -> None:
    """Refuse a non-local bind without an access token.

    Raises:
        HitabError: ``host`` is not a loopback address and no token was given.
    """
    if not is_local(host) and not token:
        raise HitabError(
            f"refusing to listen on {host!r} without an access token: anyone who can reach this "
            "machine could drive the trainer. Give one with HITAB_TOKEN or --token-file (then "
            "open the page with ?token=...), or bind to 127.0.0.1."
        )


def _host_port(value: str) -> tuple[str, int | None] | None:
    """``("name", port)`` of a ``Host`` header (IPv6 without brackets, lower case), or None."""
    m = _HOST_RE.fullmatch(value)
    if m is None:
        return None
    name = m.group(1).lower()
    if name.startswith("["):
        name = name[1:-1]
    return name, int(m.group(2)) if m.group(2) else None


def _origin(value: str) -> tuple[str, str, int] | None:
    """``(scheme, host, port)`` of an origin such as ``http://localhost:8765``, or None."""
    try:
        parts = urlsplit(value)
        port = parts.port
    except ValueError:
        return None
    if parts.scheme not in ("http", "https") or not parts.hostname:
        return None
    if parts.path not in ("", "/") or parts.query or parts.fragment or parts.username:
        return None
    return parts.scheme, parts.hostname, port or (443 if parts.scheme == "https" else 80)


def _url_host(name: str) -> str:
    return f"[{name}]" if ":" in name else name


@dataclass(frozen=True)
class Access:
    """The trainer's access rules for one bind.

    Args:
        host: the address the server listens on.
        port: its port.
        token: the access token; None for none (a local bind only).
        allow_origins: origins besides the trainer's own whose pages may use it
            (``hitab serve --allow-origin``), such as ``https://trainer.example.org``.

    Raises:
        HitabError: a malformed token or origin.
    """

    host: str = "127.0.0.1"
    port: int = 8765
    token: str | None = None
    allow_origins: tuple[str, ...] = ()
    _origins: frozenset[tuple[str, str, int]] = field(init=False, repr=False, compare=False)
    _names: frozenset[tuple[str, int]] = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        if self.token is not None:
            check_token(self.token)
        host = self.host.strip("[]").lower()
        own = {*LOCAL_NAMES} if _wildcard(host) else {*LOCAL_NAMES, host}
        origins = {("http", name, self.port) for name in own}
        for text in self.allow_origins:
            parsed = _origin(text)
            if parsed is None:
                raise HitabError(
                    f"--allow-origin {text!r} is not an origin: expected scheme://host[:port], "
                    "such as https://trainer.example.org or http://192.168.1.5:8765"
                )
            origins.add(parsed)
        object.__setattr__(self, "_origins", frozenset(origins))
        names = {(name, self.port) for name in own}
        names |= {(name, port) for _, name, port in origins}
        object.__setattr__(self, "_names", frozenset(names))

    @property
    def cookie(self) -> str:
        """The name of the cookie that keeps the token: one per port, since cookies ignore
        ports and two trainers on one machine must not overwrite each other's."""
        return f"hitab_token_{self.port}"

    @property
    def names(self) -> list[str]:
        """The ``Host`` values this trainer answers to (for messages), sorted."""
        return sorted(f"{_url_host(n)}:{p}" for n, p in self._names)

    def host_refusal(self, host: str | None) -> str | None:
        """Why a request with this ``Host`` header is refused, or None if it is not."""
        parsed = _host_port(host or "")
        if parsed is not None:
            name, port = parsed
            port = port or 80
            if (name, port) in self._names:
                return None
            ip = _ip(name)
            # An address literal cannot be rebound: only a page served from it sends it.
            if port == self.port and ip is not None and (ip.is_loopback or not is_local(self.host)):
                return None
        # What is wrong first: a close frame's reason keeps only 123 bytes.
        return (
            f"not one of this trainer's names: Host {(host or '')[:60]!a} (its names: "
            f"{', '.join(self.names)}); to serve it under another name, start it with "
            "--allow-origin http://NAME:PORT"
        )

    def origin_refusal(self, origin: str | None, host: str | None) -> str | None:
        """Why a request with this ``Origin`` header (sent with ``host``) is refused, or None."""
        if origin is None:
            return None  # not sent by a web page's script (browsers always send it there)
        parsed = _origin(origin)
        if parsed is not None:
            if parsed in self._origins:
                return None
            own = _host_port(host or "")
            # Same origin as the (already checked) Host: the trainer's own page.
            if own is not None and parsed == ("http", own[0], own[1] or 80):
                return None
        return (
            f"a page of another site may not use this trainer: Origin {origin[:60]!a}; to "
            "allow it, start the trainer with --allow-origin ORIGIN"
        )

    def token_ok(self, supplied: str | None) -> bool:
        """Whether ``supplied`` is the access token (always, when there is none)."""
        if not self.token:
            return True
        if supplied is None:
            return False
        # Bytes, not str: compare_digest refuses non-ASCII text with a TypeError.
        return hmac.compare_digest(
            supplied.encode("utf-8", "surrogatepass"), self.token.encode("ascii")
        )

    def refusal(
        self, headers: Mapping[str, str], query: Mapping[str, str], cookies: Mapping[str, str]
    ) -> tuple[int, str] | None:
        """``(status, reason)`` refusing a request, checked in order: ``Host`` (403),
        ``Origin`` (403), access token (401); None to let it through."""
        host = headers.get("host")
        why = self.host_refusal(host) or self.origin_refusal(headers.get("origin"), host)
        if why is not None:
            return 403, why
        if not self.token_ok(query.get("token") or cookies.get(self.cookie)):
            return 401, "missing or wrong access token"
        return None


def _wildcard(host: str) -> bool:
    return host in ("", "0.0.0.0", "::")

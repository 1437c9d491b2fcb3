"""Cross-site requests, DNS rebinding and the token, tried from a raw client as an attacker
would: forged ``Origin`` and ``Host`` headers over a plain socket against the real server."""

from __future__ import annotations

from collections.abc import Iterator
from pathlib import Path

import pytest
from conftest import LiveServer
from fastapi.testclient import TestClient
from rawclient import Closed, http_get, websocket

from hitab.app.server import create_app
from hitab.app.trainer import Trainer
from hitab.errors import HitabError


@pytest.fixture(scope="module")
def server(tmp_path_factory: pytest.TempPathFactory) -> Iterator[LiveServer]:
    db = tmp_path_factory.mktemp("access") / "t.sqlite"
    with LiveServer(db, allow_origins=("https://trainer.example.org",)) as s:
        yield s


def refused_on_the_websocket(port: int, **headers: str) -> Closed:
    """The server's close frame for a WebSocket opened with ``headers``; fails if the server
    sends anything else first (the hello would hand the session to the attacker)."""
    status, ws = websocket(port, **headers)
    try:
        assert status == 101, status
        try:
            msg = ws.message()
        except Closed as closed:
            return closed
        raise AssertionError(f"the server answered a refused client with {msg['type']!r}")
    finally:
        ws.close()


FOREIGN = [
    {"origin": "http://evil.example"},
    {"origin": "null"},
    {"origin": "http://127.0.0.1:1"},  # another port of this machine: another site
    {"origin": "http://localhost.evil.example"},
    {"origin": "http://" + "\xe9" * 60 + ".example"},  # headers are latin-1, not ASCII
    {"host": "evil.example:PORT"},  # DNS rebinding: the name now points at 127.0.0.1
    {"host": "evil.example:PORT", "origin": "http://evil.example:PORT"},
    {"host": "127.0.0.1:1"},
    {"host": "localhost"},  # no port: port 80, not the trainer's
]


def _headers(case: dict[str, str], port: int) -> dict[str, str]:
    """``case`` with PORT the trainer's port and OTHER another."""
    return {
        k: v.replace("PORT", str(port)).replace("OTHER", str(port + 1)) for k, v in case.items()
    }


@pytest.mark.parametrize("case", FOREIGN, ids=[" ".join(c.values()) for c in FOREIGN])
def test_a_foreign_origin_or_host_is_refused_on_the_websocket(
    server: LiveServer, case: dict[str, str]
) -> None:
    closed = refused_on_the_websocket(server.port, **_headers(case, server.port))
    assert closed.code == 4403
    assert closed.reason.startswith(
        ("a page of another site may not use this trainer", "not one of this trainer's names")
    )


@pytest.mark.parametrize("path", ["/", "/api/state", "/static/app.js"])
@pytest.mark.parametrize("case", FOREIGN, ids=[" ".join(c.values()) for c in FOREIGN])
def test_a_foreign_origin_or_host_is_refused_over_http(
    server: LiveServer, case: dict[str, str], path: str
) -> None:
    status, body = http_get(server.port, path, **_headers(case, server.port))
    assert status == 403, body[:200]
    assert "session" not in body
    assert "--allow-origin" in body


OWN = [
    ({}, {"host": "127.0.0.1:OTHER"}),  # not a browser: no Origin
    ({"origin": "http://127.0.0.1:PORT"}, {"origin": "http://127.0.0.1:OTHER"}),
    (
        {"origin": "http://localhost:PORT", "host": "localhost:PORT"},
        {"origin": "http://localhost:OTHER", "host": "localhost:PORT"},
    ),
    (
        {"origin": "http://[::1]:PORT", "host": "[::1]:PORT"},
        {"origin": "http://[::1]:PORT", "host": "[::2]:PORT"},
    ),
    ({"origin": "https://trainer.example.org"}, {"origin": "http://trainer.example.org"}),
    (
        {"origin": "https://trainer.example.org", "host": "trainer.example.org:443"},
        {"origin": "https://trainer.example.org", "host": "trainer.example.org:444"},
    ),
]


@pytest.mark.parametrize(
    ("own", "neighbour"), OWN, ids=["none", "127.0.0.1", "localhost", "::1", "allowed", "host"]
)
def test_the_trainers_own_origins_are_served_and_their_neighbours_are_not(
    server: LiveServer, own: dict[str, str], neighbour: dict[str, str]
) -> None:
    """The trainer's names with its port, and the origins given by --allow-origin, are served;
    the same with another port, host or scheme is refused."""

    def fill(case: dict[str, str]) -> dict[str, str]:
        return _headers(case, server.port)

    status, ws = websocket(server.port, **fill(own))
    try:
        assert status == 101
        assert ws.message()["type"] == "hello"
    finally:
        ws.close()
    status, body = http_get(server.port, "/api/state", **fill(own))
    assert status == 200, body[:200]
    assert refused_on_the_websocket(server.port, **fill(neighbour)).code == 4403
    assert http_get(server.port, "/api/state", **fill(neighbour))[0] == 403


def test_allowed_origins_must_be_origins(tmp_path: Path) -> None:
    trainer = Trainer(":memory:")
    with pytest.raises(HitabError, match="is not an origin: expected scheme://host"):
        create_app(trainer, allow_origins=["evil.example"])
    trainer.close()


def test_a_non_ascii_token_or_cookie_is_simply_wrong(tmp_path: Path) -> None:
    """``hmac.compare_digest`` raised TypeError on non-ASCII text: HTTP 500."""
    app = create_app(Trainer(tmp_path / "t.sqlite"), token="s3cret")
    with TestClient(app, base_url="http://127.0.0.1:8765") as c:
        assert c.get("/", params={"token": "s3crét"}).status_code == 401


def test_a_non_ascii_token_on_the_websocket_is_refused_with_a_reason(tmp_path: Path) -> None:
    with LiveServer(tmp_path / "t.sqlite", token="s3cret") as s:
        closed = refused_on_the_websocket(s.port, cookie=f"hitab_token_{s.port}=\xe9")
        assert (closed.code, closed.reason) == (4401, "missing or wrong access token")
        # The cookie of this trainer's port, and the one name older trainers used.
        cookie = f"hitab_token=s3cr\xe9t; hitab_token_{s.port}=s3cr\xe9t"
        assert http_get(s.port, "/", cookie=cookie)[0] == 401
        assert http_get(s.port, "/?token=%C3%A9")[0] == 401
        _, ws = websocket(s.port, path="/ws?token=s3cret")
        assert ws.message()["type"] == "hello"
        ws.close()


def test_an_unusable_token_is_refused_at_start(tmp_path: Path) -> None:
    with pytest.raises(HitabError, match=r"letters, digits and - _ \. ~ only"):
        create_app(Trainer(":memory:"), token="two words")

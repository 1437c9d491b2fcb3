"""Attacks from a real browser: pages of other sites try to drive the trainer.

Chromium runs the attacker's script as a user's browser would: a page served from another port
of this machine, a page with an opaque origin (``Origin: null``), and a page whose name is
rebound to 127.0.0.1 after it loaded (DNS rebinding: the conftest maps the name), so that it
is same-origin with the trainer. Each tries to read the session and to open the WebSocket.
"""

from __future__ import annotations

import html
import threading
from collections.abc import Iterator
from contextlib import contextmanager
from http.server import BaseHTTPRequestHandler, ThreadingHTTPServer
from pathlib import Path
from typing import Any

from conftest import REBOUND, LiveServer, free_port

ATTACK = """<!doctype html><title>a page of another site</title><script>
async function attack(wsUrl, fetchUrl) {
  const out = {fetch: null, messages: [], close: null};
  if (fetchUrl) {
    try {
      const r = await fetch(fetchUrl);
      out.fetch = {status: r.status, body: (await r.text()).slice(0, 300)};
    } catch (e) { out.fetch = {error: String(e)}; }
  }
  await new Promise((resolve) => {
    const ws = new WebSocket(wsUrl);
    ws.onopen = () => ws.send(JSON.stringify({type: "library"}));
    ws.onmessage = (ev) => {
      out.messages.push(JSON.parse(ev.data).type);
      if (out.messages.length >= 2) ws.close();
    };
    ws.onclose = (ev) => { out.close = {code: ev.code, reason: ev.reason}; resolve(); };
    setTimeout(resolve, 10000);
  });
  return out;
}
</script>"""


@contextmanager
def attacker_site(port: int) -> Iterator[str]:
    """Serve the attacker's page on ``port`` of this machine."""

    class Page(BaseHTTPRequestHandler):
        def do_GET(self) -> None:
            # /sandboxed: the attack in a sandboxed frame, whose requests carry Origin: null.
            frame = f'<iframe sandbox="allow-scripts" srcdoc="{html.escape(ATTACK)}"></iframe>'
            body = (frame if self.path == "/sandboxed" else ATTACK).encode()
            self.send_response(200)
            self.send_header("Content-Type", "text/html")
            self.send_header("Content-Length", str(len(body)))
            self.send_header("Connection", "close")
            self.end_headers()
            self.wfile.write(body)

        def log_message(self, *args: object) -> None:
            pass

    server = ThreadingHTTPServer(("127.0.0.1", port), Page)
    thread = threading.Thread(target=server.serve_forever, daemon=True)
    thread.start()
    try:
        yield f"http://127.0.0.1:{port}/"
    finally:
        server.shutdown()
        server.server_close()
        thread.join(timeout=10)


def attack(page: Any, ws_url: str, fetch_url: str | None = None) -> dict[str, Any]:
    out: dict[str, Any] = page.evaluate("([w, f]) => attack(w, f)", [ws_url, fetch_url])
    return out


def assert_refused(result: dict[str, Any], why: str) -> None:
    """The trainer sent the attacker's page nothing but a close frame saying ``why``."""
    assert result["messages"] == [], f"the attacker's page got {result['messages']}"
    assert result["close"] is not None
    assert result["close"]["code"] == 4403, result["close"]
    assert result["close"]["reason"].startswith(why), result["close"]


def test_a_page_of_another_site_cannot_open_the_websocket(
    live_server: LiveServer, page: Any
) -> None:
    with attacker_site(free_port()) as url:
        page.goto(url)
        result = attack(page, f"ws://127.0.0.1:{live_server.port}/ws")
    why = f"a page of another site may not use this trainer: Origin {url.rstrip('/')!r}"
    assert_refused(result, why)


def test_a_page_with_an_opaque_origin_cannot_open_the_websocket(
    live_server: LiveServer, page: Any
) -> None:
    with attacker_site(free_port()) as url:
        page.goto(url + "sandboxed")
        frame = page.frames[1]
        frame.wait_for_function("() => typeof attack === 'function'")
        result = attack(frame, f"ws://127.0.0.1:{live_server.port}/ws")
    assert_refused(result, "a page of another site may not use this trainer: Origin 'null'")


def test_a_rebound_name_cannot_read_or_drive_the_trainer(tmp_path: Path, page: Any) -> None:
    port = free_port()
    with attacker_site(port):
        page.goto(f"http://{REBOUND}:{port}/")
    # The attacker's name now leads to the trainer, on the port the page came from.
    with LiveServer(tmp_path / "t.sqlite", port=port):
        result = attack(page, f"ws://{REBOUND}:{port}/ws", f"http://{REBOUND}:{port}/api/state")
    assert result["fetch"]["status"] == 403, result["fetch"]
    assert "session" not in result["fetch"]["body"]
    assert_refused(result, f"not one of this trainer's names: Host '{REBOUND}:{port}'")


def test_the_token_leaves_the_address_bar_and_the_cookie_keeps_the_page_working(
    tmp_path: Path, page: Any
) -> None:
    with LiveServer(tmp_path / "t.sqlite", token="s3cret-token") as server:
        page.goto(server.url + "&x=1")
        page.wait_for_function("() => window.hitabStats.session !== null")
        assert "s3cret" not in page.url
        assert page.url.endswith("/?x=1")
        page.reload()  # the address has no token now: the cookie carries it
        page.wait_for_function("() => window.hitabStats.session !== null")

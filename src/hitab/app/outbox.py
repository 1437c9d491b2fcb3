"""One send queue per page, so that a page that stops reading holds up nobody but itself.

Sending on a WebSocket waits while the connection's buffers are full, that is, while the page
does not read. Sending to every page in turn from the world's loop therefore let one stalled
page stop the frames and replies of all the others. Instead each page has an :class:`Outbox`
and its own writer task:

- **Frames** are droppable: only the newest waits to be sent; a newer frame replaces it.
- **Replies** (everything else: sessions, library listings, errors) are never dropped: they wait
  in order, ahead of the waiting frame. Past :data:`MAX_QUEUED` messages or
  :data:`MAX_QUEUED_BYTES` waiting, the page is too slow to keep and is closed.
- A page's own requests wait (its messages are not read) while half that many replies wait for
  it: a page that asks faster than it reads is slowed down, not closed, and only what other
  pages cause (broadcasts) can reach the bound.
- A message that takes longer than :data:`SEND_TIMEOUT` seconds to go out closes the page too.

A closed page gets a close frame with code :data:`CLOSE_TOO_SLOW` and a reason, once it reads
again (a page that never reads again never will).
"""

from __future__ import annotations

import asyncio
import logging
from collections import deque

from starlette.websockets import WebSocket

MAX_QUEUED = 256
"""Most replies waiting for one page."""
MAX_QUEUED_BYTES = 16 * 1024 * 1024
"""Most bytes of replies waiting for one page."""
SEND_TIMEOUT = 10.0
"""Longest one message may take to be sent, in seconds."""
CLOSE_TIMEOUT = 5.0
"""Longest the close frame may wait to be sent, in seconds."""
CLOSE_TOO_SLOW = 4408
"""WebSocket close code: the page did not read what it was sent in time."""

log = logging.getLogger("hitab.app")


def close_reason(text: str) -> str:
    """``text`` as a WebSocket close reason: ASCII (it may quote a header an attacker chose)
    and at most the 123 bytes a close frame holds."""
    return text.encode("ascii", "backslashreplace")[:123].decode("ascii")


class Outbox:
    """What waits to be sent to one page (see the module docstring).

    Args:
        ws: the page's accepted WebSocket.
    """

    def __init__(self, ws: WebSocket) -> None:
        self.ws = ws
        self.dropped = 0
        """Frames replaced by a newer one before they could be sent."""
        self.closing: tuple[int, str] | None = None
        """``(code, reason)`` once the page is to be closed."""
        self._replies: deque[str] = deque()
        self._reply_bytes = 0
        self._frame: str | None = None
        self._wake = asyncio.Event()
        self._room = asyncio.Event()

    @property
    def wants_frame(self) -> bool:
        """Whether a new frame would be sent soon (none is waiting, the page is open)."""
        return self._frame is None and self.closing is None

    def frame(self, text: str) -> None:
        """Send ``text`` (a frame) unless a newer frame comes first."""
        if self.closing is not None:
            return
        if self._frame is not None:
            self.dropped += 1
        self._frame = text
        self._wake.set()

    def reply(self, text: str) -> None:
        """Send ``text`` (a reply: never dropped; too many waiting close the page)."""
        if self.closing is not None:
            return
        too_many = len(self._replies) >= MAX_QUEUED
        # One reply larger than the bound alone (a very large session) still goes.
        too_big = bool(self._replies) and self._reply_bytes + len(text) > MAX_QUEUED_BYTES
        if too_many or too_big:
            self.close(
                CLOSE_TOO_SLOW,
                f"too slow: {len(self._replies)} messages ({self._reply_bytes} bytes) were "
                f"waiting to be sent, the limit is {MAX_QUEUED} messages or "
                f"{MAX_QUEUED_BYTES} bytes",
            )
            return
        self._replies.append(text)
        self._reply_bytes += len(text)
        self._wake.set()

    def close(self, code: int, reason: str) -> None:
        """Stop sending and close the page with ``code`` and ``reason``."""
        if self.closing is None:
            self.closing = (code, reason)
            log.warning("closing a page: %s", reason)
        self._wake.set()
        self._room.set()

    def _crowded(self) -> bool:
        return self.closing is None and (
            len(self._replies) >= MAX_QUEUED // 2 or self._reply_bytes >= MAX_QUEUED_BYTES // 2
        )

    async def room(self) -> None:
        """Wait until few enough replies wait for the page to take its next request."""
        while self._crowded():
            self._room.clear()
            await self._room.wait()

    def _next(self) -> str | None:
        if self._replies:
            text = self._replies.popleft()
            self._reply_bytes -= len(text)
            if not self._crowded():
                self._room.set()
            return text
        frame, self._frame = self._frame, None
        return frame

    async def run(self) -> None:
        """Send what waits, in order, until the page is to be closed; then close it."""
        while self.closing is None:
            text = self._next()
            if text is None:
                self._wake.clear()
                await self._wake.wait()
                continue
            try:
                await asyncio.wait_for(self.ws.send_text(text), SEND_TIMEOUT)
            except TimeoutError:
                self.close(
                    CLOSE_TOO_SLOW,
                    f"too slow: a message took more than {SEND_TIMEOUT:g} s to be sent",
                )
        code, reason = self.closing
        # Once the page reads again it gets the reason; if it never does, give up.
        try:
            await asyncio.wait_for(self.ws.close(code, close_reason(reason)), CLOSE_TIMEOUT)
        except TimeoutError:
            log.warning("a page that stopped reading did not take its close frame")

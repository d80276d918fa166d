"""A minimal Foxglove WebSocket protocol client for tests (PyPI ``websockets``, asyncio).

What the live-view tests need of the protocol (foxglove/ws-protocol, v1): the text frames
``serverInfo`` and ``advertise`` (channels with topic, encoding, schemaName, schema,
schemaEncoding), a ``subscribe`` request, and the binary frames *message data*
(opcode 0x01: uint32 subscription id, uint64 timestamp ns, payload) and *time* (opcode 0x02:
uint64 ns), little-endian.  The client offers ``foxglove.websocket.v1`` and
``foxglove.sdk.v1`` (the same protocol renamed; foxglove-sdk's server accepts only the latter).
"""
from __future__ import annotations

import asyncio
import json
import struct
from dataclasses import dataclass, field

import websockets

OLD_SUBPROTOCOL = "foxglove.websocket.v1"
SDK_SUBPROTOCOL = "foxglove.sdk.v1"
SUBPROTOCOLS = (OLD_SUBPROTOCOL, SDK_SUBPROTOCOL)

_MESSAGE_DATA, _TIME = 0x01, 0x02
_HEAD = struct.Struct("<BIQ")


@dataclass
class Received:
    """What one client saw: server info, channels by topic, and per topic (timestamp ns,
    payload) in arrival order, the time broadcasts, other text ops."""

    server_info: dict = field(default_factory=dict)
    channels: dict[str, dict] = field(default_factory=dict)
    messages: dict[str, list[tuple[int, bytes]]] = field(default_factory=dict)
    times: list[int] = field(default_factory=list)
    other: list[dict] = field(default_factory=list)

    def count(self, topic: str) -> int:
        return len(self.messages.get(topic, ()))


class Client:
    """One connection: :meth:`connect` (server info and every channel in ``want``
    advertised), :meth:`subscribe`, then :meth:`pump` frames into :attr:`got`."""

    def __init__(self, url: str, subprotocols=SUBPROTOCOLS):
        self.url, self.subprotocols = url, list(subprotocols)
        self.ws = None
        self.got = Received()
        self._subs: dict[int, str] = {}

    async def connect(self, want=(), timeout: float = 10.0) -> "Client":
        self.ws = await websockets.connect(self.url, subprotocols=self.subprotocols, proxy=None, max_size=None,
                                           open_timeout=timeout)
        async with asyncio.timeout(timeout):
            while not self.got.server_info or not set(want) <= set(self.got.channels):
                self._take(await self.ws.recv())
        return self

    async def subscribe(self, *topics: str) -> None:
        subs = []
        for topic in topics:
            sid = len(self._subs) + 1
            self._subs[sid] = topic
            subs.append({"id": sid, "channelId": self.got.channels[topic]["id"]})
        await self.ws.send(json.dumps({"op": "subscribe", "subscriptions": subs}))

    async def pump(self, until=lambda got: False, timeout: float | None = None) -> bool:
        """Take frames until ``until(got)`` (True) or the server closes the connection (False)."""
        try:
            async with asyncio.timeout(timeout):
                while not until(self.got):
                    self._take(await self.ws.recv())
        except websockets.ConnectionClosed:
            return False
        return True

    async def close(self) -> None:
        await self.ws.close()

    @property
    def subprotocol(self) -> str | None:
        return self.ws.subprotocol

    def _take(self, frame) -> None:
        if isinstance(frame, str):
            msg = json.loads(frame)
            op = msg.get("op")
            if op == "serverInfo":
                self.got.server_info = msg
            elif op == "advertise":
                for ch in msg["channels"]:
                    self.got.channels[ch["topic"]] = ch
            else:
                self.got.other.append(msg)
            return
        if frame[0] == _MESSAGE_DATA:
            _, sid, ts = _HEAD.unpack_from(frame)
            self.got.messages.setdefault(self._subs[sid], []).append((ts, bytes(frame[_HEAD.size:])))
        elif frame[0] == _TIME:
            self.got.times.append(struct.unpack_from("<Q", frame, 1)[0])

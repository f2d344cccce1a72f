"""A load test of the studio server: many pages at once, each turning its own joint, printed as JSON.

    python benchmarks/studio_load.py [--clients 20] [--rate 10] [--seconds 60]

The studio runs in a child process (``python -c`` with the small :data:`SERVER` script), so that its
memory (VmRSS in /proc/PID/status, sampled every second) is the server's alone; the child answers a
few questions on its stdin (its tabs' poses, how many tabs it holds). The clients are websocket
clients in this process (asyncio) that speak viser's protocol as the studio's page does: the
subprotocol ``viser-v<version>``, a first ``ViewerCameraMessage`` (viser opens the tab only then),
msgpack messages up, and windows of zstd-compressed msgpack messages down. Each client finds the
*Joint* dropdown and the *Angle (deg)* slider among the GUI elements announced to it, chooses its
own joint and sends ``GuiUpdateMessage`` changes of the slider's value at ``rate`` per second.

The verdicts a change brings are the header's two markdowns: the verdict lines and, after them,
``verdicts in N ms``. viser sends a markdown only when its text changes, so the angles a client
sends are picked (from the verdicts of its joint, computed here with the studio's own
:class:`~modcad.studio.Session` and :func:`~modcad.studio.panels.verdicts.verdict_text`) so that
each shows other verdict lines than the one before it; the joints are ranked by how many different
verdicts they show between -60 and 60 degrees, and each client takes the next one (20 of the
grasper's 36 joints change its verdicts there: its pans and tilts and two of its wheels). So every change is answered by a verdict
the client can recognise: a change is acknowledged when a header update arrives whose verdict lines
are those of that change or of a newer one (the server may take queued changes together and show
only the newest), and its latency is the time from sending it to that update. A change whose
verdict the page already shows (the server coalesced it with an older one of the same verdict) is
acknowledged by the next update, or at the end by the verdict shown.

Checks; the exit code is 0 when all pass (latency is printed, never asserted):

* errors: no exception in a client, no ``**error:**`` or ``internal error`` in any markdown a client
  received, no traceback in the server's stderr, every change acknowledged;
* isolation: each client only ever saw its own joint's verdicts and values; at the end, while still
  connected, each server-side session has that client's last angle at its joint and every other
  joint at the start pose, and there is one session per client;
* memory: RSS stops growing after warm-up: over the second half of the load, the linear fit grows
  less than :data:`MEMORY_LIMIT_MIB`, and so does the last third's mean over the middle third's
  (5 MiB: well above the allocator's steps seen here, under 1 MiB, and about what keeping 1 KiB per
  change would add over the second half of the full run, 6000 changes);
* disconnect: after the clients close, the server holds no tab (and viser no client), and no
  ``Tab`` or ``Session`` object is left in its memory (after a garbage collection), within
  :data:`DISCONNECT_TIMEOUT` seconds.
"""

from __future__ import annotations

import argparse
import asyncio
import contextlib
import importlib.metadata
import json
import math
import re
import socket
import statistics
import sys
import tempfile
import time
from collections import deque
from dataclasses import dataclass, field
from pathlib import Path
from typing import IO, Any

import msgpack
import zstandard
from websockets.asyncio.client import ClientConnection, connect
from websockets.exceptions import ConnectionClosed
from websockets.typing import Subprotocol

from modcad.studio.panels.verdicts import title_text, verdict_text
from modcad.studio.session import Session

DESIGN = "grasper"  # 9 modules, 36 joints
AMPLITUDE_DEG = 60  # the angles sent lie in -60..60, within every joint's limits
STEP_DEG = 5
MEMORY_LIMIT_MIB = 5.0
DISCONNECT_TIMEOUT = 10.0
READY_TIMEOUT = 300.0  # all tabs built (20 sessions and scenes at once on a small machine)
SETTLE_TIMEOUT = 20.0  # after the last change, for the verdicts still on their way
LATENCY = re.compile(r"verdicts in \d+ ms")
ERROR_MARKS = ("**error:**", "internal error")
MOST_LISTED = 10  # problems listed in the JSON of each kind; the rest are counted

# The studio, in the child process. Anything the studio or viser prints goes to stderr; stdout carries
# only the answers, one JSON line each after "@@ ".
SERVER = r"""
import gc
import json
import math
import sys
from pathlib import Path

answers = sys.stdout
sys.stdout = sys.stderr

from modcad.studio.app import Tab, serve
from modcad.studio.session import Session

workspace, start, port = Path(sys.argv[1]), sys.argv[2], int(sys.argv[3])
server = serve(workspace, start, host="127.0.0.1", port=port)


def answer(**fields):
    answers.write("@@ " + json.dumps(fields) + "\n")
    answers.flush()


def sessions():
    found = []
    for client_id, tab in list(server.tabs.items()):
        with tab.lock:
            design = tab.session.design
            found.append(
                {
                    "client": client_id,
                    "joint": tab.pose.joint.value,
                    "joints": list(design.joints),
                    "pose_deg": [math.degrees(float(a)) for a in tab.session.pose],
                    "last_latency_ms": tab.last_latency_ms,
                }
            )
    return found


def alive():
    # The studio's tabs and sessions still in memory, after a full garbage collection (in a function, so
    # that no list of all objects outlives the count and keeps them alive).
    gc.collect()
    objects = gc.get_objects()
    return {"tabs": sum(isinstance(o, Tab) for o in objects), "sessions": sum(isinstance(o, Session) for o in objects)}


answer(ready=True, port=server.get_port())
for line in sys.stdin:
    command = line.strip()
    if command == "count":  # tabs, viser's clients, and the widget callbacks waiting for a worker thread
        executor = getattr(server, "_thread_executor", None)
        queued = executor._work_queue.qsize() if executor is not None else -1
        answer(tabs=len(server.tabs), clients=len(server.get_clients()), queued=queued)
    elif command == "sessions":
        answer(sessions=sessions())
    elif command == "alive":
        answer(**alive())
    elif command == "stop":
        break
server.stop()
answer(stopped=True)
"""


# --- what each client sends ------------------------------------------------------------------
@dataclass
class Plan:
    """One client's joint, the angles it cycles through, and the verdict lines each one shows."""

    joint: str
    angles: list[int]  # consecutive ones (and the last and first) show different verdict lines
    texts: dict[int, str]  # angle -> its verdict lines
    start_angle: int  # the joint's angle in the start pose, shown before any change
    start_text: str  # the verdict lines of the start pose
    title: str  # the header's title once the tab is built


def make_plans(clients: int, workspace: Path, design: str) -> tuple[list[Plan], list[float]]:
    """Each client's plan, and the start pose (degrees). Joints are ranked by how many different verdicts
    they show over the angles; client i takes the i-th (cyclically, among those whose verdicts change)."""
    session = Session(workspace, design)
    start_pose = session.pose.copy()
    start_text, title = verdict_text(session.verdict(), session.size_text()), title_text(session)
    grid = list(range(-AMPLITUDE_DEG, AMPLITUDE_DEG + 1, STEP_DEG))
    plans = []
    for joint in session.design.joints:
        texts = {}
        for angle in grid:
            session.pose = start_pose.copy()
            session.set_joint(joint, math.radians(angle))
            texts[angle] = verdict_text(session.verdict(), session.size_text())
        # A sawtooth from -60 to 60, keeping only the angles whose verdict differs from the one before.
        angles: list[int] = []
        for angle in grid:
            if not angles or texts[angle] != texts[angles[-1]]:
                angles.append(angle)
        while len(angles) > 1 and texts[angles[-1]] == texts[angles[0]]:
            angles.pop()
        start_angle = round(math.degrees(float(start_pose[session.design.joint_index[joint]])))
        plans.append(Plan(joint, angles, texts, start_angle, start_text, title))
    session.pose = start_pose
    usable = sorted((p for p in plans if len(p.angles) > 1), key=lambda p: -len(set(p.texts.values())))
    if not usable:
        raise SystemExit(f"no joint of {design} changes its verdicts between ±{AMPLITUDE_DEG}°")
    return [usable[i % len(usable)] for i in range(clients)], [math.degrees(float(a)) for a in start_pose]


# --- viser's wire format ---------------------------------------------------------------------
def encode(message: dict[str, Any]) -> bytes:
    return msgpack.packb(message, use_bin_type=True)


def decode(frame: bytes, zstd: zstandard.ZstdDecompressor) -> list[dict[str, Any]]:
    """The messages of one window: [8 bytes size][8 bytes compressed size][zstd msgpack][binary buffers]."""
    size = int.from_bytes(frame[0:8], "little")
    compressed = int.from_bytes(frame[8:16], "little")
    inner = zstd.decompress(frame[16 : 16 + compressed], max_output_size=size)
    return msgpack.unpackb(inner, raw=False, strict_map_key=False)["messages"]


CAMERA = {  # what the page sends once its 3D view is drawn; viser opens the tab (and the studio its session) then
    "type": "ViewerCameraMessage",
    "wxyz": [1.0, 0.0, 0.0, 0.0],
    "position": [0.6, -0.6, 0.5],
    "fov": 1.3,
    "near": 0.01,
    "far": 1000.0,
    "image_height": 900,
    "image_width": 1400,
    "look_at": [0.0, 0.0, 0.0],
    "up_direction": [0.0, 0.0, 1.0],
}


# --- a client --------------------------------------------------------------------------------
@dataclass
class Change:
    angle: int
    sent: float  # time.perf_counter()
    text: str  # the verdict lines it should show


@dataclass
class Client:
    index: int
    plan: Plan
    phase: int  # where in its angles it starts
    errors: list[str] = field(default_factory=list)
    foreign: list[str] = field(default_factory=list)  # what it saw that is not its own
    latencies_ms: list[tuple[float, float]] = field(default_factory=list)  # (sent, ms)
    pending: deque[Change] = field(default_factory=deque)
    sent: int = 0
    verdicts: int = 0  # header updates received since the first change
    shown_late: int = 0  # changes acknowledged at the end by the verdict already shown
    unacknowledged: int = 0
    last_angle: int | None = None
    sent_angles: set[int] = field(default_factory=set)
    markdown: dict[str, str] = field(default_factory=dict)  # uuid -> text
    markdown_order: list[str] = field(default_factory=list)  # in the order announced
    joint_uuid: str | None = None
    angle_uuid: str | None = None
    latency_uuid: str | None = None
    verdict_uuid: str | None = None
    title_uuid: str | None = None
    shown: str = ""  # the verdict lines the page shows
    ws: ClientConnection | None = None
    reader: asyncio.Task[None] | None = None
    closing: bool = False
    ready: asyncio.Event = field(default_factory=asyncio.Event)

    @property
    def is_ready(self) -> bool:
        """The GUI is there: the pose widgets, and the header with the first verdicts and the design's title."""
        title = self.markdown.get(self.title_uuid or "")
        return bool(self.joint_uuid and self.angle_uuid and self.verdict_uuid and title == self.plan.title)

    async def open(self, url: str, protocol: str) -> None:
        """Connect, show the 3D view's camera, and wait for the GUI."""
        try:
            self.ws = await connect(url, subprotocols=[Subprotocol(protocol)], max_size=None, compression=None)
            self.reader = asyncio.create_task(self._read())
            await self.ws.send(encode(CAMERA))
            await asyncio.wait_for(self.ready.wait(), READY_TIMEOUT)
        except Exception as error:
            self.errors.append(f"client {self.index} did not get its page: {type(error).__name__}: {error}")

    async def choose_joint(self) -> None:
        assert self.ws is not None and self.joint_uuid is not None
        await self.ws.send(encode({"type": "GuiUpdateMessage", "uuid": self.joint_uuid, "updates": {"value": self.plan.joint}}))

    async def drive(self, start: float, seconds: float, rate: float, spread: float) -> None:
        """Send angle changes at ``rate`` per second from ``start`` (plus ``spread`` of a period) for ``seconds``."""
        assert self.ws is not None and self.angle_uuid is not None
        angles, period = self.plan.angles, 1.0 / rate
        try:
            for k in range(math.ceil(seconds * rate)):
                delay = start + (k + spread) * period - time.perf_counter()
                if delay > 0:
                    await asyncio.sleep(delay)
                angle = angles[(self.phase + k) % len(angles)]
                self.pending.append(Change(angle, time.perf_counter(), self.plan.texts[angle]))
                self.sent_angles.add(angle)
                self.last_angle = angle
                self.sent += 1
                await self.ws.send(encode({"type": "GuiUpdateMessage", "uuid": self.angle_uuid, "updates": {"value": angle}}))
        except Exception as error:
            self.errors.append(f"client {self.index} failed sending: {type(error).__name__}: {error}")

    async def settle(self, timeout: float) -> None:
        """Wait for the verdicts of the changes still pending."""
        deadline = time.perf_counter() + timeout
        while self.pending and time.perf_counter() < deadline and self.reader is not None and not self.reader.done():
            await asyncio.sleep(0.05)
        if self.pending and self.pending[-1].text == self.shown:
            self.shown_late += len(self.pending)  # the page shows their verdict; no newer text came to say so
            self.pending.clear()
        self.unacknowledged = len(self.pending)
        if self.pending:
            self.errors.append(f"client {self.index} ({self.plan.joint}): {len(self.pending)} changes never got their verdict")

    async def close(self) -> None:
        self.closing = True
        if self.ws is not None:
            await self.ws.close()
        if self.reader is not None:
            with contextlib.suppress(asyncio.CancelledError):
                await self.reader

    async def _read(self) -> None:
        assert self.ws is not None
        zstd = zstandard.ZstdDecompressor()
        try:
            async for frame in self.ws:
                assert isinstance(frame, bytes), "viser sends binary frames"
                self._receive(decode(frame, zstd), time.perf_counter())
        except ConnectionClosed as closed:
            if not self.closing:
                self.errors.append(f"client {self.index}: the server closed the connection ({closed})")
        except Exception as error:
            self.errors.append(f"client {self.index} failed reading: {type(error).__name__}: {error}")
        finally:
            if not self.closing:
                self.ready.set()  # do not leave open() waiting for a page that will not come

    def _receive(self, messages: list[dict[str, Any]], now: float) -> None:
        header = False
        for message in messages:
            kind = message.get("type")
            if kind == "GuiMarkdownMessage":
                self.markdown_order.append(message["uuid"])
                header |= self._markdown(message["uuid"], message["props"]["_markdown"])
            elif kind == "GuiDropdownMessage" and message["props"]["label"] == "Joint":
                self.joint_uuid = message["uuid"]
            elif kind == "GuiSliderMessage" and message["props"]["label"] == "Angle (deg)":
                self.angle_uuid = message["uuid"]
            elif kind == "GuiUpdateMessage":
                updates = message["updates"]
                if "_markdown" in updates:
                    header |= self._markdown(message["uuid"], updates["_markdown"])
                if "value" in updates:
                    self._value(message["uuid"], updates["value"])
        if header and self.sent:
            self.verdicts += 1
            self._acknowledge(now)
        if not self.ready.is_set() and self.is_ready:
            self.ready.set()

    def _markdown(self, uuid: str, text: str) -> bool:
        """Keep a markdown's text; whether it is the header's verdicts (its verdict lines or their latency)."""
        self.markdown[uuid] = text
        if any(mark in text for mark in ERROR_MARKS):
            self.errors.append(f"client {self.index} ({self.plan.joint}) was shown: {text.strip()[:200]}")
        if self.latency_uuid is None and LATENCY.fullmatch(text) and uuid in self.markdown_order:
            # The header's markdowns are made in a row: title, status line, verdict lines, latency.
            at = self.markdown_order.index(uuid)
            if at >= 3:
                self.latency_uuid, self.verdict_uuid = uuid, self.markdown_order[at - 1]
                self.title_uuid = self.markdown_order[at - 3]
                self._verdict(self.markdown[self.verdict_uuid])
            return True
        if uuid == self.verdict_uuid:
            self._verdict(text)
        return uuid in (self.latency_uuid, self.verdict_uuid)

    def _verdict(self, text: str) -> None:
        self.shown = text
        if text and text != self.plan.start_text and text not in self.plan.texts.values():
            self.foreign.append(f"client {self.index} ({self.plan.joint}) was shown verdicts not of its joint: {text[:300]!r}")

    def _value(self, uuid: str, value: Any) -> None:
        if uuid == self.joint_uuid and value != self.plan.joint:
            self.foreign.append(f"client {self.index} ({self.plan.joint}) was shown the joint {value!r}")
        elif uuid == self.angle_uuid and value not in self.sent_angles | {self.plan.start_angle}:
            self.foreign.append(f"client {self.index} ({self.plan.joint}) was shown the angle {value!r}, not one it sent")

    def _acknowledge(self, now: float) -> None:
        """The header changed: the newest pending change whose verdict it shows, and all before it, are answered."""
        newest = max((i for i, change in enumerate(self.pending) if change.text == self.shown), default=None)
        if newest is None:
            return
        for _ in range(newest + 1):
            change = self.pending.popleft()
            self.latencies_ms.append((change.sent, (now - change.sent) * 1000))


# --- the server ------------------------------------------------------------------------------
class Server:
    """The studio in a child process, asked questions over its stdin."""

    def __init__(self, process: asyncio.subprocess.Process, stderr: IO[bytes]) -> None:
        self.process, self.stderr = process, stderr

    @classmethod
    async def start(cls, workspace: Path, design: str, stderr: IO[bytes]) -> tuple[Server, int]:
        with socket.socket() as s:
            s.bind(("127.0.0.1", 0))
            port = int(s.getsockname()[1])
        process = await asyncio.create_subprocess_exec(
            sys.executable,
            "-c",
            SERVER,
            str(workspace),
            design,
            str(port),
            stdin=asyncio.subprocess.PIPE,
            stdout=asyncio.subprocess.PIPE,
            stderr=stderr,
        )
        server = cls(process, stderr)
        ready = await asyncio.wait_for(server._answer(), READY_TIMEOUT)
        return server, int(ready["port"])

    @property
    def pid(self) -> int:
        return self.process.pid

    def rss_mib(self) -> float:
        for line in Path(f"/proc/{self.pid}/status").read_text().splitlines():
            if line.startswith("VmRSS:"):
                return int(line.split()[1]) / 1024
        raise RuntimeError("no VmRSS")

    async def ask(self, command: str, timeout: float = 30.0) -> dict[str, Any]:
        assert self.process.stdin is not None
        self.process.stdin.write(command.encode() + b"\n")
        await self.process.stdin.drain()
        return await asyncio.wait_for(self._answer(), timeout)

    async def _answer(self) -> dict[str, Any]:
        assert self.process.stdout is not None
        while True:
            line = await self.process.stdout.readline()
            if not line:
                raise RuntimeError(f"the studio server exited (code {await self.process.wait()}); see its stderr")
            if line.startswith(b"@@ "):
                return json.loads(line[3:])

    async def stop(self) -> None:
        if self.process.returncode is None:
            with contextlib.suppress(Exception):
                await self.ask("stop", timeout=10.0)
            try:
                await asyncio.wait_for(self.process.wait(), 10.0)
            except TimeoutError:
                self.process.kill()
                await self.process.wait()


@dataclass
class Memory:
    """RSS samples of the server, each second: (time.perf_counter(), MiB)."""

    server: Server
    samples: list[tuple[float, float]] = field(default_factory=list)

    async def sample(self) -> None:
        while True:
            with contextlib.suppress(OSError, RuntimeError):
                self.samples.append((time.perf_counter(), self.server.rss_mib()))
            await asyncio.sleep(1.0)

    def between(self, start: float, end: float) -> list[tuple[float, float]]:
        return [(t, m) for t, m in self.samples if start <= t <= end]


def _latency(values: list[float]) -> dict[str, float | int | None]:
    if not values:
        return {"median": None, "p95": None, "max": None, "n": 0}
    ordered = sorted(values)
    return {
        "median": round(statistics.median(ordered), 1),
        "p95": round(ordered[min(len(ordered) - 1, math.ceil(0.95 * len(ordered)) - 1)], 1),
        "max": round(ordered[-1], 1),
        "n": len(ordered),
    }


def _memory(load: list[tuple[float, float]], start: float, seconds: float) -> dict[str, float | None]:
    """The means of the middle and last thirds of the load's samples, and a linear fit over its second half."""
    middle = [m for t, m in load if seconds / 3 <= t - start < 2 * seconds / 3]
    last = [m for t, m in load if t - start >= 2 * seconds / 3]
    half = [(t - start, m) for t, m in load if t - start >= seconds / 2]
    if not middle or not last or len(half) < 2:
        return dict.fromkeys(("after_warm_up", "end", "growth_mib", "second_half_mib_per_min", "second_half_growth_mib"))
    slope = statistics.linear_regression([t for t, _ in half], [m for _, m in half]).slope
    middle_mean, last_mean = statistics.fmean(middle), statistics.fmean(last)
    return {
        "after_warm_up": round(middle_mean, 1),
        "end": round(last_mean, 1),
        "growth_mib": round(last_mean - middle_mean, 2),
        "second_half_mib_per_min": round(slope * 60, 2),
        "second_half_growth_mib": round(slope * seconds / 2, 2),
    }


def _isolation(clients: list[Client], sessions: list[dict[str, Any]], start_pose: list[float]) -> list[str]:
    """What the server's sessions show that is not their own client's: one session per client, each with its
    client's last angle at its joint and every other joint at the start pose."""
    problems = []
    if len(sessions) != len(clients):
        problems.append(f"{len(sessions)} sessions on the server for {len(clients)} clients")
    wanted: dict[str, list[float]] = {}  # joint -> the last angles its clients sent
    for client in clients:
        if client.last_angle is not None:
            wanted.setdefault(client.plan.joint, []).append(float(client.last_angle))
    got: dict[str, list[float]] = {}
    for s in sessions:
        joints, pose = s["joints"], s["pose_deg"]
        if s["joint"] not in joints:
            problems.append(f"session {s['client']} has the joint {s['joint']!r} chosen, not one of its design")
            continue
        j = joints.index(s["joint"])
        got.setdefault(s["joint"], []).append(pose[j])
        moved = [
            f"{name} at {a:.1f}°" for i, (name, a) in enumerate(zip(joints, pose)) if i != j and abs(a - start_pose[i]) > 1e-6
        ]
        if moved:
            problems.append(f"session {s['client']} ({s['joint']}) has other joints moved: {', '.join(moved)}")
    for joint in sorted(wanted.keys() | got.keys()):
        want, have = sorted(wanted.get(joint, [])), sorted(got.get(joint, []))
        if len(want) != len(have) or any(abs(a - b) > 1e-6 for a, b in zip(want, have)):
            problems.append(f"{joint}: the clients' last angles are {want}, the sessions have {[round(a, 3) for a in have]}")
    return problems


def _listed(problems: list[str]) -> list[str]:
    return problems[:MOST_LISTED] + ([f"… and {len(problems) - MOST_LISTED} more"] if len(problems) > MOST_LISTED else [])


async def _load(clients: int, rate: float, seconds: float, design: str) -> dict[str, Any]:
    with tempfile.TemporaryDirectory() as workspace, tempfile.TemporaryFile() as stderr:
        planned = asyncio.create_task(asyncio.to_thread(make_plans, clients, Path(workspace), design))
        server, port = await Server.start(Path(workspace), design, stderr)
        memory = Memory(server)
        sampler = asyncio.create_task(memory.sample())
        try:
            plans, start_pose = await planned
            return await _drive(server, port, memory, plans, start_pose, rate, seconds, design)
        except BaseException:
            print(_read(stderr), file=sys.stderr)  # what the server said, to tell why
            raise
        finally:
            sampler.cancel()
            await server.stop()


async def _drive(
    server: Server,
    port: int,
    memory: Memory,
    plans: list[Plan],
    start_pose: list[float],
    rate: float,
    seconds: float,
    design: str,
) -> dict[str, Any]:
    rss_start = server.rss_mib()
    protocol = f"viser-v{importlib.metadata.version('viser')}"
    clients = [Client(i, plan, (7 * i) % len(plan.angles)) for i, plan in enumerate(plans)]  # clients of one joint apart
    for client in clients:  # the first change must show other verdicts than the start pose
        if client.plan.texts[client.plan.angles[client.phase]] == client.plan.start_text:
            client.phase = (client.phase + 1) % len(client.plan.angles)
    await asyncio.gather(*(c.open(f"ws://127.0.0.1:{port}", protocol) for c in clients))
    opened = sum(not c.errors for c in clients)
    deadline = time.perf_counter() + READY_TIMEOUT
    while (await server.ask("count"))["tabs"] < opened and time.perf_counter() < deadline:
        await asyncio.sleep(0.2)  # the tab is the server's once its session and panels are all built
    ready = [c for c in clients if c.is_ready and not c.errors]
    for client in ready:
        await client.choose_joint()
    await asyncio.sleep(1.0)  # the joints chosen before the first angle
    rss_connected = server.rss_mib()

    start = time.perf_counter() + 0.2
    await asyncio.gather(*(c.drive(start, seconds, rate, c.index / len(clients)) for c in ready))
    end = time.perf_counter()
    queued_at_end = (await server.ask("count"))["queued"]
    await asyncio.gather(*(c.settle(SETTLE_TIMEOUT) for c in ready))
    sessions = (await server.ask("sessions"))["sessions"]
    queued_at_close = (await server.ask("count"))["queued"]

    for client in clients:
        await client.close()
    closed = time.perf_counter()
    count = await server.ask("count")
    while (count["tabs"] or count["clients"]) and time.perf_counter() - closed < DISCONNECT_TIMEOUT:
        await asyncio.sleep(0.1)
        count = await server.ask("count")
    disconnect_s = time.perf_counter() - closed
    alive = await server.ask("alive")
    while (alive["tabs"] or alive["sessions"]) and time.perf_counter() - closed < DISCONNECT_TIMEOUT:
        await asyncio.sleep(0.5)
        alive = await server.ask("alive")
    await asyncio.sleep(1.0)
    rss_after = server.rss_mib()

    # The checks.
    errors = [e for c in clients for e in c.errors]
    server_stderr = _read(server.stderr)
    warnings = sorted({line.strip() for line in server_stderr.splitlines() if "Warning:" in line})
    tracebacks = server_stderr.count("Traceback")
    if tracebacks:
        errors.append(
            f"the server printed {tracebacks} tracebacks, the first: " + server_stderr[server_stderr.index("Traceback") :][:600]
        )
    isolation = _isolation(ready, sessions, start_pose) + [f for c in clients for f in c.foreign]
    mem = _memory(memory.between(start, end), start, seconds)
    growth = [mem["second_half_growth_mib"], mem["growth_mib"]]
    memory_ok = all(g is not None and g < MEMORY_LIMIT_MIB for g in growth)
    disconnect_ok = count["tabs"] == 0 and count["clients"] == 0 and alive["tabs"] == 0 and alive["sessions"] == 0
    reasons = []
    if errors:
        reasons.append(f"{len(errors)} errors")
    if isolation:
        reasons.append(f"{len(isolation)} isolation problems")
    if None in growth:
        reasons.append(f"memory not measured: {seconds:g} s of load is too short for thirds of one-second samples")
    elif not memory_ok:
        reasons.append(
            f"memory grows: {mem['second_half_growth_mib']} MiB over the second half (linear fit), "
            f"{mem['growth_mib']} MiB from the middle third to the last (limit {MEMORY_LIMIT_MIB} MiB)"
        )
    if not disconnect_ok:
        reasons.append(
            f"{DISCONNECT_TIMEOUT:.0f} s after all closed, the server holds {count['tabs']} tabs and {count['clients']} viser "
            f"clients, and {alive['tabs']} Tab and {alive['sessions']} Session objects are alive"
        )
    latencies = [ms for c in clients for _, ms in c.latencies_ms]
    thirds = [
        [ms for c in clients for t, ms in c.latencies_ms if k * seconds / 3 <= t - start < (k + 1) * seconds / 3]
        for k in range(3)
    ]
    return {
        "design": design,
        "clients": len(clients),
        "clients_ready": len(ready),
        "rate_per_client": rate,
        "seconds": seconds,
        "joints": sorted({c.plan.joint for c in clients}),
        "changes_sent": sum(c.sent for c in clients),
        "verdicts_received": sum(c.verdicts for c in clients),
        "changes_acknowledged": len(latencies) + sum(c.shown_late for c in clients),
        "acknowledged_by_the_verdict_shown": sum(c.shown_late for c in clients),
        "changes_unacknowledged": sum(c.unacknowledged for c in clients),
        "latency_ms": _latency(latencies),
        "latency_ms_median_by_third": [round(statistics.median(t), 1) if t else None for t in thirds],  # does it drift?
        "server_verdict_ms_last": _latency([s["last_latency_ms"] for s in sessions]),
        "rss_mib": {
            "start": round(rss_start, 1),
            "connected": round(rss_connected, 1),
            **mem,
            "after_disconnect": round(rss_after, 1),
            "samples": [round(m, 1) for _, m in memory.between(start, end)],
        },
        "sessions_left_after_disconnect": count["tabs"],
        "viser_clients_left_after_disconnect": count["clients"],
        "objects_alive_after_disconnect": alive,  # Tab and Session objects left in the server's memory
        "disconnect_s": round(disconnect_s, 2),
        "server_callbacks_queued": {"end_of_load": queued_at_end, "at_disconnect": queued_at_close},
        "server_warnings": _listed(warnings),
        "errors": _listed(errors),
        "isolation_problems": _listed(isolation),
        "checks": {"errors": not errors, "isolation": not isolation, "memory": memory_ok, "disconnect": disconnect_ok},
        "passed": not reasons,
        "reasons": reasons,
    }


def _read(file: IO[bytes]) -> str:
    at = file.tell()
    file.seek(0)
    text = file.read().decode(errors="replace")
    file.seek(at)
    return text


def run_load(clients: int = 20, rate: float = 10.0, seconds: float = 60.0, design: str = DESIGN) -> dict[str, Any]:
    """Run the load test; its figures and checks (``result["passed"]``, ``result["checks"]``, ``result["reasons"]``).

    The gallery's thumbnails are drawn first (into the cache the server reads), so that the load measured is
    the pages' changes, not a first visit's pictures."""
    _warm_thumbnails()
    return asyncio.run(_load(clients, rate, seconds, design))


def _warm_thumbnails() -> None:
    from modcad.errors import ModcadError
    from modcad.studio.thumbnails import thumbnail

    with tempfile.TemporaryDirectory() as workspace:
        session = Session(Path(workspace), "module")
        for name in session.designs():
            with contextlib.suppress(ModcadError):  # a design that does not load has no picture
                thumbnail(session.load_design(name), name)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0] if __doc__ else None)
    parser.add_argument("--clients", type=int, default=20)
    parser.add_argument("--rate", type=float, default=10.0, help="changes per second per client")
    parser.add_argument("--seconds", type=float, default=60.0)
    args = parser.parse_args()
    result = run_load(args.clients, args.rate, args.seconds)
    print(json.dumps(result, indent=2))
    sys.exit(0 if result["passed"] else 1)


if __name__ == "__main__":
    main()

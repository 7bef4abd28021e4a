"""Shared parts of the view's tests: a `cellguard view` process, a Foxglove WebSocket client written from
the protocol's description (python3-websockets), the log's cycles from `cellguard export`, and the
robot's geometry from the URDF and `cellguard kinematics`."""
import asyncio
import csv
import json
import math
import os
import re
import select
import signal
import struct
import subprocess
import xml.etree.ElementTree as ET

import websockets

SUBPROTOCOLS = ("foxglove.websocket.v1", "foxglove.sdk.v1")


class Failures:
    def __init__(self):
        self.items = []

    def check(self, condition, what):
        if not condition:
            self.items.append(what)
            print("FAIL:", what, flush=True)
        return condition

    def exit_code(self):
        if self.items:
            print(f"{len(self.items)} checks failed")
            return 1
        print("all checks passed")
        return 0


class ViewProcess:
    """`cellguard view LOG ...` on a free loopback port; the port from its first line."""

    def __init__(self, cellguard, log, *args):
        self.proc = subprocess.Popen([cellguard, "view", log, "--listen", "127.0.0.1:0", *args],
                                     stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
        ready, _, _ = select.select([self.proc.stdout], [], [], 20)
        line = self.proc.stdout.readline() if ready else ""
        match = re.search(r"http://127\.0\.0\.1:(\d+)/", line)
        if not match:
            self.proc.kill()
            raise RuntimeError(f"cellguard view did not print its address: {line!r} {self.proc.stderr.read()}")
        self.port = int(match.group(1))
        self.first_line = line

    def stop(self):
        self.proc.send_signal(signal.SIGINT)
        try:
            _, err = self.proc.communicate(timeout=10)
        except subprocess.TimeoutExpired:
            self.proc.kill()
            raise
        return self.proc.returncode, err


def decode_message(frame):
    """Message data (opcode 1): subscription id, timestamp (ns), JSON payload."""
    if len(frame) < 13 or frame[0] != 1:
        raise ValueError(f"not a message data frame: {frame[:16]!r}")
    subscription, timestamp = struct.unpack_from("<IQ", frame, 1)
    return subscription, timestamp, json.loads(frame[13:].decode("utf-8"))


async def open_client(port, subprotocols=("foxglove.websocket.v1",), **options):
    ws = await websockets.connect(f"ws://127.0.0.1:{port}/", subprotocols=list(subprotocols),
                                  max_size=1 << 24, open_timeout=10, **options)
    info = json.loads(await asyncio.wait_for(ws.recv(), 5))
    advertise = json.loads(await asyncio.wait_for(ws.recv(), 5))
    return ws, info, advertise


async def subscribe(ws, advertise, topics, first_id=10):
    """Subscribes to the named topics; returns {subscription id: topic}."""
    by_topic = {c["topic"]: c["id"] for c in advertise["channels"]}
    subscriptions = {}
    request = []
    for i, topic in enumerate(topics):
        subscriptions[first_id + i] = topic
        request.append({"id": first_id + i, "channelId": by_topic[topic]})
    await ws.send(json.dumps({"op": "subscribe", "subscriptions": request}))
    return subscriptions


async def same_cycle(ws, subscriptions, timeout=5.0):
    """Reads until every subscribed topic has a message of one timestamp; returns (timestamp, {topic: msg})."""
    seen = {}
    loop = asyncio.get_running_loop()
    end = loop.time() + timeout
    while loop.time() < end:
        frame = await asyncio.wait_for(ws.recv(), end - loop.time())
        if isinstance(frame, str):
            continue
        subscription, timestamp, payload = decode_message(frame)
        seen.setdefault(timestamp, {})[subscriptions[subscription]] = payload
        if len(seen[timestamp]) == len(subscriptions):
            return timestamp, seen[timestamp]
    raise TimeoutError("no cycle with every subscribed topic")


def export_rows(cellguard, log, workdir):
    out = os.path.join(workdir, "export.csv")
    subprocess.run([cellguard, "export", log, "--csv", out], check=True, capture_output=True)
    with open(out, newline="") as f:
        return list(csv.DictReader(f))


def kinematics(cellguard, q):
    text = subprocess.run([cellguard, "kinematics", "--json", "--q=" + ",".join(repr(v) for v in q)],
                          check=True, capture_output=True, text=True).stdout
    return {f["name"]: (f["position"], f["rotation"]) for f in json.loads(text)["frames"]}


def rpy_matrix(r, p, y):
    cr, sr, cp, sp, cy, sy = math.cos(r), math.sin(r), math.cos(p), math.sin(p), math.cos(y), math.sin(y)
    return [[cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr],
            [sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr],
            [-sp, cp * sr, cp * cr]]


def apply(rotation, v):
    return [sum(rotation[i][k] * v[k] for k in range(3)) for i in range(3)]


def transform(frame, v):
    position, rotation = frame
    return [a + b for a, b in zip(position, apply(rotation, v))]


def urdf_capsules(urdf):
    """{link: [(a, b, radius)]} in the link's frame: a cylinder's axis ends, or a sphere's centre twice."""
    capsules = {}
    for link in ET.parse(urdf).getroot().findall("link"):
        for collision in link.findall("collision"):
            origin = collision.find("origin")
            xyz = [float(v) for v in origin.get("xyz", "0 0 0").split()] if origin is not None else [0, 0, 0]
            rpy = [float(v) for v in origin.get("rpy", "0 0 0").split()] if origin is not None else [0, 0, 0]
            geometry = collision.find("geometry")
            cylinder, sphere = geometry.find("cylinder"), geometry.find("sphere")
            if cylinder is not None:
                half = apply(rpy_matrix(*rpy), [0, 0, float(cylinder.get("length")) / 2])
                a = [x - h for x, h in zip(xyz, half)]
                b = [x + h for x, h in zip(xyz, half)]
                capsules.setdefault(link.get("name"), []).append((a, b, float(cylinder.get("radius"))))
            elif sphere is not None:
                capsules.setdefault(link.get("name"), []).append((xyz, xyz, float(sphere.get("radius"))))
    return capsules


def distance(a, b):
    return math.dist([a["x"], a["y"], a["z"]], b)

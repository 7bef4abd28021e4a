#!/usr/bin/env python3
"""The view server against an independent Foxglove WebSocket client (python3-websockets): subprotocols,
serverInfo and advertisements, subscriptions and message frames, the scene against the log's cycle (the
capsules' ends against the URDF and `cellguard kinematics`, each beam's end against the spot's reading), and
the faults: an unknown subprotocol, clients past max_clients, a client that stops reading, 100 connects in a
row, malformed frames.

usage: view_protocol_test.py CELLGUARD CONFIG_DIR WORKDIR"""
import asyncio
import json
import math
import os
import socket
import subprocess
import sys
import tempfile
import time

import websockets

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from view_support import (Failures, ViewProcess, apply, decode_message, distance, export_rows, kinematics,  # noqa: E402
                          open_client, same_cycle, subscribe, transform, urdf_capsules)

TOPICS = ["/cell/scene", "/cell/state", "/cell/spots"]
RESOLUTION = 2e-6  # m: the scene's positions are rounded to 1 um (docs/view.md), each of three coordinates
START_S = 5.0  # the cycle the paused view shows (walk-by: a person beside the robot)


def segment_distance(p, a, b):
    p, a, b = ([v["x"], v["y"], v["z"]] for v in (p, a, b))
    ab = [y - x for x, y in zip(a, b)]
    length2 = sum(v * v for v in ab)
    t = 0.0 if length2 == 0 else max(0.0, min(1.0, sum((pi - ai) * v for pi, ai, v in zip(p, a, ab)) / length2))
    return math.dist(p, [ai + t * v for ai, v in zip(a, ab)])


def load_spot_table(path):
    import yaml
    with open(path) as f:
        return yaml.safe_load(f)["spots"]


async def negotiation(f, port):
    for protocol in ("foxglove.websocket.v1", "foxglove.sdk.v1"):
        ws, info, advertise = await open_client(port, [protocol])
        f.check(ws.subprotocol == protocol, f"{protocol}: the server answered {ws.subprotocol}")
        f.check(info.get("op") == "serverInfo" and isinstance(info.get("capabilities"), list),
                f"{protocol}: first message is serverInfo with capabilities: {info}")
        f.check(advertise.get("op") == "advertise", f"{protocol}: second message is advertise")
        channels = {c["topic"]: c for c in advertise.get("channels", [])}
        f.check(sorted(channels) == sorted(TOPICS), f"{protocol}: advertised topics {sorted(channels)}")
        for topic, channel in channels.items():
            f.check(channel["encoding"] == "json" and channel["schemaEncoding"] == "jsonschema",
                    f"{topic}: json with a JSON schema")
            schema = json.loads(channel["schema"])
            f.check(schema.get("type") == "object", f"{topic}: the schema is a JSON schema of an object")
        f.check(channels["/cell/scene"]["schemaName"] == "foxglove.SceneUpdate", "/cell/scene is a SceneUpdate")
        await ws.close()
    # A client that lists an unknown protocol before a known one gets the known one.
    ws, _, _ = await open_client(port, ["example.unknown", "foxglove.websocket.v1"])
    f.check(ws.subprotocol == "foxglove.websocket.v1", "the known subprotocol of a list is chosen")
    await ws.close()
    for offered in (["example.unknown"], []):
        try:
            ws = await websockets.connect(f"ws://127.0.0.1:{port}/", subprotocols=offered, open_timeout=5)
            f.check(False, f"a client offering {offered} was accepted with {ws.subprotocol}")
            await ws.close()
        except websockets.exceptions.InvalidStatusCode as e:
            f.check(e.status_code == 400, f"refused with HTTP 400, not {e.status_code}")


async def scene_against_log(f, port, cellguard, config_dir, rows):
    ws, _, advertise = await open_client(port, ["foxglove.sdk.v1"])
    subscriptions = await subscribe(ws, advertise, TOPICS)
    timestamp, messages = await same_cycle(ws, subscriptions)
    state, spots, scene = messages["/cell/state"], messages["/cell/spots"], messages["/cell/scene"]
    f.check(abs(timestamp * 1e-9 - state["time_s"]) < 1e-6, "the frame's timestamp is the cycle's time")
    row = next((r for r in rows if abs(float(r["t"]) - state["time_s"]) < 1e-9), None)
    if not f.check(row is not None, f"a cycle of the log at t = {state['time_s']}"):
        return
    f.check(abs(state["time_s"] - START_S) <= 0.004, f"the paused view shows t = {START_S}: {state['time_s']}")
    f.check(state["level"] == row["level"], f"level {state['level']} against the log's {row['level']}")
    f.check(math.isclose(state["cdf_n"], float(row["cdf_n"]), rel_tol=1e-6, abs_tol=1e-12), "cdf_n as logged")
    q = state["q"]
    for i in range(6):
        f.check(abs(q[i] - float(row[f"q_measured{i + 1}"])) < 1e-6, f"q{i + 1} as logged")

    # The capsules: each end against the URDF's collision geometry moved by `cellguard kinematics`.
    frames = kinematics(cellguard, q)
    capsules = urdf_capsules(os.path.join(config_dir, "robots", "irb140.urdf"))
    entities = {e["id"]: e for e in scene["entities"]}
    checked = 0
    for e in scene["entities"]:
        meta = {m["key"]: m["value"] for m in e["metadata"]}
        if meta.get("kind") != "link":
            continue
        expected = capsules.get(meta["frame"], [])
        f.check(len(e["cylinders"]) == 1 and len(e["spheres"]) == 2, f"{e['id']}: a cylinder and two spheres")
        ends = [s["pose"]["position"] for s in e["spheres"]]
        match = any(distance(ends[0], transform(frames[meta["frame"]], a)) < RESOLUTION and
                    distance(ends[1], transform(frames[meta["frame"]], b)) < RESOLUTION and
                    abs(e["spheres"][0]["size"]["x"] - 2 * r) < RESOLUTION for a, b, r in expected)
        f.check(match, f"{e['id']} ({meta['frame']}): ends {ends} against the URDF at q")
        checked += 1
    f.check(checked == sum(len(v) for v in capsules.values()), f"every URDF capsule drawn ({checked})")
    tool = entities.get("tool")
    if f.check(tool is not None, "the tool is drawn"):
        ends = [s["pose"]["position"] for s in tool["spheres"]]
        f.check(distance(ends[0], frames["tool0"][0]) < RESOLUTION and distance(ends[1], frames["tcp"][0]) < RESOLUTION,
                "the tool runs from tool0 to the TCP")
    colour = state["level_colour"]
    rgb = [int(colour[i:i + 2], 16) / 255 for i in (1, 3, 5)]
    body = entities["capsule/0"]["cylinders"][0]["color"]
    f.check(all(abs(body[k] - v) < 1e-4 for k, v in zip("rgb", rgb)), "the robot in the level's colour")

    # The beams: from the spot's pose on its link along its direction, to its reading or its full range.
    table = load_spot_table(os.path.join(config_dir, "spots", "irb140-22.yaml"))
    readings = 0
    for i, spot in enumerate(table):
        e = entities.get(f"spot/{spot['id']}")
        if not f.check(e is not None, f"spot {spot['id']} drawn"):
            continue
        start, end = e["lines"][0]["points"]
        link = frames[spot["link"]]
        origin = transform(link, spot["xyz"])
        norm = math.sqrt(sum(v * v for v in spot["direction"]))
        direction = apply(link[1], [v / norm for v in spot["direction"]])
        logged = row[f"d{i + 1}"]
        reach = float(logged) if logged != "" else 0.80  # detection.max_range of the shipped file
        f.check(distance(start, origin) < RESOLUTION, f"spot {spot['id']}: the beam starts at the spot")
        f.check(distance(end, [o + reach * d for o, d in zip(origin, direction)]) < RESOLUTION,
                f"spot {spot['id']}: the beam ends at its reading {logged or 'none (full range)'}")
        readings += logged != ""
        sent = spots["spots"][i]
        f.check(sent["id"] == spot["id"], "the spots in the table's order")
        f.check((sent["distance_m"] is None) == (logged == "") and
                (logged == "" or abs(sent["distance_m"] - float(logged)) < 1e-9),
                f"spot {spot['id']}: /cell/spots distance {sent['distance_m']} against {logged!r}")
        meta = {m["key"]: m["value"] for m in e["metadata"]}
        f.check(meta["fate"] == sent["fate"], f"spot {spot['id']}: the beam's fate is the spot's")
    f.check(readings > 0, "the cycle has readings to check")

    # The simulated people where the simulator had them: a beam whose simulated ray met a person (the
    # log's truth) reads about the distance to the surface of one of the drawn bodies.
    people = entities["people"]
    bodies = [(s1["pose"]["position"], s2["pose"]["position"], s1["size"]["x"] / 2)
              for s1, s2 in zip(people["spheres"][0::2], people["spheres"][1::2])]
    f.check(len(people["cylinders"]) == len(bodies) and len(bodies) % 8 == 0 and bodies,
            f"the simulated people as capsules: {len(bodies)}")
    near_person, gaps = 0, []
    for i, spot in enumerate(table):
        if not row[f"truth{i + 1}"].startswith("person") or row[f"d{i + 1}"] == "":
            continue
        end = entities[f"spot/{spot['id']}"]["lines"][0]["points"][1]
        gap = min(segment_distance(end, a, b) - r for a, b, r in bodies)
        f.check(abs(gap) < 0.1, f"spot {spot['id']} reads a person {gap:+.3f} m from a drawn body's surface")
        near_person += 1
        gaps.append(gap)
    f.check(near_person > 0, "the cycle has a beam that meets a person")
    print(f"{near_person} beams meet a person; their readings lie {', '.join(f'{g * 1000:+.0f}' for g in gaps)} mm "
          f"from the surface of a drawn body")
    print(f"scene at t = {state['time_s']:.3f} s: level {state['level']}, {checked} capsules, "
          f"{len(table)} beams ({readings} with a reading); {len(json.dumps(scene))} bytes of JSON")

    # Unsubscribe: the scene stops, the state goes on.
    scene_id = next(k for k, v in subscriptions.items() if v == "/cell/scene")
    await ws.send(json.dumps({"op": "unsubscribe", "subscriptionIds": [scene_id]}))
    await count_messages(ws, 0.3)  # what was in flight
    got = set()
    end = time.monotonic() + 0.5
    while time.monotonic() < end:
        frame = await asyncio.wait_for(ws.recv(), 2)
        if isinstance(frame, bytes):
            got.add(decode_message(frame)[0])
    f.check(scene_id not in got and len(got) == 2, f"after unsubscribe: subscriptions {sorted(got)}")

    # Read-only: what would change something is answered with an error status, and nothing else happens.
    await ws.send(json.dumps({"op": "setParameters", "parameters": [{"name": "x", "value": 1}]}))
    status = None
    end = time.monotonic() + 2
    while status is None and time.monotonic() < end:
        frame = await asyncio.wait_for(ws.recv(), 2)
        if isinstance(frame, str):
            status = json.loads(frame)
    f.check(status is not None and status["op"] == "status" and status["level"] == 2,
            f"setParameters refused with an error status: {status}")
    await ws.close()


async def playback(f, port):
    ws, _, advertise = await open_client(port)
    subscriptions = await subscribe(ws, advertise, ["/cell/state"])
    await ws.send(json.dumps({"op": "cellguard.playback", "action": "seek", "time_s": 1.5}))
    await asyncio.sleep(0.2)
    _, messages = await same_cycle(ws, subscriptions)
    _, messages = await same_cycle(ws, subscriptions)
    f.check(abs(messages["/cell/state"]["time_s"] - 1.5) <= 0.004, f"seek to 1.5 s: {messages['/cell/state']['time_s']}")
    f.check(messages["/cell/state"]["replay"]["playing"] is False, "still paused after the seek")
    await ws.send(json.dumps({"op": "cellguard.playback", "action": "play"}))
    end = time.monotonic() + 3
    playing_at = None
    while time.monotonic() < end and playing_at is None:  # what was queued before the play comes first
        _, messages = await same_cycle(ws, subscriptions)
        state = messages["/cell/state"]
        if state["replay"]["playing"] and state["time_s"] > 1.6:
            playing_at = state["time_s"]
    f.check(playing_at is not None, "play: the log's time runs on")
    await ws.send(json.dumps({"op": "cellguard.playback", "action": "pause"}))
    await ws.send(json.dumps({"op": "cellguard.playback", "action": "seek", "time_s": START_S}))
    await ws.close()


async def max_clients(f, port):
    clients = [await open_client(port) for _ in range(4)]
    try:
        ws = await websockets.connect(f"ws://127.0.0.1:{port}/", subprotocols=["foxglove.websocket.v1"])
        f.check(False, "a fifth client was accepted")
        await ws.close()
    except websockets.exceptions.InvalidStatusCode as e:
        f.check(e.status_code == 503, f"the fifth client refused with 503, not {e.status_code}")
    await clients[0][0].close()
    await asyncio.sleep(0.2)
    ws, _, _ = await open_client(port)
    f.check(ws.open, "a client is taken again once one has gone")
    await ws.close()
    for c in clients[1:]:
        await c[0].close()


def raw_upgrade(port, rcvbuf=None):
    """A WebSocket handshake by hand; returns the socket and whatever came after the 101 answer."""
    s = socket.socket()
    if rcvbuf:
        s.setsockopt(socket.SOL_SOCKET, socket.SO_RCVBUF, rcvbuf)
    s.connect(("127.0.0.1", port))
    s.sendall(b"GET / HTTP/1.1\r\nHost: 127.0.0.1\r\nUpgrade: websocket\r\nConnection: Upgrade\r\n"
              b"Sec-WebSocket-Key: dGhlIHNhbXBsZSBub25jZQ==\r\nSec-WebSocket-Version: 13\r\n"
              b"Sec-WebSocket-Protocol: foxglove.websocket.v1\r\n\r\n")
    data = b""
    while b"\r\n\r\n" not in data:
        data += s.recv(4096)
    head, rest = data.split(b"\r\n\r\n", 1)
    assert head.startswith(b"HTTP/1.1 101"), head
    return s, rest


def masked_text(text):
    payload = text.encode()
    mask = b"\x01\x02\x03\x04"
    assert len(payload) < 126
    return bytes([0x81, 0x80 | len(payload)]) + mask + bytes(b ^ mask[i % 4] for i, b in enumerate(payload))


def closed_by_server(s, timeout):
    """Reads (and drops) until the server closes the connection; False when it is still open at the end."""
    s.settimeout(0.5)
    end = time.monotonic() + timeout
    while time.monotonic() < end:
        try:
            if not s.recv(1 << 20):
                return True
        except socket.timeout:
            continue
        except ConnectionResetError:
            return True
    return False


async def count_messages(ws, seconds):
    """Message frames received in `seconds`, and the longest gap between two."""
    count, last, gap = 0, time.monotonic(), 0.0
    end = last + seconds
    while time.monotonic() < end:
        try:
            frame = await asyncio.wait_for(ws.recv(), max(0.01, end - time.monotonic()))
        except asyncio.TimeoutError:
            break
        if isinstance(frame, bytes):
            now = time.monotonic()
            gap, last, count = max(gap, now - last), now, count + 1
    return count, gap


async def stuck_client(f, port):
    watcher, _, advertise = await open_client(port)
    await subscribe(watcher, advertise, ["/cell/state"])
    s, _ = raw_upgrade(port, rcvbuf=16 * 1024)
    by_topic = {c["topic"]: c["id"] for c in advertise["channels"]}
    s.sendall(masked_text(json.dumps({"op": "subscribe", "subscriptions": [{"id": 1, "channelId": by_topic["/cell/scene"]}]})))
    started = time.monotonic()
    count, gap = await count_messages(watcher, 4.0)  # the stuck client reads nothing meanwhile
    f.check(count >= 60 and gap < 0.5, f"another client is served on while one does not read: {count} frames, "
            f"longest gap {gap:.3f} s")
    dropped = closed_by_server(s, 6.0)
    f.check(dropped, "a client that stopped reading is dropped")
    print(f"stuck client: dropped within {time.monotonic() - started:.1f} s; the other got {count} frames in 4 s, "
          f"longest gap {gap * 1000:.0f} ms")
    s.close()
    await watcher.close()


async def hundred_connects(f, port):
    started = time.monotonic()
    for i in range(100):
        if i % 2 == 0:
            ws, info, _ = await open_client(port, [("foxglove.websocket.v1", "foxglove.sdk.v1")[i % 4 // 2]])
            f.check(info["op"] == "serverInfo", f"connect {i}: serverInfo")
            await ws.close()
        else:
            s, _ = raw_upgrade(port)  # gone without a closing handshake
            s.close()
    elapsed = time.monotonic() - started
    await asyncio.sleep(0.3)
    ws, _, advertise = await open_client(port)
    subscriptions = await subscribe(ws, advertise, ["/cell/state"])
    await same_cycle(ws, subscriptions)
    f.check(True, "served after 100 connects")
    # All four places are free again (a session that was not released would take one).
    more = [await open_client(port) for _ in range(3)]
    f.check(all(c[0].open for c in more), "max_clients places free after 100 connects")
    for c in more:
        await c[0].close()
    await ws.close()
    print(f"100 connects in a row: {elapsed:.2f} s")


async def malformed(f, port):
    ws, _, advertise = await open_client(port)
    for bad in ("{not json", "[1, 2]", json.dumps({"op": 7}), json.dumps({"op": "subscribe", "subscriptions": 3}),
                json.dumps({"op": "subscribe", "subscriptions": [{"id": -1, "channelId": 1}]}),
                json.dumps({"op": "subscribe", "subscriptions": [{"id": 1, "channelId": 99}]})):
        await ws.send(bad)
        answer = json.loads(await asyncio.wait_for(ws.recv(), 2))
        f.check(answer["op"] == "status" and answer["level"] == 2, f"{bad!r}: an error status ({answer})")
    await ws.send(b"\x02binary")
    answer = json.loads(await asyncio.wait_for(ws.recv(), 2))
    f.check(answer["op"] == "status", "a binary client message: an error status")
    subscriptions = await subscribe(ws, advertise, ["/cell/state"])
    await same_cycle(ws, subscriptions)
    f.check(True, "the client is served on after malformed messages")

    # A frame that breaks the WebSocket rules (unmasked, reserved opcode), an oversized one, garbage for
    # HTTP: that connection ends, the server goes on.
    for name, data in (("an unmasked frame", b"\x81\x05hello"), ("a reserved opcode", b"\x83\x80\x00\x00\x00\x00"),
                       ("a 1 MiB message", b"\x81\xff" + (1 << 20).to_bytes(8, "big") + b"\0\0\0\0" + b"a" * 65536)):
        s, _ = raw_upgrade(port)
        s.sendall(data)
        f.check(closed_by_server(s, 5.0), f"{name}: the connection is closed")
        s.close()
    s = socket.create_connection(("127.0.0.1", port))
    s.sendall(b"\x16\x03\x01 not http at all\r\n\r\n")
    f.check(closed_by_server(s, 7.0), "garbage instead of HTTP: the connection is closed")
    s.close()
    count, _ = await count_messages(ws, 0.5)
    f.check(count > 0, "the first client is still served")
    await ws.close()


def http_get(port, path):
    s = socket.create_connection(("127.0.0.1", port))
    s.sendall(f"GET {path} HTTP/1.1\r\nHost: x\r\n\r\n".encode())
    data = b""
    while True:
        chunk = s.recv(1 << 20)
        if not chunk:
            break
        data += chunk
    s.close()
    head, _, body = data.partition(b"\r\n\r\n")
    return head.split(b"\r\n")[0].decode(), body


def main():
    cellguard, config_dir, workdir = sys.argv[1], sys.argv[2], sys.argv[3]
    os.makedirs(workdir, exist_ok=True)
    f = Failures()
    log = os.path.join(workdir, "view.log")
    subprocess.run([cellguard, "simulate", "--scenario", os.path.join(config_dir, "scenarios", "walk-by.yaml"),
                    "--duration", "7", "--out", log, "--quiet"], check=True, capture_output=True)
    rows = export_rows(cellguard, log, workdir)
    view = ViewProcess(cellguard, log, "--paused", "--start", str(START_S))
    try:
        status, body = http_get(view.port, "/")
        f.check(status.endswith("200 OK") and b"three.min.js" in body, f"GET / is the page ({status})")
        status, body = http_get(view.port, "/three/three.min.js")
        f.check(status.endswith("200 OK") and len(body) > 100000, f"three.js from libjs-three ({status})")
        status, _ = http_get(view.port, "/../etc/passwd")
        f.check(status.endswith("404 Not Found"), f"nothing else is served ({status})")

        async def run():
            for part in (negotiation, lambda f, port: scene_against_log(f, port, cellguard, config_dir, rows),
                         playback, max_clients, stuck_client, hundred_connects, malformed):
                started = time.monotonic()
                await part(f, view.port)
                print(f"  ({time.monotonic() - started:.1f} s)")
        asyncio.run(run())
    finally:
        code, err = view.stop()
    f.check(code == 0, f"cellguard view exits 0 on SIGINT ({code}): {err}")
    f.check("dropped" in err, f"the summary line: {err.strip()}")
    print(err.strip())
    return f.exit_code()


if __name__ == "__main__":
    sys.exit(main())

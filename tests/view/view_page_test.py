#!/usr/bin/env python3
"""The view's page in a real browser: headless Chromium loads http://.../ from a running `cellguard view`
(paused at a cycle where a spot sees a person), and the test reads the page through the DevTools protocol:
the level as text, and in a screenshot the robot in the level's colour and a beam in the person colour.

usage: view_page_test.py CELLGUARD CONFIG_DIR WORKDIR [--save-screenshot PNG]"""
import asyncio
import base64
import colorsys
import glob
import json
import os
import shutil
import subprocess
import sys
import tempfile
import time
import zlib

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from view_support import Failures, ViewProcess, open_client, same_cycle, subscribe  # noqa: E402

import websockets  # noqa: E402

PERSON = "#ff00ff"


def read_png(data):
    """RGB rows of an 8-bit RGB or RGBA PNG (what Chromium writes), without an imaging library."""
    assert data[:8] == b"\x89PNG\r\n\x1a\n"
    pos, chunks, width, height, channels = 8, b"", 0, 0, 0
    while pos < len(data):
        length = int.from_bytes(data[pos:pos + 4], "big")
        kind = data[pos + 4:pos + 8]
        body = data[pos + 8:pos + 8 + length]
        if kind == b"IHDR":
            width, height = int.from_bytes(body[0:4], "big"), int.from_bytes(body[4:8], "big")
            assert body[8] == 8 and body[9] in (2, 6), "8-bit RGB(A)"
            channels = 3 if body[9] == 2 else 4
        elif kind == b"IDAT":
            chunks += body
        pos += 12 + length
    raw = zlib.decompress(chunks)
    stride = width * channels
    rows, previous = [], bytearray(stride)
    i = 0
    for _ in range(height):
        kind, line = raw[i], bytearray(raw[i + 1:i + 1 + stride])
        i += 1 + stride
        for x in range(stride):
            left = line[x - channels] if x >= channels else 0
            up = previous[x]
            corner = previous[x - channels] if x >= channels else 0
            if kind == 1:
                line[x] = (line[x] + left) & 255
            elif kind == 2:
                line[x] = (line[x] + up) & 255
            elif kind == 3:
                line[x] = (line[x] + (left + up) // 2) & 255
            elif kind == 4:
                p = left + up - corner
                pa, pb, pc = abs(p - left), abs(p - up), abs(p - corner)
                line[x] = (line[x] + (left if pa <= pb and pa <= pc else up if pb <= pc else corner)) & 255
        rows.append([tuple(line[x:x + 3]) for x in range(0, stride, channels)])
        previous = line
    return rows


def hue_of(hex_colour):
    r, g, b = (int(hex_colour[i:i + 2], 16) / 255 for i in (1, 3, 5))
    return colorsys.rgb_to_hsv(r, g, b)[0]


def pixels_of_hue(rows, hue, top):
    """Saturated pixels (shaded or not) of this hue below the page's bar."""
    count = 0
    for row in rows[top:]:
        for r, g, b in row[::2]:
            h, s, v = colorsys.rgb_to_hsv(r / 255, g / 255, b / 255)
            if s > 0.6 and v > 0.25 and min(abs(h - hue), 1 - abs(h - hue)) < 0.025:
                count += 1
    return count


async def find_person_cycle(port):
    """Seeks through the paused log until /cell/spots has a spot whose fate is person."""
    ws, _, advertise = await open_client(port)
    subscriptions = await subscribe(ws, advertise, ["/cell/state", "/cell/spots"])
    _, messages = await same_cycle(ws, subscriptions)
    replay = messages["/cell/state"]["replay"]
    t = replay["start_s"]
    while t <= replay["end_s"]:
        await ws.send(json.dumps({"op": "cellguard.playback", "action": "seek", "time_s": t}))
        for _ in range(3):  # the seek takes effect at the next tick
            _, messages = await same_cycle(ws, subscriptions)
            if abs(messages["/cell/state"]["time_s"] - t) <= 0.004:
                break
        if any(s["fate"] == "person" for s in messages["/cell/spots"]["spots"]):
            await ws.close()
            return messages["/cell/state"]
        t += 0.1
    await ws.close()
    return None


async def devtools(port, url, f, screenshot_path):
    async def call(ws, method, params=None, counter=[0]):
        counter[0] += 1
        await ws.send(json.dumps({"id": counter[0], "method": method, "params": params or {}}))
        while True:
            answer = json.loads(await asyncio.wait_for(ws.recv(), 30))
            if answer.get("id") == counter[0]:
                return answer.get("result", {})

    import urllib.request
    targets = json.load(urllib.request.urlopen(f"http://127.0.0.1:{port}/json"))
    page = next(t for t in targets if t["type"] == "page")
    async with websockets.connect(page["webSocketDebuggerUrl"], max_size=1 << 26) as ws:
        await call(ws, "Page.navigate", {"url": url})
        state = {}
        end = time.monotonic() + 30
        while time.monotonic() < end:
            result = await call(ws, "Runtime.evaluate", {
                "expression": "JSON.stringify({scenes: window.cellguard ? window.cellguard.scenes : 0, "
                              "level: document.getElementById('level') ? document.getElementById('level').textContent : '', "
                              "colour: document.getElementById('level') ? getComputedStyle(document.getElementById('level')).backgroundColor : ''})",
                "returnByValue": True})
            state = json.loads(result.get("result", {}).get("value", "{}"))
            if state.get("scenes", 0) >= 5:
                break
            await asyncio.sleep(0.2)
        await asyncio.sleep(0.5)  # a few frames more
        shot = await call(ws, "Page.captureScreenshot", {"format": "png"})
        data = base64.b64decode(shot["data"])
        with open(screenshot_path, "wb") as out:
            out.write(data)
        return state, data


def main():
    cellguard, config_dir, workdir = sys.argv[1], sys.argv[2], sys.argv[3]
    save = sys.argv[sys.argv.index("--save-screenshot") + 1] if "--save-screenshot" in sys.argv else None
    os.makedirs(workdir, exist_ok=True)
    chromium = shutil.which("chromium")
    if chromium is None:
        print("chromium is not installed (tools/install-deps)")
        return 1
    f = Failures()
    log = os.path.join(workdir, "page.log")
    subprocess.run([cellguard, "simulate", "--scenario", os.path.join(config_dir, "scenarios", "walk-by.yaml"),
                    "--duration", "7", "--out", log, "--quiet"], check=True, capture_output=True)
    view = ViewProcess(cellguard, log, "--paused")
    profile = tempfile.mkdtemp(prefix="cellguard-chromium-", dir=workdir)
    browser = None
    try:
        started = time.monotonic()
        state = asyncio.run(find_person_cycle(view.port))
        print(f"  (the search: {time.monotonic() - started:.1f} s)")
        if not f.check(state is not None, "the log has a cycle where a spot sees a person"):
            return f.exit_code()
        print(f"person seen at t = {state['time_s']:.3f} s, level {state['level']}")
        browser = subprocess.Popen(
            [chromium, "--headless", "--no-sandbox", "--disable-gpu-sandbox", "--use-gl=angle",
             "--use-angle=swiftshader", "--enable-unsafe-swiftshader", "--window-size=1280,800",
             "--hide-scrollbars", "--no-first-run", "--remote-debugging-port=0", f"--user-data-dir={profile}",
             "about:blank"], stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        port_file = os.path.join(profile, "DevToolsActivePort")
        end = time.monotonic() + 30
        while not os.path.exists(port_file) and time.monotonic() < end:
            time.sleep(0.1)
        with open(port_file) as pf:
            devtools_port = int(pf.readline())
        print(f"  (chromium up: {time.monotonic() - started:.1f} s)")
        shot_path = os.path.join(workdir, "view-page.png")
        page_state, png = asyncio.run(devtools(devtools_port, f"http://127.0.0.1:{view.port}/", f, shot_path))
        print(f"  (the page drawn: {time.monotonic() - started:.1f} s)")
        f.check(page_state.get("scenes", 0) >= 5, f"the page drew scenes: {page_state}")
        f.check(page_state.get("level") == state["level"].upper(),
                f"the page shows the level as text: {page_state.get('level')!r}, the log's {state['level']}")
        rows = read_png(png)
        top = 60  # below the bar
        level_colour = state["level_colour"]
        robot = pixels_of_hue(rows, hue_of(level_colour), top)
        person = pixels_of_hue(rows, hue_of(PERSON), top)
        print(f"screenshot {shot_path}: {len(rows[0])}x{len(rows)}, {robot} pixels in the level's colour "
              f"{level_colour}, {person} in the person colour (every second pixel counted)")
        f.check(robot > 2000, f"the robot is drawn in the level's colour {level_colour} ({robot} pixels)")
        f.check(person > 30, f"a beam in the person colour ({person} pixels)")
        if save:
            shutil.copyfile(shot_path, save)
    finally:
        if browser is not None:
            browser.terminate()
            try:
                browser.wait(10)
            except subprocess.TimeoutExpired:
                browser.kill()
        view.stop()
        shutil.rmtree(profile, ignore_errors=True)
    return f.exit_code()


if __name__ == "__main__":
    sys.exit(main())

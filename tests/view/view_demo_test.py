#!/usr/bin/env python3
"""The view of the running daemon: `cellguard demo` prints the view's address, and a Foxglove WebSocket
client gets the live cell there: the robot moving from frame to frame, the level and the spots as the
daemon's status has them.

usage: view_demo_test.py CELLGUARD WORKDIR"""
import asyncio
import json
import os
import re
import select
import subprocess
import sys
import time

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from view_support import Failures, open_client, same_cycle, subscribe  # noqa: E402


def main():
    cellguard, workdir = sys.argv[1], sys.argv[2]
    os.makedirs(workdir, exist_ok=True)
    f = Failures()
    demo = subprocess.Popen([cellguard, "demo", "--duration", "6", "--no-plot", "--out-dir", workdir],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    port = None
    end = time.monotonic() + 20
    while port is None and time.monotonic() < end:
        ready, _, _ = select.select([demo.stderr], [], [], 1)
        if ready:
            line = demo.stderr.readline()
            match = re.search(r"view http://127\.0\.0\.1:(\d+)/", line)
            if match:
                port = int(match.group(1))
    if not f.check(port is not None, "the demo prints the view's address"):
        demo.kill()
        return f.exit_code()

    async def run():
        ws, info, advertise = await open_client(port, ["foxglove.sdk.v1"])
        f.check(info["op"] == "serverInfo", "serverInfo from the daemon's view")
        subscriptions = await subscribe(ws, advertise, ["/cell/scene", "/cell/state", "/cell/spots"])
        first_t, first = await same_cycle(ws, subscriptions)
        await asyncio.sleep(1.0)
        while True:  # the newest
            try:
                await asyncio.wait_for(ws.recv(), 0.02)
            except asyncio.TimeoutError:
                break
        later_t, later = await same_cycle(ws, subscriptions)
        f.check(later_t > first_t, "the frames' timestamps advance")
        q0, q1 = first["/cell/state"]["q"], later["/cell/state"]["q"]
        f.check(max(abs(a - b) for a, b in zip(q0, q1)) > 1e-4, f"the robot moves: {q0} -> {q1}")
        state = later["/cell/state"]
        f.check(state["level"] in ("low", "medium", "high", "stop", "waiting"), f"a level: {state['level']}")
        f.check(state["link"]["state"] == "commanding", f"the link commands: {state['link']}")
        f.check(len(later["/cell/spots"]["spots"]) == 22, "22 spots")
        kinds = [m["value"] for e in later["/cell/scene"]["entities"] for m in e["metadata"] if m["key"] == "kind"]
        f.check(kinds.count("link") == 7 and kinds.count("beam") == 22, f"capsules and beams: {kinds.count('link')}, "
                f"{kinds.count('beam')}")
        await ws.close()
    asyncio.run(run())
    _, err = demo.communicate(timeout=30)
    f.check(demo.returncode == 0, f"the demo ends with 0 ({demo.returncode}): {err[-500:]}")
    return f.exit_code()


if __name__ == "__main__":
    sys.exit(main())

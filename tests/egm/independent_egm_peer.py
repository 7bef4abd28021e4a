#!/usr/bin/env python3
"""An EGM robot controller written from ABB's published field numbers, independent of cellguard's code.

It encodes EgmRobot and decodes EgmSensor with its own protocol-buffer wire routines (no generated code,
no shared schema), plays an IRB 140 that follows the planned joints of each reply, and drives a real
`cellguardd` (simulated DAQ, protocol egm) at 250 Hz for a few seconds. It checks what an IRC5 needs:

  * nearly every EgmRobot is answered within its period (>= 98 % once the first answer came), timed from
    its send to the reply's arrival as the kernel stamped it; a late answer is excused only where the
    peer's own stall witnesses (one per CPU, above the daemon's threads) saw the host stall in its period;
  * the first answer is bumpless: planned joints = the measured ones, speed zero;
  * no planned step exceeds the IRB 140's axis speeds (data sheet: 200, 200, 260, 360, 360, 450 deg/s),
    so neither the start of commanding nor any later answer jumps;
  * every reply has mtype CORRECTION, a seqno newer than the last, and finite values;
  * the daemon actually drives the robot (the task moves a joint by more than a degree);
  * the daemon stops cleanly on SIGTERM.

Exit code 0 when every check passes, 1 otherwise, 2 on a usage or set-up problem.
"""

import argparse
import ctypes
import math
import os
import re
import select
import signal
import socket
import struct
import subprocess
import sys
import tempfile
import time

PERIOD_S = 0.004
PERIOD_NS = 4_000_000
SO_TIMESTAMPNS = 35  # Linux (asm-generic/socket.h); SCM_TIMESTAMPNS has the same value
PEER_PRIORITY = 10  # SCHED_FIFO, below the daemon's threads, as the simulated controller runs
WITNESS_PRIORITY = 90  # above every daemon thread (cg-link 80), so a busy daemon is no host stall
AXIS_SPEED_DEG_S = [200.0, 200.0, 260.0, 360.0, 360.0, 450.0]
MTYPE_DATA = 2
MTYPE_CORRECTION = 3

# --- protocol-buffer wire format (varint, 64-bit and length-delimited fields) -----------------------------


def varint(value):
    out = bytearray()
    while True:
        byte = value & 0x7F
        value >>= 7
        if value:
            out.append(byte | 0x80)
        else:
            out.append(byte)
            return bytes(out)


def key(field, wire_type):
    return varint((field << 3) | wire_type)


def field_varint(field, value):
    return key(field, 0) + varint(value)


def field_message(field, payload):
    return key(field, 2) + varint(len(payload)) + payload


def field_double(field, value):
    return key(field, 1) + struct.pack("<d", value)


def read_varint(data, at):
    shift = 0
    value = 0
    while True:
        if at >= len(data):
            raise ValueError("truncated varint")
        byte = data[at]
        at += 1
        value |= (byte & 0x7F) << shift
        if not byte & 0x80:
            return value, at
        shift += 7
        if shift > 63:
            raise ValueError("varint too long")


def fields(data):
    """Yields (field number, wire type, value) of one message; value is int, bytes or a float."""
    at = 0
    while at < len(data):
        tag, at = read_varint(data, at)
        field, wire_type = tag >> 3, tag & 7
        if wire_type == 0:
            value, at = read_varint(data, at)
        elif wire_type == 1:
            if at + 8 > len(data):
                raise ValueError("truncated double")
            value = struct.unpack_from("<d", data, at)[0]
            at += 8
        elif wire_type == 2:
            length, at = read_varint(data, at)
            if at + length > len(data):
                raise ValueError("truncated field")
            value = data[at:at + length]
            at += length
        elif wire_type == 5:
            value = data[at:at + 4]
            at += 4
        else:
            raise ValueError("wire type %d" % wire_type)
        yield field, wire_type, value


def joints_of(egm_joints):
    """EgmJoints: joints = 1, repeated double, packed or not."""
    values = []
    for field, wire_type, value in fields(egm_joints):
        if field != 1:
            continue
        if wire_type == 1:
            values.append(value)
        elif wire_type == 2:
            values.extend(struct.unpack("<%dd" % (len(value) // 8), value))
    return values


# --- the two messages -----------------------------------------------------------------------------------


def egm_robot(seqno, tm_ms, joints_deg):
    """EgmRobot: header = 1 {seqno = 1, tm = 2, mtype = 3}, feedBack = 2 {joints = 1 {joints = 1}},
    motorState = 4 {state = 1: ON 1}, mciState = 5 {state = 1: RUNNING 3},
    rapidExecState = 8 {state = 1: RUNNING 2}."""
    header = field_varint(1, seqno) + field_varint(2, tm_ms) + field_varint(3, MTYPE_DATA)
    joints = b"".join(field_double(1, j) for j in joints_deg)  # unpacked, as the controller sends
    feedback = field_message(1, joints)
    return (field_message(1, header) + field_message(2, feedback) + field_message(4, field_varint(1, 1)) +
            field_message(5, field_varint(1, 3)) + field_message(8, field_varint(1, 2)))


def egm_sensor(data):
    """EgmSensor: header = 1 {seqno, tm, mtype}, planned = 2 {joints = 1}, speedRef = 3 {joints = 1}."""
    reply = {"seqno": None, "mtype": None, "planned": [], "speed": []}
    for field, wire_type, value in fields(data):
        if wire_type != 2:
            continue
        if field == 1:
            for f, w, v in fields(value):
                if f == 1 and w == 0:
                    reply["seqno"] = v
                elif f == 3 and w == 0:
                    reply["mtype"] = v
        elif field in (2, 3):
            for f, w, v in fields(value):
                if f == 1 and w == 2:
                    reply["planned" if field == 2 else "speed"] = joints_of(v)
    return reply


# --- the cell -------------------------------------------------------------------------------------------


def absolute_config(source_config, text):
    folder = os.path.dirname(os.path.abspath(source_config))
    pattern = re.compile(r"^(\s*(?:urdf|spots|scenario|thresholds):\s+)([^/\s#][^\s#]*)", re.MULTILINE)
    return pattern.sub(lambda m: m.group(1) + os.path.join(folder, m.group(2)), text)


def start_pose_deg(cellguard, config):
    """The task's first pose, as the simulated controller starts (the cell's task, not the protocol)."""
    out = subprocess.run([cellguard, "sim-controller", "--protocol", "egm", "--config", config, "--duration",
                          "0.01", "--daemon", "127.0.0.1:9"], capture_output=True, text=True, timeout=60)
    match = re.search(r"start q = ([-0-9.,]+) rad", out.stdout)
    if not match:
        raise RuntimeError("no start pose from cellguard sim-controller:\n" + out.stdout + out.stderr)
    return [math.degrees(float(v)) for v in match.group(1).split(",")]


def end_with_parent():
    """In the child before exec: SIGTERM when this script dies (PR_SET_PDEATHSIG), so that a test killed
    by its timeout leaves no daemon behind."""
    ctypes.CDLL("libc.so.6", use_errno=True).prctl(1, signal.SIGTERM)


# One per CPU: sleeps in 1 ms steps and writes each wake-up more than 0.5 ms late as a stalled interval
# "begin end" (CLOCK_MONOTONIC ns). A separate process, so the peer's interpreter cannot delay it.
WITNESS = r"""
import os, sys, time
cpu, priority, out = int(sys.argv[1]), int(sys.argv[2]), sys.argv[3]
realtime = True
try:
    os.sched_setaffinity(0, {cpu})
    os.sched_setscheduler(0, os.SCHED_FIFO, os.sched_param(priority))
except OSError:
    realtime = False
with open(out, "w", buffering=1) as f:
    f.write("realtime %d\n" % realtime)
    step = 1_000_000
    next_ns = time.monotonic_ns()
    while True:
        next_ns += step
        left = next_ns - time.monotonic_ns()
        if left > 0:
            time.sleep(left * 1e-9)
        woke = time.monotonic_ns()
        if woke - next_ns > 500_000:
            f.write("%d %d\n" % (next_ns - step, woke))
        if woke - next_ns > step:
            next_ns = woke
"""


class StallWitnesses:
    def __init__(self, folder):
        self.files = []
        self.processes = []
        for cpu in sorted(os.sched_getaffinity(0)):
            out = os.path.join(folder, "stalls-cpu%d.txt" % cpu)
            self.files.append(out)
            self.processes.append(subprocess.Popen(
                [sys.executable, "-c", WITNESS, str(cpu), str(WITNESS_PRIORITY), out],
                preexec_fn=end_with_parent))

    def stop(self):
        """Ends the witnesses; returns (all of them real-time, the stalled intervals)."""
        for p in self.processes:
            p.terminate()
        for p in self.processes:
            p.wait(timeout=10)
        realtime, stalls = True, []
        for out in self.files:
            with open(out) as f:
                lines = f.read().split("\n")
            realtime = realtime and lines[0] == "realtime 1"
            stalls += [tuple(int(v) for v in line.split()) for line in lines[1:] if line]
        return realtime, stalls


def stalled_within(stalls, begin_ns, end_ns):
    return any(b < end_ns and e > begin_ns for b, e in stalls)


def receive_stamped(sock):
    """A datagram and when it arrived (the kernel's CLOCK_REALTIME stamp, ns), however late it is read."""
    data, ancdata, _, _ = sock.recvmsg(4096, socket.CMSG_SPACE(16))
    for level, kind, payload in ancdata:
        if level == socket.SOL_SOCKET and kind == SO_TIMESTAMPNS and len(payload) >= 16:
            seconds, nanoseconds = struct.unpack("qq", payload[:16])
            return data, seconds * 1_000_000_000 + nanoseconds
    raise RuntimeError("no receive timestamp (SO_TIMESTAMPNS) on the peer's socket")


def free_udp_port():
    probe = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    probe.bind(("127.0.0.1", 0))
    port = probe.getsockname()[1]
    probe.close()
    return port


def run(args):
    folder = tempfile.mkdtemp(prefix="cg-egm-")
    with open(args.config) as f:
        text = absolute_config(args.config, f.read())
    text, n = re.subn(r"protocol:\s*orca", "protocol: egm", text, count=1)
    if n != 1:
        raise RuntimeError("no 'protocol: orca' in " + args.config)
    config = os.path.join(folder, "cellguard.yaml")
    with open(config, "w") as f:
        f.write(text)
    q = start_pose_deg(args.cellguard, config)
    port = free_udp_port()

    robot = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    robot.bind(("127.0.0.1", 0))
    robot.setsockopt(socket.SOL_SOCKET, SO_TIMESTAMPNS, 1)
    daemon_output = open(os.path.join(folder, "cellguardd.out"), "w")
    daemon = subprocess.Popen([args.daemon, "--config", config, "--socket", os.path.join(folder, "cg.sock"),
                               "--log", os.path.join(folder, "run.log"), "--port", str(port)],
                              stdout=daemon_output, stderr=subprocess.STDOUT, preexec_fn=end_with_parent)
    witnesses = StallWitnesses(folder)
    # Real-time as an IRC5 is (after starting the daemon, which must not inherit the policy).
    try:
        os.sched_setscheduler(0, os.SCHED_FIFO, os.sched_param(PEER_PRIORITY))
        peer_realtime = True
    except OSError:
        peer_realtime = False
    failures = []
    answered = 0
    # Each EgmRobot: [seqno, CLOCK_MONOTONIC and CLOCK_REALTIME ns of its send, answered within its period].
    sends = []
    first_answered = None  # index into sends: the EgmRobot the first answer came for
    first = None
    last_seqno = None
    max_step_ratio = 0.0
    bad_mtype = not_finite = 0
    q_start = list(q)
    max_move_deg = 0.0
    try:
        seqno = 0
        started = None
        t0 = time.monotonic()
        next_tick = t0
        last_planned_seqno = None
        last_planned = None
        newest = 0  # index into sends of the newest EgmRobot sent before the latest reply arrived
        while time.monotonic() - t0 < args.seconds + 10.0:
            now = time.monotonic()
            if daemon.poll() is not None:
                failures.append("cellguardd exited early with %d" % daemon.returncode)
                break
            # At the end: no more EgmRobot, only the last one's period to wait for its answer.
            last_round = started is not None and now - started > args.seconds
            if last_round:
                window_end = sends[-1][1] * 1e-9 + PERIOD_S
            else:
                datagram = egm_robot(seqno, int((now - t0) * 1000) & 0xFFFFFFFF, q)
                sends.append([seqno, time.monotonic_ns(), time.clock_gettime_ns(time.CLOCK_REALTIME), False])
                robot.sendto(datagram, ("127.0.0.1", port))
                seqno += 1
                next_tick += PERIOD_S
                window_end = next_tick
            while True:
                wait = window_end - time.monotonic()
                ready, _, _ = select.select([robot], [], [], max(wait, 0.0))
                if not ready:
                    break
                data, arrived_real_ns = receive_stamped(robot)
                # It answers the newest EgmRobot sent before it arrived: in time if within that one's period.
                while newest + 1 < len(sends) and sends[newest + 1][2] <= arrived_real_ns:
                    newest += 1
                answers = sends[newest]
                reply = egm_sensor(data)
                planned = reply["planned"]
                if len(planned) != 6:
                    failures.append("a reply without 6 planned joints")
                    continue
                if arrived_real_ns - answers[2] <= PERIOD_NS:
                    answers[3] = True
                if started is None:
                    started = time.monotonic()
                    first_answered = newest
                    first = (list(q), planned, reply["speed"])
                answered += 1
                if reply["mtype"] != MTYPE_CORRECTION:
                    bad_mtype += 1
                if not all(math.isfinite(v) for v in planned + reply["speed"]):
                    not_finite += 1
                    continue
                if last_seqno is not None and reply["seqno"] is not None and reply["seqno"] <= last_seqno:
                    failures.append("reply seqno %s not newer than %s" % (reply["seqno"], last_seqno))
                last_seqno = reply["seqno"]
                if last_planned is not None:
                    periods = max(1, answers[0] - last_planned_seqno)
                    for i in range(6):
                        ratio = abs(planned[i] - last_planned[i]) / (AXIS_SPEED_DEG_S[i] * PERIOD_S * periods)
                        max_step_ratio = max(max_step_ratio, ratio)
                last_planned, last_planned_seqno = planned, answers[0]
                q = list(planned)  # the servo follows the planned joints
                max_move_deg = max(max_move_deg, max(abs(q[i] - q_start[i]) for i in range(6)))
            if last_round:
                break
            sleep = next_tick - time.monotonic()
            if sleep > 0:
                time.sleep(sleep)
            elif sleep < -PERIOD_S:
                next_tick = time.monotonic()  # this host stalled: skip, as the IRC5's clock would not
        if started is None:
            failures.append("no answer from cellguardd within %.0f s" % (args.seconds + 10.0))
    finally:
        daemon.send_signal(signal.SIGTERM)
        try:
            code = daemon.wait(timeout=10)
        except subprocess.TimeoutExpired:
            daemon.kill()
            code = "killed after 10 s"
        daemon_output.close()
        witnesses_realtime, stalls = witnesses.stop()
    if code != 0:
        failures.append("cellguardd exited with %s after SIGTERM" % code)

    # From the EgmRobot the first answer came for; a late answer whose period a witness saw stalled says
    # nothing about the daemon.
    judged_sends = sends[first_answered:] if first_answered is not None else []
    sent = len(judged_sends)
    answered_on_time = sum(1 for r in judged_sends if r[3])
    late_sends = [r[1] for r in judged_sends if not r[3]]
    in_stall = sum(1 for t in late_sends if stalled_within(stalls, t - 100_000, t + PERIOD_NS))
    judged = sent - in_stall
    share = answered_on_time / judged if judged else 0.0
    print("independent EGM peer: %d EgmRobot sent, %d EgmSensor received, %d within the period of their send; "
          "%d late in a witnessed host stall, %d late without one: %.2f %% on time (%d stalls seen; peer %s, "
          "witnesses %s)" %
          (sent, answered, answered_on_time, in_stall, len(late_sends) - in_stall, 100.0 * share, len(stalls),
           "SCHED_FIFO" if peer_realtime else "not real-time",
           "SCHED_FIFO" if witnesses_realtime else "not real-time"))
    print("  largest planned step: %.3f of the axis speed limit; largest joint motion %.2f deg" %
          (max_step_ratio, max_move_deg))
    if first is not None:
        measured, planned, speed = first
        jump = max(abs(planned[i] - measured[i]) for i in range(6))
        print("  first answer: planned - measured %.2e deg, speed %s" % (jump, speed))
        if jump > 1e-6:
            failures.append("first answer not bumpless: %.3g deg from the measured joints" % jump)
        if any(abs(v) > 1e-9 for v in speed):
            failures.append("first answer with a speed: %s" % speed)
    if sent and share < args.min_answered:
        failures.append("only %.2f %% of the EgmRobot answered within the period outside host stalls" %
                        (100.0 * share))
    if sent and answered_on_time < sent // 2:
        failures.append("the host stalled through most of the run: %d of %d answered within the period" %
                        (answered_on_time, sent))
    if max_step_ratio > 1.0 + 1e-9:
        failures.append("a planned step beyond the axis speed: %.3f of the limit" % max_step_ratio)
    if bad_mtype:
        failures.append("%d replies without mtype CORRECTION" % bad_mtype)
    if not_finite:
        failures.append("%d replies with NaN or Inf" % not_finite)
    if max_move_deg < 1.0:
        failures.append("the daemon did not move the robot (%.3f deg)" % max_move_deg)
    for failure in failures:
        print("FAIL: " + failure)
    if failures:
        with open(os.path.join(folder, "cellguardd.out")) as f:
            print("cellguardd output (last lines):\n" + "".join(f.readlines()[-20:]))
    return 1 if failures else 0


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--daemon", required=True, help="the cellguardd binary")
    parser.add_argument("--cellguard", required=True, help="the cellguard binary (for the task's start pose)")
    parser.add_argument("--config", required=True, help="a cell configuration (its link becomes egm)")
    parser.add_argument("--seconds", type=float, default=8.0, help="how long to drive the daemon")
    parser.add_argument("--min-answered", type=float, default=0.98,
                        help="share of EgmRobot that must be answered within the period")
    args = parser.parse_args()
    for path in (args.daemon, args.cellguard, args.config):
        if not os.path.exists(path):
            print("independent EGM peer: %s does not exist" % path, file=sys.stderr)
            return 2
    try:
        return run(args)
    except (OSError, RuntimeError, ValueError) as e:
        print("independent EGM peer: %s" % e, file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())

# Test: examples/python/decode_lcm_log.py decodes an LCM log of vcalib replay or vcalibd into the values the run reported.
"""Usage:
  check_decode_lcm_log.py replay  EXAMPLE TYPES_DIR LOG RESULT_JSON CAMERA
      the log of `vcalib replay --lcm-log LOG --output RESULT_JSON`: one extrinsics_t and one
      extrinsics_v2_t message per timeline entry, each equal to that entry, the last equal to
      the result's final values; damaged copies of the log are rejected
  check_decode_lcm_log.py vcalibd EXAMPLE TYPES_DIR LOG CAMERA
      the log of vcalibd on a simulated drive (output.lcm_url file://): status_t messages too

Runs the example as a user would (`python3 decode_lcm_log.py --json --types DIR LOG`) and
compares what it printed with what the run wrote. Tolerances: the LCM messages carry the same
doubles as the result JSON (printed with round-trip precision), so 1e-12; times 1 us (the
message's utime is the frame time truncated to microseconds).
"""
import json
import math
import os
import subprocess
import sys
import tempfile

failures = []


def check(ok, msg):
    if not ok:
        failures.append(msg)
        print("FAIL: " + msg)
    return ok


def near(a, b, tol):
    if a is None or b is None:
        return a is None and b is None
    return abs(a - b) <= tol


def near_all(a, b, tol):
    return len(a) == len(b) and all(near(x, y, tol) for x, y in zip(a, b))


def run_example(example, types_dir, log):
    p = subprocess.run([sys.executable, example, "--json", "--types", types_dir, log],
                       capture_output=True, text=True, timeout=120)
    msgs = [json.loads(line) for line in p.stdout.splitlines() if line.strip()]
    return p.returncode, msgs, p.stderr


def run_text(example, types_dir, log):
    p = subprocess.run([sys.executable, example, "--types", types_dir, log],
                       capture_output=True, text=True, timeout=120)
    return p.returncode, p.stdout, p.stderr


STATUS = ["uncalibrated", "calibrating", "calibrated", "recalibrating", "invalid"]
OBSERVED = ["unknown", "observing", "known"]
SHARED = ["utime", "camera", "status", "progress_pct", "q_VtoC", "R_VtoC", "yaw_deg", "pitch_deg",
          "roll_deg", "height_valid", "height_m", "t_c", "spread_deg", "height_spread_m",
          "measurements", "frame_pairs_used", "frames", "drift_deg", "drift_level",
          "num_rejections", "rejection_reason", "rejection_count"]


def by_type(msgs, type_name):
    return [m for m in msgs if m["type"] == type_name]


def check_common(msgs, camera):
    """Channels, types and the three extrinsics types agreeing; returns (v1, v2, v3) message bodies."""
    suffix = camera.upper()
    want = {"VCALIB_EXTRINSICS_" + suffix: "vcalib.extrinsics_t",
            "VCALIB_EXTRINSICS2_" + suffix: "vcalib.extrinsics_v2_t",
            "VCALIB_EXTRINSICS3_" + suffix: "vcalib.extrinsics_v3_t",
            "VCALIB_STATUS_" + suffix: "vcalib.status_t"}
    for m in msgs:
        check(want.get(m["channel"]) == m["type"], "event %d: %s on channel %s" % (m["event"], m["type"], m["channel"]))
    events = [m["event"] for m in msgs]
    check(events == list(range(events[0], events[0] + len(events))) if events else False,
          "event numbers not consecutive: %s" % events[:20])
    v1 = [m["msg"] for m in by_type(msgs, "vcalib.extrinsics_t")]
    v2 = [m["msg"] for m in by_type(msgs, "vcalib.extrinsics_v2_t")]
    v3 = [m["msg"] for m in by_type(msgs, "vcalib.extrinsics_v3_t")]
    check(len(v1) >= 3, "%d extrinsics_t messages, expected at least 3" % len(v1))
    check(len(v1) == len(v2) == len(v3), "%d extrinsics_t, %d extrinsics_v2_t, %d extrinsics_v3_t messages"
          % (len(v1), len(v2), len(v3)))
    for i, (a, b, c) in enumerate(zip(v1, v2, v3)):
        for f in SHARED:
            check(a[f] == b[f], "message %d: extrinsics_t.%s = %r, extrinsics_v2_t.%s = %r" % (i, f, a[f], f, b[f]))
        for f in b:  # v3 starts with every field of v2
            check(b[f] == c[f], "message %d: extrinsics_v2_t.%s = %r, extrinsics_v3_t.%s = %r" % (i, f, b[f], f, c[f]))
    for i, m in enumerate(v1):
        check(m["camera"] == camera, "message %d: camera %r, expected %r" % (i, m["camera"], camera))
        q = m["q_VtoC"]
        check(near(math.sqrt(sum(x * x for x in q)), 1.0, 1e-9), "message %d: |q| = %r" % (i, q))
        check(near_all(rotation(q), m["R_VtoC"], 1e-9), "message %d: q_VtoC %r is not R_VtoC %r" % (i, q, m["R_VtoC"]))
        check(m["num_rejections"] == len(m["rejection_reason"]) == len(m["rejection_count"]),
              "message %d: %d rejections, %d reasons, %d counts" % (
                  i, m["num_rejections"], len(m["rejection_reason"]), len(m["rejection_count"])))
    return v1, v2, v3


def rotation(q):
    w, x, y, z = q
    return [1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y),
            2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x),
            2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)]


def check_against_result(v1, v2, v3, result):
    timeline = result["timeline"]
    # One timeline entry per published update, the last the final state (published at the end).
    check(len(v1) == len(timeline),
          "%d extrinsics messages, the result's timeline has %d entries" % (len(v1), len(timeline)))
    for i, (m, m2, m3, e) in enumerate(zip(v1, v2, v3, timeline)):
        # utime: the newest frame used, truncated to us (0 before the first); t: the frame published at.
        lag_us = e["t"] * 1e6 - m["utime"]
        check(0 <= lag_us < 1 if m["frame_pairs_used"] > 0 else m["utime"] == 0,
              "message %d: utime %d us, timeline t %.6f s" % (i, m["utime"], e["t"]))
        check(STATUS[m["status"]] == e["status"], "message %d: status %s, timeline %s" % (i, STATUS[m["status"]], e["status"]))
        R = [x for row in e["R_e"] for x in row]
        check(near_all(m["R_VtoC"], R, 1e-12), "message %d: R_VtoC %r, timeline R_e %r" % (i, m["R_VtoC"], R))
        check(near_all([m["yaw_deg"], m["pitch_deg"], m["roll_deg"]], e["mount_ypr_deg"], 1e-12),
              "message %d: yaw/pitch/roll %r, timeline %r" % (i, [m["yaw_deg"], m["pitch_deg"], m["roll_deg"]], e["mount_ypr_deg"]))
        h = m["height_m"] if m["height_valid"] else None
        check(near(h, e["height_m"], 1e-12), "message %d: height %r, timeline %r" % (i, h, e["height_m"]))
        check(near_all(m["spread_deg"], e["spread_deg"], 1e-12), "message %d: spread %r, timeline %r" % (i, m["spread_deg"], e["spread_deg"]))
        check(OBSERVED[m2["lever_arm_status"]] == e["lever_arm_status"],
              "message %d: lever arm %s, timeline %s" % (i, OBSERVED[m2["lever_arm_status"]], e["lever_arm_status"]))
        check(near(m2["lever_arm_x_m"], e["lever_arm_x_m"], 1e-12), "message %d: lever arm %r m, timeline %r" % (i, m2["lever_arm_x_m"], e["lever_arm_x_m"]))
        std = m3["std_deg"] if m3["std_valid"] else None
        check(m3["filter"] == result["filter"] and (std == e["std_deg"] if std is None or e["std_deg"] is None
                                                    else near_all(std, e["std_deg"], 1e-12)),
              "message %d: %s filter, std %r, timeline %r" % (i, m3["filter"], std, e["std_deg"]))
    # The final extrinsics: the last message is the result's final state.
    last, last2 = v1[-1], v2[-1]
    R = [x for row in result["R_e"] for x in row]
    check(near_all(last["R_VtoC"], R, 1e-12), "final R_VtoC %r, result R_e %r" % (last["R_VtoC"], R))
    check(near_all([last["yaw_deg"], last["pitch_deg"], last["roll_deg"]], result["mount_ypr_deg"], 1e-12),
          "final yaw/pitch/roll %r, result %r" % ([last["yaw_deg"], last["pitch_deg"], last["roll_deg"]], result["mount_ypr_deg"]))
    check(near_all(last["t_c"], result["t_c"], 1e-12), "final t_c %r, result %r" % (last["t_c"], result["t_c"]))
    h = last["height_m"] if last["height_valid"] else None
    check(h is not None and near(h, result["height_m"], 1e-12), "final height %r, result %r" % (h, result["height_m"]))
    check(near(last["height_spread_m"], result["height_spread_m"], 1e-12),
          "final height spread %r, result %r" % (last["height_spread_m"], result["height_spread_m"]))
    check(STATUS[last["status"]] == result["status"] == "calibrated",
          "final status %s, result %s (expected calibrated)" % (STATUS[last["status"]], result["status"]))
    for f in ("measurements", "frame_pairs_used"):
        check(last[f] == result[f], "final %s %d, result %d" % (f, last[f], result[f]))
    check(last["frames"] == result["frames"], "final frames %d, result %d" % (last["frames"], result["frames"]))
    check(OBSERVED[last2["time_offset_status"]] == result["time_offset_status"],
          "final time offset %s, result %s" % (OBSERVED[last2["time_offset_status"]], result["time_offset_status"]))
    print("%d extrinsics_t + %d extrinsics_v2_t + %d extrinsics_v3_t messages = %d timeline entries; final %s "
          "yaw %.4f pitch %.4f roll %.4f deg height %.4f m, as in the result JSON"
          % (len(v1), len(v2), len(v3), len(timeline), STATUS[last["status"]], last["yaw_deg"], last["pitch_deg"],
             last["roll_deg"], last["height_m"]))


def damaged_copies(example, types_dir, log, n_messages):
    """Rejections (the test's ability to fail): each damage must be reported."""
    data = open(log, "rb").read()
    header = 4 + 8 + 8 + 4 + 4
    chan_len = int.from_bytes(data[20:24], "big")
    data_len = int.from_bytes(data[24:28], "big")
    first_data = header + chan_len
    first_end = first_data + data_len
    with tempfile.TemporaryDirectory() as tmp:
        def write(name, content):
            path = os.path.join(tmp, name)
            with open(path, "wb") as f:
                f.write(content)
            return path

        # A flipped fingerprint bit: no vcalib type has that fingerprint.
        bad = bytearray(data)
        bad[first_data] ^= 0x01
        rc, msgs, err = run_example(example, types_dir, write("fingerprint.lcm", bytes(bad)))
        check(rc == 1 and "is no vcalib type" in err and len(msgs) == n_messages - 1,
              "flipped fingerprint: exit %d, %d messages, stderr %r" % (rc, len(msgs), err))
        # A message of the wrong type on a channel: the first event's data replaced by the second's.
        second_chan_len = int.from_bytes(data[first_end + 20:first_end + 24], "big")
        second_len = int.from_bytes(data[first_end + 24:first_end + 28], "big")
        second_data = data[first_end + header + second_chan_len:first_end + header + second_chan_len + second_len]
        swapped = (data[:24] + len(second_data).to_bytes(4, "big") + data[header:first_data] + second_data
                   + data[first_end:])
        rc, msgs, err = run_example(example, types_dir, write("swapped.lcm", swapped))
        check(rc == 1 and "expected extrinsics" in err and len(msgs) == n_messages - 1,
              "wrong type on a channel: exit %d, %d messages, stderr %r" % (rc, len(msgs), err))
        # Extra bytes after a message: it decodes but does not encode back to the same bytes.
        longer = data[:24] + (data_len + 3).to_bytes(4, "big") + data[header:first_end] + b"\0\0\0" + data[first_end:]
        rc, msgs, err = run_example(example, types_dir, write("longer.lcm", longer))
        check(rc == 1 and "does not encode back" in err, "extra bytes: exit %d, stderr %r" % (rc, err))
        # Not an LCM log.
        rc, msgs, err = run_example(example, types_dir, write("not-a-log.lcm", b"\x00" * 64 + data))
        check(rc == 1 and "sync word 0x00000000" in err and not msgs, "bad sync: exit %d, stderr %r" % (rc, err))
        # Cut short in its last event (a logger stopped while writing): a warning, the rest decoded.
        rc, msgs, err = run_example(example, types_dir, write("cut.lcm", data[:-5]))
        check(rc == 0 and "cut short" in err and len(msgs) == n_messages - 1,
              "cut short: exit %d, %d messages of %d, stderr %r" % (rc, len(msgs), n_messages, err))
    print("damaged logs rejected: flipped fingerprint, wrong type on a channel, extra bytes, bad sync; "
          "a cut-short log decodes up to the cut")


def main():
    mode = sys.argv[1]
    if mode == "replay":
        example, types_dir, log, result_path, camera = sys.argv[2:7]
    elif mode == "vcalibd":
        example, types_dir, log, camera = sys.argv[2:6]
    else:
        sys.exit("usage: see the file's docstring")
    rc, msgs, err = run_example(example, types_dir, log)
    sys.stderr.write(err)
    check(rc == 0, "example exited %d on %s" % (rc, log))
    check(len(msgs) > 0, "no message decoded from %s" % log)
    if msgs:
        v1, v2, v3 = check_common(msgs, camera)
        statuses = [m["msg"] for m in by_type(msgs, "vcalib.status_t")]
        if mode == "replay":
            check(not statuses, "vcalib replay publishes no status_t, found %d" % len(statuses))
            n_extrinsics = len(v1) + len(v2) + len(v3)
            check(len(msgs) == n_extrinsics, "%d messages, %d of them extrinsics" % (len(msgs), n_extrinsics))
            check_against_result(v1, v2, v3, json.load(open(result_path)))
            damaged_copies(example, types_dir, log, len(msgs))
        else:
            check(len(statuses) >= 1, "no status_t message in the vcalibd log")
            for i, s in enumerate(statuses):
                check(s["camera"] == camera, "status %d: camera %r" % (i, s["camera"]))
                check(s["camera_state"] in ("streaming", "end_of_stream"),  # a simulated drive: no other state
                      "status %d: camera_state %r" % (i, s["camera_state"]))
                check(0 <= s["frames_received"] <= 5 * 30 + 1, "status %d: frames_received %d" % (i, s["frames_received"]))
                check(s["can_frames"] > 0, "status %d: no CAN frames from the simulated bus" % i)
                check(s["summary"] != "", "status %d: empty summary" % i)
            frames = [s["frames_received"] for s in statuses]
            check(frames == sorted(frames), "status frames_received not increasing: %s" % frames)
            last = v1[-1]
            check(last["frames"] <= 5 * 30 + 1 and last["measurements"] > 0,
                  "final extrinsics: %d frames, %d measurements" % (last["frames"], last["measurements"]))
            print("%d extrinsics_t, %d extrinsics_v2_t, %d extrinsics_v3_t, %d status_t messages; last status: %s"
                  % (len(v1), len(v2), len(v3), len(statuses), statuses[-1]["summary"]))
        # The text output a person reads: a line per message and the final extrinsics.
        rc, text, err = run_text(example, types_dir, log)
        check(rc == 0 and "final extrinsics_v3_t on VCALIB_EXTRINSICS3_%s" % camera.upper() in text
              and text.count("\n") >= len(msgs), "text output: exit %d, stderr %r, %d lines" % (rc, err, text.count("\n")))
    print("FAILED: %d checks" % len(failures) if failures else "OK")
    sys.exit(1 if failures else 0)


if __name__ == "__main__":
    main()

#!/usr/bin/env python3
"""Fault-injection tests of the docker-compose deployment (docker-compose.yml).

Each test brings up its own stack (vlm, cloud, edge, sim in separate containers), injects
one fault (a network partition, a SIGKILL, a restart, bad input), asserts on figures read
from the processes' HTTP APIs and logs, prints them, and tears the stack down with its
networks and volumes. Prints one `compose: N passed, M failed` line and a JSON summary.

    tests/compose/faults.py [nominal partition crash edge_restart bad_input]
"""

from __future__ import annotations

import json
import os
import statistics
import subprocess
import sys
import time
import urllib.error
import urllib.request
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
PROJECT = os.environ.get("LAC_COMPOSE_PROJECT", "lacfaults")
SIM = f"http://127.0.0.1:{os.environ.get('LAC_SIM_HTTP_PORT', '18090')}"
EDGE = f"http://127.0.0.1:{os.environ.get('LAC_EDGE_HTTP_PORT', '19090')}"
CLOUD = f"http://127.0.0.1:{os.environ.get('LAC_CLOUD_HTTP_PORT', '18088')}"
EDGE_ZENOH = f"tcp/127.0.0.1:{os.environ.get('LAC_EDGE_ZENOH_PORT', '17448')}"
CLOUD_ZENOH = f"tcp/127.0.0.1:{os.environ.get('LAC_CLOUD_ZENOH_PORT', '17447')}"
ROBOT = "go1"
WIRE_ABUSE = Path(os.environ.get("LAC_WIRE_ABUSE", ROOT / "target/debug/wire-abuse"))


class Failed(Exception):
    """A test's assertion did not hold."""


def log(msg: str) -> None:
    print(f"[{time.strftime('%H:%M:%S')}] {msg}", flush=True)


def compose(*args: str, check: bool = True, capture: bool = False) -> str:
    cmd = ["docker-compose", "-p", PROJECT, "-f", str(ROOT / "docker-compose.yml"), *args]
    done = subprocess.run(cmd, cwd=ROOT, text=True, capture_output=capture)
    if check and done.returncode != 0:
        raise Failed(f"{' '.join(cmd)} exited {done.returncode}: {done.stderr if capture else ''}")
    return done.stdout if capture else ""


def docker(*args: str, check: bool = True) -> str:
    done = subprocess.run(["docker", *args], text=True, capture_output=True)
    if check and done.returncode != 0:
        raise Failed(f"docker {' '.join(args)}: {done.stderr.strip()}")
    return done.stdout.strip()


def container_logs(cid: str) -> str:
    """Everything a container wrote, stdout and stderr."""
    done = subprocess.run(["docker", "logs", cid], text=True, capture_output=True)
    return done.stdout + done.stderr


def container(service: str) -> str:
    cid = compose("ps", "-q", service, capture=True).strip()
    if not cid:
        raise Failed(f"no container for service {service}")
    return cid


def get_json(url: str, timeout: float = 3.0):
    """The JSON at `url`, or None when the server is down or answers an error."""
    try:
        with urllib.request.urlopen(url, timeout=timeout) as response:
            return json.loads(response.read())
    except (urllib.error.URLError, OSError, ValueError):
        return None


def get_text(url: str, timeout: float = 3.0) -> str | None:
    try:
        with urllib.request.urlopen(url, timeout=timeout) as response:
            return response.read().decode()
    except (urllib.error.URLError, OSError, ValueError):
        return None


def post(url: str) -> None:
    request = urllib.request.Request(url, method="POST", data=b"")
    with urllib.request.urlopen(request, timeout=5) as response:
        response.read()


def wait_for(what: str, predicate, timeout: float, every: float = 0.25):
    """Polls `predicate` until it returns a truthy value, which is returned."""
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        value = predicate()
        if value:
            return value
        time.sleep(every)
    raise Failed(f"timed out after {timeout:.0f} s waiting for {what}")


def edge_status():
    return get_json(f"{EDGE}/status")


def sim_status():
    return get_json(f"{SIM}/status")


def cloud_records() -> list:
    body = get_json(f"{CLOUD}/api/v1/robots/{ROBOT}/reports?limit=1000", timeout=5)
    if body is None:
        raise Failed("cloud report history unavailable")
    return body["records"]


def record_key(record: dict) -> str:
    return json.dumps(record, sort_keys=True)


def report_seq(status) -> int:
    seq = (status or {}).get("report_keyframe_seq")
    return -1 if seq is None else int(seq)


class Stack:
    """One compose project, brought up healthy and always torn down."""

    def __enter__(self):
        compose("down", "-v", "--remove-orphans", check=False, capture=True)
        log("stack up")
        try:
            compose("up", "-d", "--no-build")
            wait_for("edge, cloud and sim to answer", self.healthy, timeout=120, every=0.5)
        except BaseException:
            self.__exit__(*sys.exc_info())
            raise
        return self

    @staticmethod
    def healthy() -> bool:
        return all(get_text(f"{url}/healthz") for url in (SIM, EDGE, CLOUD))

    def __exit__(self, *exc):
        if exc[0] is not None:
            for service in ("edge", "cloud", "sim"):
                logs = compose("logs", "--no-color", "--tail", "25", service, check=False, capture=True)
                print(logs, flush=True)
        compose("down", "-v", "--remove-orphans", check=False, capture=True)
        return False


def costmaps_between(since: float, until: float) -> int:
    body = get_json(f"{SIM}/costmaps?since_s={since}&until_s={until}")
    if body is None:
        raise Failed("sim /costmaps unavailable")
    return int(body["count"])


def sim_wall() -> float:
    status = sim_status()
    if status is None:
        raise Failed("sim /status unavailable")
    return float(status["wall_time_s"])


def wait_first_report(timeout: float = 60) -> dict:
    return wait_for("the edge's first hazard report", lambda: report_seq(edge_status()) >= 0 and edge_status(), timeout)


# --- tests -----------------------------------------------------------------------------


def test_nominal() -> dict:
    with Stack():
        overheads = []
        hazard_cells = [0]

        def finished():
            status = sim_status()
            edge = edge_status() or {}
            hazard_cells[0] = max(hazard_cells[0], (edge.get("map") or {}).get("hazard_cells", 0))
            overhead = edge.get("stage_ms", {}).get("keyframe_overhead")
            if overhead is not None and (not overheads or overheads[-1] != overhead):
                overheads.append(overhead)
            return status if status and status.get("finished") else None

        status = wait_for("the run to finish (goal, collision or time limit)", finished, timeout=180, every=0.5)
        records = cloud_records()
        figures = {
            "goal_reached": status["goal_reached"],
            "goal_time_s": status["goal_time_s"],
            "collisions": status["collisions"],
            "timed_out": status["timed_out"],
            "events": status["events"],
            "frames_published": status["frames_published"],
            "costmaps_received": status["costmaps_received"],
            "cloud_reports": len(records),
            "max_hazard_cells": hazard_cells[0],
            "keyframe_overhead_ms_samples": len(overheads),
            "keyframe_overhead_ms_median": statistics.median(overheads) if overheads else None,
        }
        log(f"nominal: {json.dumps(figures)}")
        if not status["goal_reached"] or status["collisions"]:
            raise Failed(f"the robot did not reach the goal cleanly: {figures}")
        if hazard_cells[0] == 0:
            raise Failed(f"the door never entered the edge's map as a hazard: {figures}")
        if not records:
            raise Failed("the cloud recorded no report")
        return figures


def test_partition() -> dict:
    with Stack():
        wait_first_report()
        cloud = container("cloud")
        network = f"{PROJECT}_uplink"
        # Nominal cost-map rate over 10 s with the link up.
        t0 = sim_wall()
        time.sleep(10)
        t1 = sim_wall()
        nominal = costmaps_between(t0, t1) / (t1 - t0)
        seq_before = report_seq(edge_status())
        log(f"partition: nominal cost-map rate {nominal:.2f} Hz; cutting {network} from the cloud")
        docker("network", "disconnect", network, cloud)
        cut_at = sim_wall()
        stale_seen = down_seen = False
        while sim_wall() - cut_at < 20:
            edge = edge_status() or {}
            stale_seen |= bool(edge.get("report_stale"))
            down_seen |= edge.get("cloud_link") == "down"
            time.sleep(0.5)
        healed_at_wall = sim_wall()
        during = costmaps_between(cut_at, healed_at_wall) / (healed_at_wall - cut_at)
        seq_during = report_seq(edge_status())
        docker("network", "connect", "--alias", "cloud", network, cloud)
        healed = time.monotonic()
        status = wait_for(
            "a fresh hazard report after the link came back",
            lambda: (s := edge_status()) and report_seq(s) > seq_during and not s.get("report_stale") and s,
            timeout=30,
            every=0.1,
        )
        recovery_s = time.monotonic() - healed
        figures = {
            "nominal_costmap_hz": round(nominal, 2),
            "partition_costmap_hz": round(during, 2),
            "rate_ratio": round(during / nominal, 3) if nominal else None,
            "stale_reported": stale_seen,
            "cloud_link_down_reported": down_seen,
            "report_seq_before": seq_before,
            "report_seq_during": seq_during,
            "report_seq_after": report_seq(status),
            "recovery_s": round(recovery_s, 2),
        }
        log(f"partition: {json.dumps(figures)}")
        if nominal <= 0 or during < 0.9 * nominal:
            raise Failed(f"cost maps fell below 90% of nominal during the partition: {figures}")
        if not stale_seen:
            raise Failed(f"the edge never reported its hazards as stale: {figures}")
        if recovery_s > 5.0:
            raise Failed(f"fresh reports took longer than 5 s to resume: {figures}")
        return figures


def test_crash() -> dict:
    with Stack():
        wait_for("three reports in the cloud's log", lambda: len(cloud_records()) >= 3, timeout=60, every=0.5)
        before = cloud_records()
        cloud = container("cloud")
        docker("kill", "--signal", "KILL", cloud)
        killed = time.monotonic()
        log(f"crash: cloud killed with {len(before)} reports in its log")
        seq_at_kill = report_seq(edge_status())
        docker("start", cloud)
        wait_for("the cloud to answer again", lambda: get_text(f"{CLOUD}/healthz"), timeout=60)
        after = cloud_records()
        missing = {record_key(r) for r in before} - {record_key(r) for r in after}
        status = wait_for(
            "the edge to apply a report from the restarted cloud",
            lambda: (s := edge_status()) and report_seq(s) > seq_at_kill and s,
            timeout=60,
            every=0.2,
        )
        figures = {
            "reports_before_kill": len(before),
            "reports_after_restart": len(after),
            "reports_lost": len(missing),
            "edge_resumed_after_s": round(time.monotonic() - killed, 2),
            "edge_report_seq_after": report_seq(status),
        }
        log(f"crash: {json.dumps(figures)}")
        if missing:
            raise Failed(f"{len(missing)} reports recorded before the kill are gone: {figures}")
        return figures


def map_summary(status) -> dict | None:
    return (status or {}).get("map")


def test_edge_restart() -> dict:
    with Stack():
        wait_for(
            "hazard cells in the edge's map",
            lambda: (m := map_summary(edge_status())) and m.get("hazard_cells", 0) >= 5,
            timeout=90,
            every=0.5,
        )
        post(f"{SIM}/pause")
        # Let the last frames drain, then read a settled summary (two equal reads).
        time.sleep(1.5)
        before = wait_for(
            "a settled map summary",
            lambda: (a := map_summary(edge_status())) and a == map_summary(edge_status()) and a,
            timeout=20,
            every=0.5,
        )
        edge = container("edge")
        log(f"edge restart: {before['hazard_cells']} hazard cells, digest {before['hazard_digest']}")
        docker("restart", "--time", "15", edge)
        wait_for("the edge to answer again", lambda: get_text(f"{EDGE}/healthz"), timeout=60)
        after = wait_for("the restarted edge's map summary", lambda: map_summary(edge_status()), timeout=30)
        restored = container_logs(edge)
        post(f"{SIM}/resume")
        cmd_before = sim_status()["cmd_received"]
        wait_for("velocity commands from the restarted edge", lambda: sim_status()["cmd_received"] > cmd_before, timeout=30)
        figures = {
            "hazard_cells_before": before["hazard_cells"],
            "hazard_cells_after": after["hazard_cells"],
            "hazard_digest_before": before["hazard_digest"],
            "hazard_digest_after": after["hazard_digest"],
            "snapshot_restore_logged": "restored" in restored,
        }
        log(f"edge restart: {json.dumps(figures)}")
        if before["hazard_digest"] != after["hazard_digest"] or before["hazard_cells"] != after["hazard_cells"]:
            raise Failed(f"hazard memory differs after the restart: {figures}")
        return figures


def cloud_rejected(metrics: str) -> int:
    total = 0
    for line in metrics.splitlines():
        if line.startswith("lac_cloud_rejected_queries_total"):
            total += int(float(line.rsplit(" ", 1)[1]))
    return total


def test_bad_input() -> dict:
    with Stack():
        wait_first_report()
        counters_before = (edge_status() or {}).get("counters", {})
        rejected_before = cloud_rejected(get_text(f"{CLOUD}/metrics") or "")
        sim_before = sim_status()
        costmaps_before = sim_before["costmaps_received"]
        done = subprocess.run(
            [str(WIRE_ABUSE), "--connect", EDGE_ZENOH, "--connect", CLOUD_ZENOH, "--robot-id", ROBOT,
             "--count", "30", "--oversized-count", "2"],
            text=True, capture_output=True, timeout=180,
        )
        if done.returncode != 0:
            raise Failed(f"wire-abuse failed: {done.stderr[-2000:]}")
        sent = json.loads(done.stdout.strip().splitlines()[-1])
        time.sleep(2)
        edge = edge_status()
        if edge is None:
            raise Failed("the edge stopped answering after bad input")
        counters = edge.get("counters", {})
        gained = {k: counters.get(k, 0) - counters_before.get(k, 0) for k in counters}
        rejected = cloud_rejected(get_text(f"{CLOUD}/metrics") or "") - rejected_before
        wait_for("cost maps after the bad input", lambda: sim_status()["costmaps_received"] > costmaps_before + 10, timeout=30)
        restarts = {s: int(docker("inspect", "-f", "{{.RestartCount}}", container(s))) for s in ("edge", "cloud")}
        running = {s: docker("inspect", "-f", "{{.State.Running}}", container(s)) == "true" for s in ("edge", "cloud")}
        edge_log = container_logs(container("edge"))
        cloud_log = container_logs(container("cloud"))
        sim = sim_status()
        figures = {
            "sent": sent,
            "edge_counters_gained": {k: v for k, v in gained.items() if v},
            "cloud_rejected_queries": rejected,
            "sim_cmd_rejected": sim["cmd_rejected"] - sim_before["cmd_rejected"],
            "running": running,
            "restarts": restarts,
            "edge_logged_rejections": sum("rejected" in l or "oversized" in l for l in edge_log.splitlines()),
            "cloud_logged_rejections": sum("rejected keyframe query" in l for l in cloud_log.splitlines()),
        }
        log(f"bad input: {json.dumps(figures)}")
        # Oversized payloads count in frames_rejected too; a bad frame replaced in the
        # latest-frame slot by a newer one before decoding counts as dropped.
        frames_counted = gained.get("frames_rejected", 0) + gained.get("frames_dropped", 0)
        if not all(running.values()) or any(restarts.values()):
            raise Failed(f"a process went down under bad input: {figures}")
        if (frames_counted < sent["rgbd_corrupted"] + sent["rgbd_oversized"]
                or gained.get("payloads_oversized", 0) < sent["rgbd_oversized"]):
            raise Failed(f"the edge did not count every bad frame: {figures}")
        if rejected < sent["reason_corrupted"] + sent["reason_oversized"]:
            raise Failed(f"the cloud did not count every bad query: {figures}")
        if figures["sim_cmd_rejected"] < sent["cmd_vel_corrupted"]:
            raise Failed(f"the simulator did not count every bad command: {figures}")
        if not figures["edge_logged_rejections"] or not figures["cloud_logged_rejections"]:
            raise Failed(f"rejections were not logged: {figures}")
        return figures


TESTS = {
    "nominal": test_nominal,
    "partition": test_partition,
    "crash": test_crash,
    "edge_restart": test_edge_restart,
    "bad_input": test_bad_input,
}


def main(argv: list[str]) -> int:
    names = argv or list(TESTS)
    results, passed, failed = {}, 0, 0
    for name in names:
        log(f"=== {name}")
        started = time.monotonic()
        try:
            results[name] = {"ok": True, "figures": TESTS[name](), "seconds": round(time.monotonic() - started, 1)}
            passed += 1
            log(f"--- {name}: ok")
        except Exception as e:  # noqa: BLE001 - any failure is a failed test, reported
            results[name] = {"ok": False, "error": str(e), "seconds": round(time.monotonic() - started, 1)}
            failed += 1
            log(f"--- {name}: FAILED: {e}")
    summary = ROOT / "target/compose-results.json"
    summary.parent.mkdir(parents=True, exist_ok=True)
    summary.write_text(json.dumps(results, indent=2))
    print(f"compose: {passed} passed, {failed} failed (details in {summary})", flush=True)
    return 0 if failed == 0 else 1


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))

#!/usr/bin/env python3
"""console_load.py [--seconds S] [--clients N] [--runs R]: what the live console costs the loop.

Runs an emulated RWA HIL session (config/rwa_orthogonal3.toml, 50 Hz) R times without console
clients and R times with N WebSocket clients subscribed to every point (reading all they get)
plus one client that subscribes to everything and never reads (a 4 KiB receive buffer), and
prints, per run and as medians: the loop's wake latency p50/p99/max and overruns (summary.json),
the daemon's peak resident memory (VmHWM) and, with clients, the messages the stalled client lost.
The runs alternate (A, B, A, B, ...) so that a drift of the machine falls on both. Standard library
only. Numbers quoted in docs/performance.md "Console load".
"""
import argparse, base64, datetime, json, os, platform, re, socket, statistics, struct
import subprocess, sys, tempfile, threading, time, urllib.request

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
BINARY = os.path.join(ROOT, "build", "daemon", "hilstation")
CONFIG = os.path.join(ROOT, "config", "rwa_orthogonal3.toml")


def ws_connect(port, keys, receive_buffer=0):
    s = socket.socket()
    if receive_buffer:
        s.setsockopt(socket.SOL_SOCKET, socket.SO_RCVBUF, receive_buffer)
    s.connect(("127.0.0.1", port))
    key = base64.b64encode(os.urandom(16)).decode()
    s.sendall((f"GET /ws HTTP/1.1\r\nHost: 127.0.0.1\r\nUpgrade: websocket\r\nConnection: Upgrade\r\n"
               f"Sec-WebSocket-Key: {key}\r\nSec-WebSocket-Version: 13\r\n\r\n").encode())
    reply = b""
    while b"\r\n\r\n" not in reply:
        reply += s.recv(1)
    if b" 101 " not in reply.split(b"\r\n")[0]:
        raise RuntimeError(f"no WebSocket: {reply[:80]!r}")
    payload = json.dumps({"subscribe": keys}).encode()
    mask = os.urandom(4)
    header = bytes([0x81, 0x80 | 126]) + struct.pack(">H", len(payload)) + mask
    s.sendall(header + bytes(b ^ mask[i % 4] for i, b in enumerate(payload)))
    return s


def drain(s, counter):
    try:
        while True:
            n = len(s.recv(65536))
            if n == 0:
                return
            counter[0] += n
    except OSError:
        return


def vm_hwm_kib(pid):
    try:
        with open(f"/proc/{pid}/status") as f:
            return int(re.search(r"VmHWM:\s+(\d+)", f.read()).group(1))
    except (OSError, AttributeError):
        return None


def run(seconds, clients, out):
    err = open(os.path.join(out, "stderr.txt"), "w+")
    daemon = subprocess.Popen([BINARY, "run", CONFIG, "--emulate", "--quiet", "--duration", str(seconds),
                               "--out", os.path.join(out, "run"), "--listen", "127.0.0.1:0"],
                              stderr=err, stdin=subprocess.DEVNULL)
    port = None
    for _ in range(400):
        err.seek(0)
        m = re.search(r"console: http://127\.0\.0\.1:(\d+)/", err.read())
        if m:
            port = int(m.group(1))
            break
        time.sleep(0.05)
    if port is None:
        daemon.kill()
        raise RuntimeError("no console URL")
    sockets, threads, received = [], [], [0]
    if clients:
        keys = [p["key"] for p in json.load(urllib.request.urlopen(f"http://127.0.0.1:{port}/api/dictionary"))["points"]]
        for _ in range(clients):
            s = ws_connect(port, keys)
            sockets.append(s)
            t = threading.Thread(target=drain, args=(s, received), daemon=True)
            t.start()
            threads.append(t)
        sockets.append(ws_connect(port, keys, receive_buffer=4096))  # never read
    hwm, dropped = 0, None
    while daemon.poll() is None:
        hwm = max(hwm, vm_hwm_kib(daemon.pid) or 0)
        if clients:
            try:
                status = json.load(urllib.request.urlopen(f"http://127.0.0.1:{port}/api/status", timeout=1))
                dropped = status["console"]["dropped_messages"]
            except OSError:
                pass
        time.sleep(0.5)
    for s in sockets:
        s.close()
    with open(os.path.join(out, "run", "summary.json")) as f:
        loop = json.load(f)["loop"]
    w = loop["wake_latency_us"]
    return {"p50": w["p50"], "p99": w["p99"], "max": w["max"], "overruns": loop["overruns"],
            "hwm_mib": hwm / 1024.0, "dropped": dropped, "bytes": received[0], "rc": daemon.returncode}


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seconds", type=float, default=30.0)
    ap.add_argument("--clients", type=int, default=20)
    ap.add_argument("--runs", type=int, default=3)
    a = ap.parse_args()
    print(f"# console load, {datetime.date.today()}, {platform.node()}, {os.cpu_count()} CPUs, "
          f"{a.seconds:.0f} s sessions, {a.clients} reading clients + 1 that never reads")
    results = {0: [], a.clients: []}
    for i in range(a.runs):
        for clients in (0, a.clients):
            with tempfile.TemporaryDirectory() as out:
                r = run(a.seconds, clients, out)
            results[clients].append(r)
            print(f"run {i + 1} clients {clients:2d}: wake p50 {r['p50']:7.1f} us  p99 {r['p99']:7.1f} us  "
                  f"max {r['max']:8.1f} us  overruns {r['overruns']}  VmHWM {r['hwm_mib']:6.1f} MiB"
                  + (f"  stalled client lost {r['dropped']} messages, readers got {r['bytes'] / 1e6:.1f} MB"
                     if clients else ""), flush=True)
    for clients, rs in results.items():
        med = lambda k: statistics.median(r[k] for r in rs)
        print(f"median clients {clients:2d}: wake p50 {med('p50'):.1f} us, p99 {med('p99'):.1f} us, "
              f"overruns {med('overruns'):.0f}, VmHWM {med('hwm_mib'):.1f} MiB")
    p99_0 = statistics.median(r["p99"] for r in results[0])
    p99_n = statistics.median(r["p99"] for r in results[a.clients])
    print(f"p99 with clients / without: {p99_n / p99_0:.3f}")


if __name__ == "__main__":
    sys.exit(main())

#!/usr/bin/python3
"""API tests of `robohop serve` against a running server (CTest: serve_api_test).

Builds the demo map, records a short `navigate --record` run on it, starts
`robohop serve MAP --port 0 --replay RUN` on a free loopback port, and checks
every endpoint, that plans equal `robohop plan --json`, that malformed and
path-traversal requests get 4xx JSON errors, and that SIGINT/SIGTERM stop the
server cleanly.

usage: serve_api_test.py ROBOHOP_BINARY [TEST_MODELS_DIR]
"""
import concurrent.futures
import http.client
import json
import os
import re
import signal
import socket
import struct
import subprocess
import sys
import tempfile
import threading
import time
import unittest
import urllib.parse
import zlib

ROBOHOP = None
MODELS = None  # the test models folder (ROBOHOP_TEST_MODELS_DIR), optional
TMP = None
PNG_MAGIC = b"\x89PNG\r\n\x1a\n"
SKIP = 77  # the exit code CTest reads as skipped (SKIP_RETURN_CODE)


def png(width, height):
    """A PNG of width x height with a pattern (segments to find)."""
    rows = b"".join(b"\0" + b"".join(bytes(((x * 37 + y * 11) % 256, (x // 8 % 2) * 200, (y // 8 % 2) * 200))
                                     for x in range(width)) for y in range(height))

    def chunk(kind, data):
        return struct.pack(">I", len(data)) + kind + data + struct.pack(">I", zlib.crc32(kind + data) & 0xffffffff)

    return (PNG_MAGIC + chunk(b"IHDR", struct.pack(">IIBBBBB", width, height, 8, 2, 0, 0, 0)) +
            chunk(b"IDAT", zlib.compress(rows)) + chunk(b"IEND", b""))


def parse_answer(answer):
    """(status, body) of a raw HTTP answer (None, b"" when there is none)."""
    m = re.match(rb"HTTP/1\.1 (\d{3}) ", answer)
    if not m:
        return None, b""
    return int(m.group(1)), answer.split(b"\r\n\r\n", 1)[1] if b"\r\n\r\n" in answer else b""


class Trickler:
    """Connections that send an unfinished request, then a byte every `every` s
    (never finishing it), until stop(); what the server answered is kept."""

    def __init__(self, port, count, every=1.0):
        self.socks = []
        for _ in range(count):
            s = socket.create_connection(("127.0.0.1", port), timeout=5)
            s.sendall(b"GET /api/info HTTP/1.1\r\nHost: 127.0.0.1\r\nX-Slow: ")
            self.socks.append(s)
        self.answers = [b""] * count
        self.closed = [False] * count
        self.done = threading.Event()
        self.thread = threading.Thread(target=self._run, args=(every,), daemon=True)
        self.thread.start()

    def _run(self, every):
        while not self.done.wait(every):
            for i, s in enumerate(self.socks):
                if self.closed[i]:
                    continue
                try:
                    s.sendall(b"x")
                    s.setblocking(False)
                    try:
                        chunk = s.recv(65536)
                        self.answers[i] += chunk
                        self.closed[i] = not chunk
                    except BlockingIOError:
                        pass
                    finally:
                        s.setblocking(True)
                except OSError:
                    self.closed[i] = True

    def stop(self):
        self.done.set()
        self.thread.join()
        for s in self.socks:
            s.close()


def run(*args, timeout=120):
    return subprocess.run([ROBOHOP, *args], capture_output=True, text=True, timeout=timeout)


class Server:
    """`robohop serve ...` on a free loopback port, stopped by stop()."""

    def __init__(self, *args, env=None):
        self.proc = subprocess.Popen([ROBOHOP, "serve", *args, "--port", "0"], stdout=subprocess.PIPE,
                                     stderr=subprocess.PIPE, text=True, env=env)
        line = self.proc.stdout.readline()  # "robohop: serving MAP at http://127.0.0.1:PORT/ ..."
        m = re.search(r"http://([^/]+):(\d+)/", line)
        if not m:
            self.proc.kill()
            raise RuntimeError("serve printed no address: %r %r" % (line, self.proc.stderr.read()))
        self.host, self.port = m.group(1), int(m.group(2))

    def request(self, method, path, body=None, headers=None, timeout=30):
        conn = http.client.HTTPConnection("127.0.0.1", self.port, timeout=timeout)
        try:
            conn.request(method, path, body=body, headers=headers or {})
            r = conn.getresponse()
            return r.status, r.getheader("Content-Type", ""), r.read()
        finally:
            conn.close()

    def get_json(self, path):
        status, ctype, body = self.request("GET", path)
        return status, ctype, json.loads(body)

    def raw(self, data, timeout=10):
        """Sends raw bytes, returns what the server answered before closing."""
        with socket.create_connection(("127.0.0.1", self.port), timeout=timeout) as s:
            s.sendall(data)
            out = b""
            try:
                while True:
                    chunk = s.recv(65536)
                    if not chunk:
                        break
                    out += chunk
                    if b"\r\n\r\n" in out and len(out) > 4096:
                        break
            except socket.timeout:
                pass
            return out

    def stop(self, sig=signal.SIGTERM, timeout=15):
        self.proc.send_signal(sig)
        try:
            code = self.proc.wait(timeout=timeout)
        except subprocess.TimeoutExpired:
            self.proc.kill()
            raise
        err = self.proc.stderr.read()
        self.proc.stdout.close()
        self.proc.stderr.close()
        return code, err


def setUpModule():
    global TMP, MAP, DEMO, RECORD, SERVER
    TMP = tempfile.TemporaryDirectory(prefix="robohop_serve_test_")
    DEMO = os.path.join(TMP.name, "demo")
    r = run("demo", "-o", DEMO, "--frames", "6")
    assert r.returncode == 0, r.stderr
    MAP = os.path.join(DEMO, "demo.db")
    RECORD = os.path.join(TMP.name, "run")
    global RUN
    last_node = json.loads(run("info", MAP, "--json").stdout)["nodes"] - 1
    r = run("navigate", MAP, "--images", os.path.join(DEMO, "images"), "--goal-node", str(last_node),
            "--max-steps", "3", "--record", RECORD, "--json")
    assert r.returncode == 0, r.stderr
    with open(os.path.join(RECORD, "run.json")) as f:
        RUN = json.load(f)
    assert RUN["frames"] >= 1 and len(RUN["commands"]) == RUN["frames"], RUN
    SERVER = Server(MAP, "--replay", RECORD)


def tearDownModule():
    if SERVER.proc.poll() is None:
        SERVER.stop()
    TMP.cleanup()


class ServeApiTest(unittest.TestCase):
    def test_info(self):
        status, ctype, j = SERVER.get_json("/api/info")
        self.assertEqual(status, 200)
        self.assertEqual(ctype, "application/json")
        info = json.loads(run("info", MAP, "--json").stdout)
        self.assertEqual(j["frames"], 6)
        self.assertEqual(j["nodes"], info["nodes"])
        self.assertEqual(j["map"], "demo.db")
        self.assertFalse(j["query"])
        self.assertEqual(j["replay_steps"], RUN["frames"])

    def test_every_frame_and_its_pngs(self):
        total = 0
        for f in range(6):
            status, _, j = SERVER.get_json("/api/frames/%d" % f)
            self.assertEqual(status, 200)
            self.assertEqual(j["frame"], f)
            total += len(j["segments"])
            for e in j["inter_edges"]:
                self.assertNotEqual(e["frame"], f)
            for kind in ("image", "labels", "figure"):
                status, ctype, body = SERVER.request("GET", "/api/frames/%d/%s.png" % (f, kind))
                self.assertEqual((status, ctype), (200, "image/png"), kind)
                self.assertTrue(body.startswith(PNG_MAGIC))
        self.assertEqual(total, SERVER.get_json("/api/info")[2]["nodes"])

    def test_plan_is_plan_json(self):
        nodes = SERVER.get_json("/api/info")[2]["nodes"]
        for mode in ("intra-dt", "intra-all", "da-all"):
            for a, b in ((0, nodes - 1), (3, nodes // 2), (nodes - 1, 1)):
                status, _, got = SERVER.get_json("/api/plan?from=%d&to=%d&mode=%s" % (a, b, mode))
                self.assertEqual(status, 200, got)
                cli = run("plan", MAP, "--from", str(a), "--to", str(b), "--mode", mode, "--json")
                want = json.loads(cli.stdout)
                del want["map"]
                frames = got.pop("frames")
                if got["nodes"]:
                    self.assertEqual(frames[0], got["nodes"][0]["frame"])
                self.assertEqual(got, want, (mode, a, b))
        status, _, got = SERVER.get_json("/api/plan?from_frame=0&to_frame=5")
        want = json.loads(run("plan", MAP, "--from-frame", "0", "--to-frame", "5", "--json").stdout)
        del want["map"]
        got.pop("frames")
        self.assertEqual(got, want)
        status, ctype, body = SERVER.request("GET", "/api/plan.png?from_frame=0&to_frame=5&mode=intra-all")
        self.assertEqual((status, ctype), (200, "image/png"))
        self.assertTrue(body.startswith(PNG_MAGIC))

    def test_query_without_clip_says_why(self):
        status, ctype, j = SERVER.get_json("/api/query?text=sofa")
        self.assertEqual(status, 400)
        self.assertIn("CLIP", j["error"])

    def test_localize_an_upload(self):
        with open(os.path.join(DEMO, "images", "frame_003.png"), "rb") as f:
            png = f.read()
        status, _, body = SERVER.request("POST", "/api/localize", body=png,
                                         headers={"Content-Type": "application/octet-stream"})
        self.assertEqual(status, 200, body)
        j = json.loads(body)
        self.assertIsNotNone(j["frame"])
        self.assertLessEqual(abs(j["frame"] - 3), 1)
        self.assertGreater(len(j["matches"]), 0)
        status, _, body = SERVER.request("POST", "/api/localize", body=b"GIF89a not really")
        self.assertEqual(status, 400)
        self.assertIn("error", json.loads(body))

    def test_upload_over_the_limit_is_413(self):
        big = b"\xff\xd8\xff" + b"\0" * (17 << 20)
        status, _, body = SERVER.request("POST", "/api/localize", body=big)
        self.assertEqual(status, 413)
        self.assertIn("16777216 bytes", json.loads(body)["error"])

    def test_content_length_is_checked_before_the_body(self):
        # Over the limit: 413 without waiting for the body (the client sends
        # none; the answer must come before the server's 5 s read timeout).
        head = "POST /api/localize HTTP/1.1\r\nHost: 127.0.0.1\r\nContent-Length: %s\r\n\r\n"
        for length, want in (("17825792", 413), ("99999999999999999999999", 413), ("-1", 400), ("abc", 400),
                             ("1 2", 400)):
            status, body = parse_answer(SERVER.raw((head % length).encode(), timeout=4))
            self.assertEqual(status, want, length)
            self.assertIn("Content-Length", json.loads(body)["error"], length)

    def test_an_upload_of_another_aspect_is_refused(self):
        # The CLI's rule (FrameProcessor): an image that does not scale to the
        # map's frame size is refused, naming both sizes, not stretched.
        w, h = SERVER.get_json("/api/info")[2]["frame_list"][0]["width"], SERVER.get_json("/api/info")[2]["frame_list"][0]["height"]
        for size in ((1, 3000), (1, 300), (300, 1), (w, 2 * h)):
            status, _, body = SERVER.request("POST", "/api/localize", body=png(*size),
                                             headers={"Content-Type": "image/png"})
            self.assertEqual(status, 400, (size, body))
            error = json.loads(body)["error"]
            self.assertIn("%dx%d" % size, error)
            self.assertIn("%dx%d" % (w, h), error)
        status, _, body = SERVER.request("POST", "/api/localize", body=png(2 * w, 2 * h),
                                         headers={"Content-Type": "image/png"})
        self.assertEqual(status, 200, body)  # a scale of the map's size is fine

    def test_replay_of_a_recorded_run(self):
        status, _, j = SERVER.get_json("/api/replay")
        self.assertEqual(status, 200)
        steps = RUN["frames"]
        self.assertEqual(j["steps"], steps)
        self.assertEqual(j["commands"], RUN["commands"])
        self.assertEqual(j["goal_node"], RUN["goal_node"])
        with open(os.path.join(RECORD, "frame_%05d.png" % (steps - 1)), "rb") as f:
            want = f.read()
        status, ctype, body = SERVER.request("GET", "/api/replay/%d.png" % (steps - 1))
        self.assertEqual((status, ctype, body), (200, "image/png", want))
        self.assertEqual(SERVER.request("GET", "/api/replay/%d.png" % steps)[0], 404)

    def test_malformed_requests_get_json_4xx(self):
        cases = {
            "/api/frames/6": 404, "/api/frames/x": 400, "/api/frames/-1": 400, "/api/frames/007": 400,
            "/api/frames/1/other.png": 404, "/api/plan": 400, "/api/plan?from=0": 400,
            "/api/plan?from=0&to=1&mode=astar": 400, "/api/plan?from=0&to=99999999": 404,
            "/api/plan?from=1e3&to=1": 400, "/api/query": 400, "/api/query?text=": 400,
            "/api/replay/x.png": 400, "/api/nothing": 404, "/favicon.ico": 404,
        }
        for path, want in cases.items():
            status, ctype, body = SERVER.request("GET", path)
            self.assertEqual(status, want, path)
            self.assertEqual(ctype, "application/json", path)
            self.assertIn("error", json.loads(body), path)
        for method in ("PUT", "DELETE", "PATCH"):
            status, _, body = SERVER.request(method, "/api/info")
            self.assertEqual(status, 405, method)
            self.assertIn("error", json.loads(body))

    def test_path_traversal_is_refused(self):
        paths = ["/../../../../etc/passwd", "/api/frames/../../../../etc/passwd", "/%2e%2e/%2e%2e/etc/passwd",
                 "/api/frames/0/..%2F..%2F..%2Fetc%2Fpasswd", "/api/replay/..%2Frun.json",
                 "/api/replay/..%2F..%2F..%2Fetc%2Fpasswd", "/index.html/../../etc/passwd",
                 "/%2Fetc%2Fpasswd", "//etc/passwd", "/api/replay/frame_00000.png", "/viewer.js%00.png"]
        for p in paths:
            answer = SERVER.raw(("GET %s HTTP/1.1\r\nHost: 127.0.0.1\r\nConnection: close\r\n\r\n" % p).encode())
            status = int(answer.split(b" ", 2)[1]) if answer.startswith(b"HTTP/1.1 ") else None
            self.assertIsNotNone(status, (p, answer[:100]))
            self.assertTrue(400 <= status < 500, (p, status))
            self.assertNotIn(b"root:", answer, p)

    def test_garbage_and_foreign_hosts(self):
        for data in (b"BLAH\r\n\r\n", b"GET\r\n\r\n", b"GET /api/info HTTP/9.9\r\n\r\n",
                     b"GET /" + b"a" * 20000 + b" HTTP/1.1\r\n\r\n", b"\x00\xff" * 100 + b"\r\n\r\n"):
            status, body = parse_answer(SERVER.raw(data))
            self.assertIsNotNone(status, data[:20])
            self.assertTrue(400 <= status < 500, (data[:20], status))
            self.assertIn("error", json.loads(body), data[:20])
        # Only a literal loopback address, localhost or [::1] (any port):
        # a name that merely starts like one may resolve anywhere.
        for host in ("evil.example:80", "127.attacker.example", "127.0.0.1.nip.evil.com", "localhost.evil.com",
                     "127.0.0.256", "127.0.0", "127.0.0.1:80x", "127.0.0.1:", "[::1].evil", "[::1]x", "::1",
                     "127.0.0.1 .evil", "0x7f.0.0.1", "127.00000000000000000000001.0.1", ""):
            status, _, body = SERVER.request("GET", "/api/info", headers={"Host": host})
            self.assertEqual(status, 403, host)
            self.assertIn("error", json.loads(body))
        for host in ("127.0.0.1", "127.0.0.1:%d" % SERVER.port, "127.1.2.3:80", "localhost", "LocalHost:8080",
                     "[::1]", "[::1]:%d" % SERVER.port):
            self.assertEqual(SERVER.request("GET", "/api/info", headers={"Host": host})[0], 200, host)
        self.assertEqual(SERVER.request("GET", "/api/info")[0], 200)  # still serving

    def test_header_limits(self):
        # Each line at most 8 KiB, 64 KiB and 100 lines in all: 431 beyond.
        def get(headers):
            lines = "".join("%s: %s\r\n" % h for h in headers)
            return parse_answer(SERVER.raw(("GET /api/info HTTP/1.1\r\nHost: 127.0.0.1\r\n%s"
                                            "Connection: close\r\n\r\n" % lines).encode()))
        self.assertEqual(get([("X-Long", "a" * 8000)])[0], 200)
        self.assertEqual(get([("X-%d" % i, "v") for i in range(90)])[0], 200)
        for headers in ([("X-Long", "a" * 9000)], [("X-%d" % i, "v") for i in range(1000)],
                        [("X-%d" % i, "a" * 7000) for i in range(10)]):
            status, body = get(headers)
            self.assertEqual(status, 431, (len(headers), len(headers[0][1])))
            self.assertIn("header", json.loads(body)["error"])
        self.assertEqual(SERVER.request("GET", "/api/info")[0], 200)  # still serving

    def test_pipelined_requests_are_all_answered(self):
        # (An empty line before a request line is ignored: RFC 9112 2.2.)
        requests = b"".join(b"\r\nGET /api/frames/%d HTTP/1.1\r\nHost: 127.0.0.1\r\n\r\n" % i for i in range(4))
        requests += b"GET /api/info HTTP/1.1\r\nHost: 127.0.0.1\r\nConnection: close\r\n\r\n"
        with socket.create_connection(("127.0.0.1", SERVER.port), timeout=10) as s:
            s.sendall(requests)
            answer = b""
            while True:
                chunk = s.recv(65536)
                if not chunk:
                    break
                answer += chunk
        answers = []
        while answer:  # status line, headers, Content-Length bytes of body; in order
            head, rest = answer.split(b"\r\n\r\n", 1)
            length = int(re.search(rb"\r\nContent-Length: (\d+)", head, re.I).group(1))
            answers.append((parse_answer(head + b"\r\n\r\n")[0], json.loads(rest[:length])))
            answer = rest[length:]
        self.assertEqual([status for status, _ in answers], [200] * 5)
        self.assertEqual([body.get("frame") for _, body in answers], [0, 1, 2, 3, None])

    def test_page_is_served(self):
        status, ctype, body = SERVER.request("GET", "/")
        self.assertEqual((status, ctype), (200, "text/html; charset=utf-8"))
        self.assertIn(b"viewer.js", body)
        for path, ctype_want in (("/viewer.js", "text/javascript"), ("/viewer.css", "text/css")):
            status, ctype, _ = SERVER.request("GET", path)
            self.assertEqual(status, 200)
            self.assertTrue(ctype.startswith(ctype_want), ctype)

    def test_concurrent_requests(self):
        paths = ["/api/info", "/api/frames/1", "/api/plan?from_frame=0&to_frame=5", "/api/frames/2/labels.png"] * 25
        with concurrent.futures.ThreadPoolExecutor(50) as pool:
            statuses = list(pool.map(lambda p: SERVER.request("GET", p)[0], paths))
        self.assertEqual(statuses, [200] * len(paths))


class ServeQueryTest(unittest.TestCase):
    """/api/query on a map with CLIP vectors (the tiny test CLIP model) is `query --json`."""

    @classmethod
    def setUpClass(cls):
        clip = os.path.join(MODELS or "", "clip_tiny")
        if not MODELS or not os.path.isdir(clip) or os.path.exists(os.path.join(MODELS, "SKIPPED")):
            raise unittest.SkipTest("no test CLIP model (%s): built with libtorch only" % clip)
        cls.map = os.path.join(TMP.name, "clip.db")
        r = run("map", os.path.join(DEMO, "images"), "-o", cls.map, "--clip-model", clip, "--threads", "1")
        # The model is there: a failure to map with it is our bug, not a skip.
        assert r.returncode == 0, "cannot map with the test CLIP model: " + r.stderr.strip()[-300:]
        cls.server = Server(cls.map)

    @classmethod
    def tearDownClass(cls):
        cls.server.stop()

    def test_info_offers_queries(self):
        j = self.server.get_json("/api/info")[2]
        self.assertTrue(j["clip"])
        self.assertTrue(j["query"])

    def test_query_is_query_json(self):
        for text, top in (("red", 5), ("a blue box", 3), ("the closest red to the blue", 5)):
            status, _, got = self.server.get_json("/api/query?" + urllib.parse.urlencode({"text": text, "top": top}))
            self.assertEqual(status, 200, got)
            want = json.loads(run("query", self.map, text, "--top", str(top), "--json").stdout)
            self.assertEqual(got, want, text)
        self.assertEqual(self.server.get_json("/api/query?text=red")[2]["kind"], "text")
        self.assertEqual(self.server.get_json("/api/query?text=red&top=0")[0], 400)


class ServeSlowClientTest(unittest.TestCase):
    """Clients that never finish a request hold no worker, are cut off by the
    request deadline, and do not delay a stop; complete requests are answered."""

    def test_tricklers_do_not_starve_the_server(self):
        s = Server(MAP, "--threads", "2")
        slow = Trickler(s.port, 20)
        try:
            with concurrent.futures.ThreadPoolExecutor(5) as pool:
                statuses = list(pool.map(lambda p: s.request("GET", p, timeout=10)[0], ["/api/info"] * 5))
            self.assertEqual(statuses, [200] * 5)
        finally:
            slow.stop()
            s.stop()

    def test_a_trickler_is_cut_off_by_the_request_deadline(self):
        s = Server(MAP, "--request-timeout", "2")
        slow = Trickler(s.port, 1, every=0.5)
        try:
            for _ in range(100):  # at most 10 s
                if slow.closed[0]:
                    break
                time.sleep(0.1)
            self.assertTrue(slow.closed[0], "a client trickling a byte every 0.5 s was not cut off within 10 s")
            status, body = parse_answer(slow.answers[0])
            self.assertEqual(status, 408, slow.answers[0][:200])
            self.assertIn("2 s", json.loads(body)["error"])
        finally:
            slow.stop()
            s.stop()

    def test_bodies_held_at_once_are_bounded(self):
        # 16 uploads of 16 MiB being received fill the 256 MiB body budget:
        # a 17th is answered 503 at once; once they close, uploads work again.
        s = Server(MAP)
        head = b"POST /api/localize HTTP/1.1\r\nHost: 127.0.0.1\r\nContent-Length: 16777216\r\n\r\n"
        socks = []
        try:
            for _ in range(16):
                c = socket.create_connection(("127.0.0.1", s.port), timeout=5)
                c.sendall(head + b"\xff" * 1000)
                socks.append(c)
            time.sleep(0.5)  # their headers read (a loaded machine too) before the 17th comes
            status, body = parse_answer(s.raw(head, timeout=5))
            self.assertEqual(status, 503)
            self.assertIn("retry", json.loads(body)["error"])
            for c in socks:
                c.close()
            with open(os.path.join(DEMO, "images", "frame_003.png"), "rb") as f:
                frame = f.read()
            for _ in range(50):  # the closes are seen within moments; at most 5 s
                status = s.request("POST", "/api/localize", body=frame)[0]
                if status != 503:
                    break
                time.sleep(0.1)
            self.assertEqual(status, 200)
        finally:
            for c in socks:
                c.close()
            s.stop()

    def test_connections_kept_open_after_an_upload_do_not_hold_its_memory(self):
        # 24 connections, each kept open (a next request begun) after a
        # 15 MiB upload: what they hold is the server's to give back, not the
        # 360 MiB they sent. (glibc's mmap threshold fixed at 1 MiB, so the
        # memory given back leaves the process: its own caching is no count.)
        s = Server(MAP, env=dict(os.environ, MALLOC_MMAP_THRESHOLD_="1048576"))

        def resident_mib():
            with open("/proc/%d/status" % s.proc.pid) as f:
                return int(next(l for l in f if l.startswith("VmRSS")).split()[1]) / 1024

        body = b"\xff" * (15 << 20)
        socks = []
        try:
            before = resident_mib()
            for _ in range(24):
                c = socket.create_connection(("127.0.0.1", s.port), timeout=20)
                c.sendall(b"POST /api/localize HTTP/1.1\r\nHost: 127.0.0.1\r\nContent-Length: %d\r\n\r\n" %
                          len(body) + body)
                head = b""
                while b"\r\n\r\n" not in head:
                    chunk = c.recv(65536)
                    self.assertTrue(chunk, "closed before answering: %r" % head)
                    head += chunk
                self.assertEqual(parse_answer(head)[0], 400)  # not an image
                c.sendall(b"GET /api/info HTTP/1.1\r\n")  # held until the request deadline (30 s)
                socks.append(c)
            grown = resident_mib() - before
            self.assertLess(grown, 64, "24 connections held %.0f MiB after their uploads were answered" % grown)
        finally:
            for c in socks:
                c.close()
            s.stop()

    def test_a_stop_does_not_wait_for_unfinished_requests(self):
        s = Server(MAP)  # the default request deadline (30 s)
        slow = Trickler(s.port, 3)
        idle = socket.create_connection(("127.0.0.1", s.port), timeout=5)
        try:
            self.assertEqual(s.request("GET", "/api/info")[0], 200)
            code, err = s.stop(timeout=10)  # raises when it takes longer
            self.assertEqual(code, 0, err)
        finally:
            slow.stop()
            idle.close()

    def test_a_stop_answers_the_complete_requests_received(self):
        s = Server(MAP, "--threads", "1")
        socks = []
        try:
            for i in range(60):
                c = socket.create_connection(("127.0.0.1", s.port), timeout=20)
                c.sendall(b"GET /api/frames/%d/figure.png HTTP/1.1\r\nHost: 127.0.0.1\r\n"
                          b"Connection: close\r\n\r\n" % (i % 6))
                socks.append(c)
            time.sleep(0.1)
            s.proc.send_signal(signal.SIGTERM)

            def answer(c):
                out = b""
                try:
                    while True:
                        chunk = c.recv(65536)
                        if not chunk:
                            return out
                        out += chunk
                except OSError:
                    return out

            with concurrent.futures.ThreadPoolExecutor(60) as pool:
                statuses = [parse_answer(a)[0] for a in pool.map(answer, socks)]
            self.assertEqual(statuses, [200] * 60)
            # Stopping already (no second signal: once the server's handlers
            # are restored, it would end the process by default).
            self.assertEqual(s.proc.wait(timeout=15), 0, s.proc.stderr.read())
        finally:
            for c in socks:
                c.close()
            if s.proc.poll() is None:
                s.proc.kill()


class ServeLifecycleTest(unittest.TestCase):
    def test_sigint_and_sigterm_stop_cleanly(self):
        for sig, name in ((signal.SIGINT, "SIGINT"), (signal.SIGTERM, "SIGTERM")):
            s = Server(MAP)
            self.assertEqual(s.request("GET", "/api/info")[0], 200)
            code, err = s.stop(sig)
            self.assertEqual(code, 0, err)
            self.assertIn("serve stopped (%s)" % name, err)

    def test_a_signal_right_after_start_stops(self):
        # The signal can come before the listen loop runs (a stop there used
        # to be ignored: the server hung); every start must still stop.
        for i in range(10):
            s = Server(MAP)
            code, err = s.stop(signal.SIGINT)
            self.assertEqual(code, 0, "start %d: %s" % (i, err))

    def test_other_hosts_warn(self):
        s = Server(MAP, "--host", "0.0.0.0")
        code, err = s.stop()
        self.assertEqual(code, 0)
        self.assertIn("warning: --host 0.0.0.0", err)

    def test_a_port_in_use_is_refused(self):
        r = run("serve", MAP, "--port", str(SERVER.port), timeout=30)
        self.assertEqual(r.returncode, 1)
        self.assertIn("cannot bind 127.0.0.1:%d" % SERVER.port, r.stderr)

    def test_bad_arguments(self):
        r = run("serve", os.path.join(TMP.name, "missing.db"), "--port", "0")
        self.assertEqual(r.returncode, 1)
        self.assertIn("missing.db", r.stderr)
        self.assertEqual(run("serve", MAP, "--port", "70000").returncode, 2)
        r = run("serve", MAP, "--port", "0", "--replay", os.path.join(TMP.name, "nowhere"))
        self.assertEqual(r.returncode, 1)
        self.assertIn("nowhere", r.stderr)


if __name__ == "__main__":
    # usage: serve_api_test.py ROBOHOP [MODELS] [--query] [TEST...]: every test class
    # but ServeQueryTest, or (--query) that one alone, whose requirement (the
    # tiny test CLIP model) may be absent: then it exits 77, which CTest
    # reports as skipped (SKIP_RETURN_CODE), with the reason printed.
    ROBOHOP = os.path.abspath(sys.argv.pop(1))
    MODELS = sys.argv.pop(1) if len(sys.argv) > 1 and not sys.argv[1].startswith("-") else None
    query = "--query" in sys.argv
    module = sys.modules[__name__]
    loader = unittest.defaultTestLoader
    classes = [ServeQueryTest] if query else [ServeApiTest, ServeSlowClientTest, ServeLifecycleTest]
    names = [a for a in sys.argv[1:] if not a.startswith("-")]  # e.g. ServeApiTest.test_info
    suite = (loader.loadTestsFromNames(names, module) if names else
             unittest.TestSuite(loader.loadTestsFromTestCase(c) for c in classes))
    result = unittest.TextTestRunner(verbosity=2).run(suite)
    if not result.wasSuccessful():
        sys.exit(1)
    if result.skipped:
        print("SKIPPED: " + "; ".join(sorted({why for _, why in result.skipped})))
        sys.exit(SKIP)
    sys.exit(0)

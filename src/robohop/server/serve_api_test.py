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
import subprocess
import sys
import tempfile
import time
import unittest
import urllib.parse

ROBOHOP = None
MODELS = None  # the test models folder (ROBOHOP_TEST_MODELS_DIR), optional
TMP = None
PNG_MAGIC = b"\x89PNG\r\n\x1a\n"


def run(*args, timeout=120):
    return subprocess.run([ROBOHOP, *args], capture_output=True, text=True, timeout=timeout)


class Server:
    """`robohop serve ...` on a free loopback port, stopped by stop()."""

    def __init__(self, *args):
        self.proc = subprocess.Popen([ROBOHOP, "serve", *args, "--port", "0"], stdout=subprocess.PIPE,
                                     stderr=subprocess.PIPE, text=True)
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
        try:
            status, _, body = SERVER.request("POST", "/api/localize", body=big)
        except (ConnectionResetError, BrokenPipeError):
            return  # refused before the body was read: fine too
        self.assertEqual(status, 413)
        self.assertIn("error", json.loads(body))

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
            answer = SERVER.raw(data)
            if answer:
                self.assertRegex(answer[:12].decode("latin-1"), r"^HTTP/1\.1 4\d\d")
        status, _, body = SERVER.request("GET", "/api/info", headers={"Host": "evil.example:80"})
        self.assertEqual(status, 403)
        self.assertIn("error", json.loads(body))
        self.assertEqual(SERVER.request("GET", "/api/info")[0], 200)  # still serving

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
        if r.returncode != 0:
            raise unittest.SkipTest("cannot map with the test CLIP model: " + r.stderr.strip()[-300:])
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
    ROBOHOP = os.path.abspath(sys.argv.pop(1))
    MODELS = sys.argv.pop(1) if len(sys.argv) > 1 and not sys.argv[1].startswith("-") else None
    unittest.main(verbosity=2)

"""Helpers of the package and docs tests: start hooke-server and read its ports, HTTP GET."""
import os
import re
import select
import signal
import subprocess
import time
import urllib.error
import urllib.request

STARTED = re.compile(r"hooke-server: http://([0-9.]+):(\d+)/ \(WebSocket ws://[0-9.]+:(\d+)/ws\)")


class Failure(Exception):
    pass


def check(cond, what):
    """A failed check names what was expected."""
    if not cond:
        raise Failure(what)


class Server:
    """hooke-server started with `argv` (free ports expected: --port 0 --ws-port 0); the first stdout
    line gives the ports. stderr (the log) is collected."""

    def __init__(self, argv, cwd=None, env=None, preexec=None, timeout=20.0):
        self.argv = argv
        self.log_path = None
        self.proc = subprocess.Popen(argv, cwd=cwd, env=env, stdin=subprocess.DEVNULL, stdout=subprocess.PIPE,
                                     stderr=subprocess.PIPE, start_new_session=True)
        line = b""
        end = time.monotonic() + timeout
        while b"\n" not in line and time.monotonic() < end and self.proc.poll() is None:
            r, _, _ = select.select([self.proc.stdout], [], [], 0.2)
            if r:
                chunk = os.read(self.proc.stdout.fileno(), 4096)
                if not chunk:
                    break
                line += chunk
        m = STARTED.search(line.decode(errors="replace"))
        if not m:
            self.stop()
            raise Failure(f"hooke-server did not start ({' '.join(argv)}): stdout {line!r}, stderr {self.stderr!r}")
        self.host, self.http_port, self.ws_port = m.group(1), int(m.group(2)), int(m.group(3))
        self.base = f"http://{self.host}:{self.http_port}"

    def stop(self, timeout=10.0):
        """SIGTERM, wait; returns the exit status. The log is in self.stderr afterwards."""
        if self.proc.poll() is None:
            self.proc.send_signal(signal.SIGTERM)
        try:
            _, err = self.proc.communicate(timeout=timeout)
        except subprocess.TimeoutExpired:
            os.killpg(self.proc.pid, signal.SIGKILL)
            _, err = self.proc.communicate()
        self.stderr = (err or b"").decode(errors="replace")
        return self.proc.returncode

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        if self.proc.poll() is None:
            self.stop()


def get(url, timeout=15):
    """(status, content-type, body bytes) of a GET; HTTP errors are answers too."""
    try:
        with urllib.request.urlopen(url, timeout=timeout) as r:
            return r.status, r.headers.get("Content-Type", ""), r.read()
    except urllib.error.HTTPError as e:
        return e.code, e.headers.get("Content-Type", ""), e.read()

"""The live view's meshcat server: our own subprocess on 127.0.0.1, stopped by its pid, its ZMQ
channel a Unix socket in a private folder of ours (no TCP port of it to find).

    server = LiveServer(port)        # prints "meshcat viewer: http://127.0.0.1:7000/static/"
    server.send(kind, path, packed)  # one meshcat command, as the viewer packs it
    server.close()
"""

import os
import shutil
import signal
import subprocess
import sys
import tempfile

from ..options import free_port


class LiveServer:
    def __init__(self, port: int):
        import zmq

        self.proc, self.socket = None, None
        web = free_port(port)
        self.private = tempfile.mkdtemp(prefix="toolkit-viewer-")  # 0700: this user's processes alone reach it
        zmq_url = f"ipc://{self.private}/zmq"  # the server's channel: no TCP port another process could find
        self.proc = subprocess.Popen(
            [
                sys.executable,
                "-u",
                "-m",
                "toolkit.viewer.server",
                "--web-port",
                str(web),
                "--zmq-url",
                zmq_url,
                "--parent",
                str(os.getpid()),
            ],
            stdout=subprocess.PIPE,
            stderr=subprocess.DEVNULL,
        )
        lines = [self.proc.stdout.readline().decode().strip() for _ in range(2)]
        if self.proc.poll() is not None or not lines[1].startswith("web_url="):
            self.close()
            raise RuntimeError("the meshcat server did not start")
        self.url = lines[1].split("=", 1)[1]
        self.socket = zmq.Context.instance().socket(zmq.REQ)
        self.socket.connect(zmq_url)
        print(f"meshcat viewer: {self.url}", file=sys.stderr, flush=True)

    def send(self, kind: str, path: str, packed: bytes) -> None:
        self.socket.send_multipart([kind.encode(), path.encode(), packed])
        self.socket.recv()

    def close(self) -> None:
        """Stop the server we started (by its own pid)."""
        if self.socket is not None:
            self.socket.close(linger=0)
            self.socket = None
        if self.proc is not None:
            if self.proc.poll() is None:
                os.kill(self.proc.pid, signal.SIGTERM)
                try:
                    self.proc.wait(5)
                except subprocess.TimeoutExpired:
                    os.kill(self.proc.pid, signal.SIGKILL)
                    self.proc.wait()
            self.proc = None
            shutil.rmtree(self.private, ignore_errors=True)

"""Whether an address is a Dask scheduler's, checked before any work: its form, then Dask's
handshake, in a process of its own and bounded in time, whatever the address answers.

    address = cluster_address(a.cluster)   # --cluster, else $DASK_SCHEDULER_ADDRESS; None: neither
"""

import os
import re
import sys
import threading

ADDRESS = re.compile(r"^(tcp|tls)://(\[[0-9A-Fa-f:.]+\]|[A-Za-z0-9.-]+):(\d{1,5})$")  # scheme://host:port
PROBE_S = 5  # our choice: how long a scheduler may take to answer the handshake before it is said unreachable
PROBE_START_S = 60  # our choice: how long the probe's process may take to import Dask before the handshake
PROBE = (  # the handshake, in a process of its own: whatever the address answers, it cannot hang or fill this one
    "import sys, logging; logging.disable(logging.CRITICAL); from distributed import Client; "
    "print('ready', flush=True); "
    "c = Client(sys.argv[1], timeout=sys.argv[2], set_as_default=False); "
    "print(len(c.scheduler_info().get('workers', {})), flush=True); c.close()"
)


def _handshake(address: str) -> str | None:
    """The probe's answer (the scheduler's worker count, as text), or None where none came within
    PROBE_S of the handshake's start (Dask's own timeout does not bound a server that never answers)."""
    import queue
    import subprocess

    cmd = [sys.executable, "-c", PROBE, address, f"{PROBE_S}s"]
    proc = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.DEVNULL, text=True)
    lines = queue.Queue()

    def read():
        for line in proc.stdout:
            lines.put(line.strip())
        lines.put(None)  # the probe ended

    threading.Thread(target=read, daemon=True).start()
    try:
        if lines.get(timeout=PROBE_START_S) != "ready":
            return None
        return lines.get(timeout=PROBE_S + 1)
    except queue.Empty:
        return None
    finally:
        proc.kill()
        proc.wait()


def check_address(address: str) -> str:
    """The address, if it is a Dask scheduler's, tcp://HOST:PORT (or tls://), that answers Dask's
    handshake within PROBE_S; else a ValueError saying which."""
    where = "--cluster / DASK_SCHEDULER_ADDRESS"
    m = ADDRESS.match(address.strip())
    if not m or not 1 <= int(m.group(3)) <= 65535:
        raise ValueError(
            f"{address!r} is not a Dask scheduler's address: give tcp://HOST:PORT, e.g. tcp://10.0.0.5:8786 ({where})"
        )
    workers = _handshake(address)
    if workers is None or not workers.isdigit():
        said = f"no Dask scheduler answers at {address} within {PROBE_S} s"
        raise ValueError(f"{said}; start one with `dask scheduler`, or check {where}")
    if int(workers) == 0:
        print(f"the Dask scheduler at {address} has no workers yet: jobs wait for one", file=sys.stderr)
    return address


def cluster_address(cluster: str | None = None) -> str | None:
    """--cluster, else $DASK_SCHEDULER_ADDRESS where it is set, checked now, before any work (check_address)."""
    address = cluster or os.environ.get("DASK_SCHEDULER_ADDRESS") or None
    return check_address(address) if address else None

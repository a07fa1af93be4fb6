"""`classroom`: a live page for a class: choose a scene, type a command, watch the plan, run the arm.

    python -m toolkit classroom                    # prints http://127.0.0.1:PORT/?token=... and the instructor's URL
    python -m toolkit classroom --host 10.0.0.5    # a lab network: students open the printed URL
    python -m toolkit classroom --cluster tcp://10.0.0.5:8786   # the students' work on a Dask cluster

The server (toolkit/classroom/server.py) listens on 127.0.0.1, or on the --host address asked for,
on --port or the next free port after it.  It answers only requests that carry its token (in the
printed URL) and name it in their Host.  It stops on Ctrl-C and SIGTERM: a running plan or
execution is cancelled and waited for, and the command exits 130.
"""

import ipaddress
import signal
import sys

from ..options import port, positive_float, positive_int, seed
from . import COMMANDS
from .shared import add_models, add_user_object, user_object


def host_address(text):
    """An IP address of this machine to serve on; 0.0.0.0 and :: (every interface) are refused."""
    try:
        ip = ipaddress.ip_address(text)
    except ValueError:
        raise ValueError(
            f"--host {text!r} is not an IP address (e.g. 127.0.0.1 or this machine's lab address)"
        ) from None
    if ip.is_unspecified:
        raise ValueError(f"--host {text} would serve on every network; name the one address the class uses")
    if ip.is_multicast or str(ip) == "255.255.255.255" or ip.is_reserved:
        raise ValueError(
            f"--host {text} is not a machine's address (a broadcast or multicast one); give this machine's"
        )
    return str(ip)


def add_commands(sub):
    c = sub.add_parser("classroom", help=COMMANDS["classroom"][1])
    c.add_argument("--port", type=port, default=8080, help="the page's port (the next free one from here)")
    c.add_argument(
        "--host",
        default="127.0.0.1",
        metavar="ADDR",
        help="the address to serve on (default 127.0.0.1: this machine only; a lab address lets students in)",
    )
    c.add_argument("--seed", type=seed, default=0, help="the first student's scene; student k gets seed + k")
    c.add_argument(
        "--cluster",
        default=None,
        metavar="ADDRESS",
        help="run the students' plans, executions and checks on this Dask scheduler's workers"
        " (or $DASK_SCHEDULER_ADDRESS)",
    )
    add_room_limits(c)
    add_models(c)
    add_user_object(c)
    c.set_defaults(fn=main)


def add_room_limits(c):
    """--students, --idle-minutes, --joins-per-minute: what one server holds, and for how long."""
    from ..classroom.limits import IDLE_MINUTES, JOINS_PER_MINUTE, MAX_STUDENTS, MEMORY_MB

    c.add_argument(
        "--students",
        type=positive_int,
        default=MAX_STUDENTS,
        help=f"sessions at once (default {MAX_STUDENTS}; about {MEMORY_MB} MB each)",
    )
    c.add_argument(
        "--idle-minutes",
        type=positive_float,
        default=IDLE_MINUTES,
        help=f"a session idle this long is ended and its memory freed (default {IDLE_MINUTES:g})",
    )
    c.add_argument(
        "--joins-per-minute",
        type=positive_int,
        default=JOINS_PER_MINUTE,
        help=f"new sessions one address may open a minute (default {JOINS_PER_MINUTE})",
    )


def main(a):
    import tornado.ioloop

    from ..classroom.room import Room
    from ..classroom.server import serve, url
    from ..dask_address import cluster_address
    from ..trust import new_token

    address = host_address(a.host)
    user = user_object(a)  # a bad mesh: one line and exit 2, before the models load
    cluster = cluster_address(a.cluster)  # checked now: one line and exit 2 where it cannot be reached
    print("loading the models ..." if cluster is None else f"the students' work goes to {cluster}", file=sys.stderr)
    room = Room(
        a.checkpoints,
        a.seed,
        user=user,
        cluster=cluster,
        students=a.students,
        idle_minutes=a.idle_minutes,
        joins_per_minute=a.joins_per_minute,
    )
    token = new_token()
    server, p = serve(room, a.port, token, address)
    print(f"classroom: {url(address, p, token)}", flush=True)
    print(f"instructor: {url(address, p, room.instructor, '/instructor')}", flush=True)
    print("(students open the first URL, the instructor the second; Ctrl-C to stop)", file=sys.stderr)
    loop = tornado.ioloop.IOLoop.current()

    def stop(*_):
        loop.add_callback_from_signal(loop.stop)

    signal.signal(signal.SIGTERM, stop)
    signal.signal(signal.SIGINT, stop)
    try:
        loop.start()
    finally:
        server.stop()
        room.close()
    print("classroom stopped", file=sys.stderr)
    raise KeyboardInterrupt  # stopped by a signal: the command line exits 130

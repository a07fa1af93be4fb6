"""Who may talk to the toolkit's web servers (the classroom and the live viewer's meshcat bridge).

A request is answered only when its `Host` header names the address the server listens on, so a
DNS-rebinding page (evil.example resolving to 127.0.0.1) is refused; a browser's `Origin`, when
it sends one, must be that same address, so no other web page can drive the server.  The
classroom also asks for its token (see classroom/server.py).

    hosts = local_hosts(8080)               # {"127.0.0.1:8080", "localhost:8080"}
    host_allowed("localhost:8080", hosts)   # True
    origin_allowed("http://evil.example:8080", hosts)   # False
"""

import hmac
import secrets
from urllib.parse import urlsplit

LOOPBACK = ("127.0.0.1", "localhost")  # the names a browser on this machine uses for it
TOKEN_BYTES = 18  # our choice: 144 random bits, 24 URL-safe characters


def local_hosts(port: int, address: str = "127.0.0.1") -> frozenset:
    """The `Host` values that name a server on `address`:`port` (loopback names always included)."""
    names = set(LOOPBACK) | {address}
    return frozenset(f"[{n}]:{port}" if ":" in n else f"{n}:{port}" for n in names)


def host_allowed(host: str | None, hosts: frozenset) -> bool:
    return host is not None and host.lower() in hosts


def origin_allowed(origin: str | None, hosts: frozenset) -> bool:
    """True for no Origin (not a browser) or an http(s) Origin on one of `hosts`."""
    if origin is None:
        return True
    parts = urlsplit(origin)
    return parts.scheme in ("http", "https") and parts.netloc.lower() in hosts


def new_token() -> str:
    return secrets.token_urlsafe(TOKEN_BYTES)


def token_matches(given: str | None, token: str) -> bool:
    """A constant-time comparison, so the token cannot be guessed a character at a time."""
    return given is not None and hmac.compare_digest(given.encode(), token.encode())

"""Hosts for tests: Linux network namespaces of the test's own, on one bridge.

``hosts(names)`` makes one namespace per name, joined by veth links to a bridge in the
first one's, each with an address of a subnet of its own; it yields ``name -> (namespace,
address)`` and removes the namespaces (killing what runs in them) even when the test
fails. Root and ``ip`` (iproute2) are needed, as in CI; :func:`unavailable` says why not.
Nothing leaves the namespaces.
"""

from __future__ import annotations

import os
import shutil
import signal
import subprocess
from collections.abc import Iterator, Sequence
from contextlib import contextmanager

SUBNET = "10.213.{}.{}"


def ip(*args: str) -> None:
    subprocess.run(["ip", *args], check=True, capture_output=True, text=True, timeout=30)


def unavailable() -> str | None:
    """Why namespaces cannot be made here, or ``None``."""
    if os.geteuid() != 0:
        return "network namespaces need root"
    if shutil.which("ip") is None:
        return "no ip command (iproute2)"
    return None


@contextmanager
def hosts(names: Sequence[str]) -> Iterator[dict[str, tuple[str, str]]]:
    """One namespace per name on a bridge in the first's: name -> (namespace, address)."""
    tag = f"wh{os.getpid() % 100000}"
    subnet = os.getpid() % 200 + 20
    made: dict[str, tuple[str, str]] = {}
    try:
        for i, host in enumerate(names, start=1):
            namespace = f"{tag}-{host}"
            ip("netns", "add", namespace)
            made[host] = (namespace, SUBNET.format(subnet, i))
            ip("-n", namespace, "link", "set", "lo", "up")
        bridge_ns = made[names[0]][0]
        ip("-n", bridge_ns, "link", "add", "br0", "type", "bridge")
        ip("-n", bridge_ns, "link", "set", "br0", "up")
        ip("-n", bridge_ns, "addr", "add", f"{made[names[0]][1]}/24", "dev", "br0")
        for host in names[1:]:
            namespace, address = made[host]
            near, far = f"{tag}{host}w", f"{tag}{host}h"
            ip("link", "add", near, "type", "veth", "peer", "name", far)
            ip("link", "set", near, "netns", bridge_ns)
            ip("link", "set", far, "netns", namespace)
            ip("-n", bridge_ns, "link", "set", near, "master", "br0")
            ip("-n", bridge_ns, "link", "set", near, "up")
            ip("-n", namespace, "addr", "add", f"{address}/24", "dev", far)
            ip("-n", namespace, "link", "set", far, "up")
        yield made
    finally:
        for namespace, _ in made.values():
            pids = subprocess.run(["ip", "netns", "pids", namespace], capture_output=True,
                                  text=True).stdout.split()
            for pid in pids:
                try:
                    os.kill(int(pid), signal.SIGKILL)
                except (ProcessLookupError, ValueError):
                    pass
            subprocess.run(["ip", "netns", "del", namespace], capture_output=True)

"""Shoal's udpm port map (docs/PROTOCOL.md, "Ports").

The same function as orchestrator/include/shoal/runtime/ports.h (C/C++),
checked against the test vectors of docs/PROTOCOL.md by the tests:

    base + 0   SHOAL_GRANT, SHOAL_RUN_END, SHOAL_ABORT, SHOAL_ALIVE
    base + 1   SHOAL_JOIN, SHOAL_DONE, SHOAL_HEARTBEAT
    base + 2 + (FNV-1a-64(whole channel name) mod 127)   every other channel

`shoal channels SCENARIO --json` prints the same URLs for a scenario.
"""

FNV1A64_OFFSET_BASIS = 14695981039346656037
FNV1A64_PRIME = 1099511628211
HASHED_PORTS = 127
PORT_BLOCK = 2 + HASHED_PORTS  # ports base .. base + 128

DEFAULT_GROUP = "239.255.76.67"
DEFAULT_BASE_PORT = 7667

_CONTROL = ("SHOAL_GRANT", "SHOAL_RUN_END", "SHOAL_ABORT", "SHOAL_ALIVE")
_REPORT = ("SHOAL_JOIN", "SHOAL_DONE", "SHOAL_HEARTBEAT")


def fnv1a64(data):
    """Standard FNV-1a, 64 bits, of bytes (a str is UTF-8 encoded)."""
    if isinstance(data, str):
        data = data.encode("utf-8")
    h = FNV1A64_OFFSET_BASIS
    for b in data:
        h = ((h ^ b) * FNV1A64_PRIME) & 0xFFFFFFFFFFFFFFFF
    return h


def port_offset(channel):
    """Port of `channel` relative to the base port."""
    if channel in _CONTROL:
        return 0
    if channel in _REPORT:
        return 1
    return 2 + fnv1a64(channel) % HASHED_PORTS


def udpm_url(group, port, ttl):
    return "udpm://%s:%d?ttl=%d" % (group, port, ttl)


def channel_url(channel, group=DEFAULT_GROUP, base_port=DEFAULT_BASE_PORT, ttl=0, lcm_url=None):
    """The LCM URL carrying `channel`: `lcm_url` itself in single-URL mode."""
    if lcm_url:
        return lcm_url
    return udpm_url(group, base_port + port_offset(channel), ttl)

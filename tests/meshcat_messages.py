"""Meshcat's scene commands as a browser receives them, read back for tests.

Meshcat's ``StaticHtml`` embeds each command as a msgpack message in a base64
``data:`` URL; :func:`messages` opens them with the small msgpack reader
below, so tests check what the browser will be told (objects, colours, the
animation's keyframes).
"""

import base64
import re
import struct


def messages(html: str) -> list[dict]:
    """The Meshcat commands embedded in a StaticHtml page."""
    found = re.findall(r"data:application/octet-binary;base64,([A-Za-z0-9+/=]+)", html)
    assert found, "no embedded Meshcat data"
    messages = []
    for blob in found:
        data = base64.b64decode(blob)
        message, end = _unpack(data, 0)
        assert end == len(data)
        messages.append(message)
    return messages


# A minimal msgpack reader (https://github.com/msgpack/msgpack/blob/master/spec.md),
# enough for Meshcat's messages: typed arrays come back as ("ext", code, bytes).
_FIXED = {0xCA: ">f", 0xCB: ">d", 0xCC: ">B", 0xCD: ">H", 0xCE: ">I", 0xCF: ">Q"}
_FIXED.update({0xD0: ">b", 0xD1: ">h", 0xD2: ">i", 0xD3: ">q"})
_SIZED = {0xC4: (">B", "bin"), 0xC5: (">H", "bin"), 0xC6: (">I", "bin")}
_SIZED.update({0xD9: (">B", "str"), 0xDA: (">H", "str"), 0xDB: (">I", "str")})
_SIZED.update({0xDC: (">H", "array"), 0xDD: (">I", "array")})
_SIZED.update({0xDE: (">H", "map"), 0xDF: (">I", "map")})
_SIZED.update({0xC7: (">B", "ext"), 0xC8: (">H", "ext"), 0xC9: (">I", "ext")})


def _unpack(data: bytes, i: int):
    byte = data[i]
    i += 1
    if byte <= 0x7F:
        return byte, i
    if byte >= 0xE0:
        return byte - 0x100, i
    if byte <= 0x8F:
        return _unpack_map(data, i, byte & 0x0F)
    if byte <= 0x9F:
        return _unpack_array(data, i, byte & 0x0F)
    if byte <= 0xBF:
        n = byte & 0x1F
        return data[i : i + n].decode(), i + n
    if byte in (0xC0, 0xC2, 0xC3):
        return {0xC0: None, 0xC2: False, 0xC3: True}[byte], i
    if byte in _FIXED:
        value = struct.unpack_from(_FIXED[byte], data, i)[0]
        return value, i + struct.calcsize(_FIXED[byte])
    if 0xD4 <= byte <= 0xD8:  # fixext 1, 2, 4, 8, 16
        n = 1 << (byte - 0xD4)
        return ("ext", data[i], bytes(data[i + 1 : i + 1 + n])), i + 1 + n
    size, kind = _SIZED[byte]
    n = struct.unpack_from(size, data, i)[0]
    i += struct.calcsize(size)
    if kind == "array":
        return _unpack_array(data, i, n)
    if kind == "map":
        return _unpack_map(data, i, n)
    if kind == "ext":
        return ("ext", data[i], bytes(data[i + 1 : i + 1 + n])), i + 1 + n
    raw = bytes(data[i : i + n])
    return (raw.decode() if kind == "str" else raw), i + n


def _unpack_array(data, i, n):
    items = []
    for _ in range(n):
        item, i = _unpack(data, i)
        items.append(item)
    return items, i


def _unpack_map(data, i, n):
    items = {}
    for _ in range(n):
        key, i = _unpack(data, i)
        items[key], i = _unpack(data, i)
    return items, i

#!/usr/bin/env python3
"""Prints the sRGB tables of include/deepimage/Srgb.h (kSrgbDecode, kSrgbThreshold) as C++.

Each entry is the double-precision IEC 61966-2-1 curve rounded to float, written as a hex float
so the header holds the exact bits. Run it, paste the output and run clang-format if the tables ever change.
"""
import re
import struct


def to_float(x):
    return struct.unpack("f", struct.pack("f", x))[0]


def srgb_to_linear(c):
    return c / 12.92 if c <= 0.04045 else ((c + 0.055) / 1.055) ** 2.4


def literal(x):
    m = re.match(r"0x([01])\.([0-9a-f]*)p([+-]\d+)", float.hex(to_float(x)))
    frac = m.group(2).rstrip("0")
    return "0x%s%sp%s" % (m.group(1), "." + frac if frac else "", m.group(3)) + "f"


def table(name, values):
    lines, line = [], "   "
    for item in (literal(v) for v in values):
        if len(line) + len(item) + 2 > 100:
            lines.append(line)
            line = "   "
        line += " " + item + ","
    lines.append(line)
    return "inline constexpr float %s[256] = {\n%s\n};" % (name, "\n".join(lines))


decode = [to_float(srgb_to_linear(k / 255.0)) for k in range(256)]
threshold = [0.0] + [to_float(srgb_to_linear((k - 0.5) / 255.0)) for k in range(1, 256)]
for k in range(1, 256):
    assert decode[k - 1] < threshold[k] <= decode[k]
print(table("kSrgbDecode", decode))
print(table("kSrgbThreshold", threshold))

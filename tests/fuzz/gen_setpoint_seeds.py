#!/usr/bin/env python3
"""Seeds for fuzz_setpoint (record format in fuzz_setpoint.cpp): the controller engaged on the
optimizer path with sane, garbage, NaN and hanging answers, late ticks and junk frames.
Usage: gen_setpoint_seeds.py OUTDIR"""
import os, struct, sys

def rec(op, *data):
    b = bytes([op]) + bytes(data)
    return b + bytes(12 - len(b))

def status(speed, torque=1800.0):
    s = int((speed + 60) / 120 * 65535)
    t = int((torque + 100000) / 200000 * 65535)
    return rec(0, 0, s & 255, s >> 8, t & 255, t >> 8, 16)

def driller(enable, controller, target):
    t = int(target / 50 * 65535)
    return rec(2, 0, controller * 2 + (1 if enable else 0), t & 255, t >> 8)

def answer(*u16, status=1):  # status byte: % 3 - 1 -> 0 for 1
    b = b"".join(struct.pack("<H", v) for v in u16)
    return rec(4, 0, *b, status)

KEEP = 0x40 | 0x80  # also the last status and the last panel command this tick

def keep(r):
    return bytes([r[0] | KEEP]) + r[1:]

def engaged():
    out = [status(7.0), status(7.0), driller(True, 0, 7.0)]
    out += [rec(6 | KEEP)] * 20
    return out

seeds = {
    "engaged_sane": engaged() + [keep(answer(7005, 7005, 7005, 7005))] + [rec(6 | KEEP)] * 30,
    "engaged_nan": engaged() + [keep(answer(0, 0, 0, 0)), rec(6 | KEEP)] * 15,
    "engaged_huge": engaged() + [keep(answer(3, 3, 3, 3)), keep(answer(4, 4, 4, 4))] * 15,
    "engaged_garbage": engaged() + [keep(rec(5, 0, *struct.pack("<d", 1e9))),
                                    keep(rec(5, 0, *struct.pack("<d", -3.0)))] * 12,
    "engaged_hang": engaged() + [rec(6 | 8 | KEEP)] * 10 + [rec(6 | KEEP)] * 10,
    "engaged_late": engaged() + [rec(6 | 0x30 | KEEP), keep(answer(20000, 20000, 20000, 20000))] * 8,
    "engaged_switch": engaged() + [driller(True, 1, 9.0)] + [rec(6 | KEEP)] * 10 +
                      [driller(True, 4, 12.0)] + [rec(6 | KEEP)] * 10 + [keep(status(12.0))] * 10,
    "junk_frames": engaged() + [keep(rec(3, i, *range(i, i + 8), i)) for i in range(30)],
}
os.makedirs(sys.argv[1], exist_ok=True)
for name, recs in seeds.items():
    with open(os.path.join(sys.argv[1], name), "wb") as f:
        f.write(b"".join(recs))
print(f"wrote {len(seeds)} seeds to {sys.argv[1]}")

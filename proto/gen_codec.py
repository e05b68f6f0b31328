#!/usr/bin/env python3
"""Generates the C++ codec and the docs frame table from proto/rig.dbc.

The DBC is the single source of truth: CMake runs this at build time (the header lands in the
build tree) and a ctest entry fails when docs/protocol.md's generated table is stale.

  gen_codec.py DBC --header OUT.hpp      write the codec header
  gen_codec.py DBC --markdown            print the frame and signal tables
  gen_codec.py DBC --check-doc DOC.md    exit 1 if DOC.md's table differs
  gen_codec.py DBC --update-doc DOC.md   rewrite DOC.md's table in place

Only the DBC subset this project uses is accepted; anything else is an error naming the line.
"""
import argparse
import math
import re
import sys
from dataclasses import dataclass, field

BEGIN_MARK = "<!-- BEGIN GENERATED FRAME TABLE (proto/gen_codec.py --update-doc) -->"
END_MARK = "<!-- END GENERATED FRAME TABLE -->"
TIMEOUT_CYCLES = 3  # receivers time a message out after this many cycle times
KNOWN_KEYWORDS = ("VERSION", "NS_", "BS_", "BU_", "VAL_TABLE_", "BO_", "SG_", "CM_",
                  "BA_DEF_", "BA_DEF_DEF_", "BA_", "VAL_")


class DbcError(Exception):
    pass


@dataclass
class Signal:
    name: str
    start: int
    length: int
    intel: bool
    signed: bool
    factor: float
    offset: float
    minimum: float
    maximum: float
    unit: str
    receivers: list
    comment: str = ""
    values: dict = field(default_factory=dict)
    enum: str = ""  # name of the VAL_TABLE_ this signal's values come from

    @property
    def raw_min(self):
        return math.ceil((self.minimum - self.offset) / self.factor - 1e-9)

    @property
    def raw_max(self):
        return math.floor((self.maximum - self.offset) / self.factor + 1e-9)

    @property
    def is_e2e(self):
        return self.name in ("CRC", "AliveCounter")


@dataclass
class Message:
    frame_id: int
    name: str
    dlc: int
    sender: str
    signals: list = field(default_factory=list)
    comment: str = ""
    cycle_ms: int = 0

    def signal(self, name):
        return next((s for s in self.signals if s.name == name), None)

    @property
    def receivers(self):
        out = []
        for s in self.signals:
            out += [r for r in s.receivers if r not in out]
        return out


@dataclass
class Dbc:
    nodes: list = field(default_factory=list)
    tables: dict = field(default_factory=dict)
    messages: list = field(default_factory=list)
    comment: str = ""


def statements(text):
    """Yields (line number, statement) with multi-line strings and ';'-terminated items joined."""
    buf, start, in_ns = "", 0, False
    for no, line in enumerate(text.splitlines(), 1):
        if not buf and not line.strip():
            continue
        if in_ns and line[:1] in (" ", "\t"):
            continue  # NS_ symbol list
        in_ns = not buf and line.startswith("NS_")
        if not buf:
            start = no
        buf += ("\n" if buf else "") + line
        in_string = buf.count('"') % 2 == 1
        head = buf.split(None, 1)[0] if buf.strip() else ""
        needs_semicolon = head in ("CM_", "BA_DEF_", "BA_DEF_DEF_", "BA_", "VAL_", "VAL_TABLE_")
        if in_string or (needs_semicolon and not buf.rstrip().endswith(";")):
            continue
        yield start, buf.strip()
        buf = ""
    if buf:
        raise DbcError(f"line {start}: unterminated statement")


def parse_values(body, where):
    pairs = re.findall(r'(-?\d+)\s+"([^"]*)"', body)
    if not pairs:
        raise DbcError(f"{where}: empty value table")
    return {int(v): n for v, n in pairs}


SG_RE = re.compile(r'SG_\s+(\w+)\s*:\s*(\d+)\|(\d+)@([01])([+-])\s*\(([^,]+),([^)]+)\)\s*'
                   r'\[([^|]+)\|([^\]]+)\]\s*"([^"]*)"\s*(.*)$')


def parse(text):
    dbc, msg = Dbc(), None
    cycle = {}
    for no, st in statements(text):
        where = f"line {no}"
        kw = st.split(None, 1)[0].rstrip(":")
        if kw not in KNOWN_KEYWORDS:
            raise DbcError(f"{where}: unsupported statement '{kw}'")
        if kw == "BU_":
            dbc.nodes = st.split(":", 1)[1].split()
        elif kw == "VAL_TABLE_":
            m = re.match(r'VAL_TABLE_\s+(\w+)\s+(.*);$', st, re.S)
            if not m:
                raise DbcError(f"{where}: bad VAL_TABLE_")
            dbc.tables[m.group(1)] = parse_values(m.group(2), where)
        elif kw == "BO_":
            m = re.match(r'BO_\s+(\d+)\s+(\w+)\s*:\s*(\d+)\s+(\w+)$', st)
            if not m:
                raise DbcError(f"{where}: bad BO_")
            msg = Message(int(m.group(1)), m.group(2), int(m.group(3)), m.group(4))
            dbc.messages.append(msg)
        elif kw == "SG_":
            m = SG_RE.match(st)
            if not m or msg is None:
                raise DbcError(f"{where}: bad SG_ (multiplexed signals are not supported)")
            g = m.groups()
            msg.signals.append(Signal(g[0], int(g[1]), int(g[2]), g[3] == "1", g[4] == "-",
                                      float(g[5]), float(g[6]), float(g[7]), float(g[8]), g[9],
                                      [r.strip() for r in g[10].split(",") if r.strip()]))
        elif kw == "CM_":
            m = re.match(r'CM_\s+(?:(BO_)\s+(\d+)\s+|(SG_)\s+(\d+)\s+(\w+)\s+)?"(.*)"\s*;$', st, re.S)
            if not m:
                raise DbcError(f"{where}: bad CM_")
            text_ = " ".join(m.group(6).split())
            if m.group(1):
                find_msg(dbc, int(m.group(2)), where).comment = text_
            elif m.group(3):
                find_sig(dbc, int(m.group(4)), m.group(5), where).comment = text_
            else:
                dbc.comment = text_
        elif kw == "BA_":
            m = re.match(r'BA_\s+"GenMsgCycleTime"\s+BO_\s+(\d+)\s+(\d+)\s*;$', st)
            if m:
                cycle[int(m.group(1))] = (int(m.group(2)), where)
        elif kw == "VAL_":
            m = re.match(r'VAL_\s+(\d+)\s+(\w+)\s+(.*);$', st, re.S)
            if not m:
                raise DbcError(f"{where}: bad VAL_")
            sig = find_sig(dbc, int(m.group(1)), m.group(2), where)
            sig.values = parse_values(m.group(3), where)
            sig.enum = next((n for n, t in dbc.tables.items() if t == sig.values), "")
            if not sig.enum:
                raise DbcError(f"{where}: VAL_ of {m.group(2)} matches no VAL_TABLE_ "
                               "(the table names the C++ enum)")
    for fid, (ms, where) in cycle.items():
        find_msg(dbc, fid, where).cycle_ms = ms
    validate(dbc)
    return dbc


def find_msg(dbc, fid, where):
    m = next((m for m in dbc.messages if m.frame_id == fid), None)
    if m is None:
        raise DbcError(f"{where}: no message with id {fid}")
    return m


def find_sig(dbc, fid, name, where):
    s = find_msg(dbc, fid, where).signal(name)
    if s is None:
        raise DbcError(f"{where}: message {fid} has no signal {name}")
    return s


def bits_of(sig):
    """Frame bit positions (byte*8 + bit) that a signal occupies."""
    if sig.intel:
        return list(range(sig.start, sig.start + sig.length))
    out, pos = [], sig.start
    for _ in range(sig.length):
        out.append(pos)
        pos = pos + 15 if pos % 8 == 0 else pos - 1
    return out


def defined_bits(m):
    mask = 0
    for sig in m.signals:
        for b in bits_of(sig):
            mask |= 1 << b
    return mask


def validate(dbc):
    ids = set()
    for m in dbc.messages:
        w = f"message {m.name}"
        if m.frame_id in ids or m.frame_id > 0x7FF:
            raise DbcError(f"{w}: duplicate or non-11-bit id {m.frame_id:#x}")
        ids.add(m.frame_id)
        if m.dlc != 8:
            raise DbcError(f"{w}: DLC must be 8 (classic CAN)")
        if m.cycle_ms <= 0:
            raise DbcError(f"{w}: GenMsgCycleTime missing")
        if m.sender not in dbc.nodes:
            raise DbcError(f"{w}: unknown sender {m.sender}")
        crc, cnt = m.signal("CRC"), m.signal("AliveCounter")
        if not crc or (crc.start, crc.length, crc.intel) != (0, 8, True):
            raise DbcError(f"{w}: needs CRC at 0|8@1+ (E2E profile 1 layout)")
        if not cnt or (cnt.start, cnt.length, cnt.intel) != (8, 4, True):
            raise DbcError(f"{w}: needs AliveCounter at 8|4@1+ (E2E profile 1 layout)")
        used = set()
        for s in m.signals:
            ws = f"{w} signal {s.name}"
            b = bits_of(s)
            if not 1 <= s.length <= 32 or min(b) < 0 or max(b) >= 8 * m.dlc:
                raise DbcError(f"{ws}: does not fit the frame")
            if used & set(b):
                raise DbcError(f"{ws}: overlaps another signal")
            used |= set(b)
            lo = -(1 << (s.length - 1)) if s.signed else 0
            hi = (1 << (s.length - 1)) - 1 if s.signed else (1 << s.length) - 1
            if s.factor <= 0 or s.raw_min < lo or s.raw_max > hi or s.raw_min > s.raw_max:
                raise DbcError(f"{ws}: range [{s.minimum}|{s.maximum}] not representable")
            for r in s.receivers:
                if r not in dbc.nodes:
                    raise DbcError(f"{ws}: unknown receiver {r}")
    for m in dbc.messages:
        if m.name == "SimTruth" and "STICKSLIPD" in m.receivers:
            raise DbcError("SimTruth must not be received by STICKSLIPD")


# ---------------------------------------------------------------- C++ generation

def snake(name):
    s = re.sub(r'(?<=[a-z0-9])([A-Z])', r'_\1', name)
    return re.sub(r'([A-Z]+)([A-Z][a-z])', r'\1_\2', s).lower()


def camel_enum(n):
    return "".join(p.capitalize() for p in n.lower().split("_"))


def int_type(sig):
    if sig.signed:
        return "int16_t" if sig.length <= 16 else "int32_t"
    return "uint8_t" if sig.length <= 8 else "uint16_t" if sig.length <= 16 else "uint32_t"


def cpp_type(sig):
    """Value table -> enum; 1 bit without unit -> bool; no unit -> integer; else physical double."""
    if sig.enum:
        return sig.enum
    if sig.unit == "":
        return "bool" if sig.length == 1 else int_type(sig)
    return "double"


def num(x):
    r = repr(float(x))
    return r if ("e" in r or "." in r) else r + ".0"


def status_bits(sig):
    return [(int(b), n) for b, n in re.findall(r'bit(\d+)=([A-Z0-9_]+)', sig.comment)]


def config_name(n):
    """A value's name in config files and on command lines: lower case, '-' for '_'."""
    return n.lower().replace("_", "-")


def gen_config_names(w, name, table):
    values = sorted(table)
    w(f"// {name}'s values in value order, and their names in config files (lower case, '-').")
    w(f"inline constexpr std::array<{name}, {len(values)}> k{name}Values{{")
    w("    " + ", ".join(f"{name}::{camel_enum(table[v])}" for v in values) + "};")
    w(f"inline const char* config_name({name} v) noexcept {{")
    w("  switch (v) {")
    for v in values:
        w(f'    case {name}::{camel_enum(table[v])}: return "{config_name(table[v])}";')
    w("  }\n  return \"?\";\n}")
    w(f"inline bool from_config_name(std::string_view s, {name}& out) noexcept {{")
    w(f"  for (const {name} v : k{name}Values)")
    w("    if (s == config_name(v)) {\n      out = v;\n      return true;\n    }")
    w("  return false;\n}\n")


def gen_header(dbc, src):
    o = []
    w = o.append
    w(f"// Generated from {src} by proto/gen_codec.py at build time. Do not edit.")
    w("#pragma once")
    w("#include <array>\n#include <cstdint>\n#include <cstdio>\n#include <string>\n#include <string_view>\n")
    w('#include "stickslip/proto/codec_support.hpp"\n')
    w("namespace stickslip::proto {\n")
    w(f"inline constexpr uint32_t kTimeoutCycles = {TIMEOUT_CYCLES};\n")
    for name, table in dbc.tables.items():
        w(f"enum class {name} : uint8_t {{")
        for v in sorted(table):
            w(f"  {camel_enum(table[v])} = {v},")
        w("};")
        w(f"inline const char* to_string({name} v) noexcept {{")
        w("  switch (v) {")
        for v in sorted(table):
            w(f'    case {name}::{camel_enum(table[v])}: return "{table[v]}";')
        w("  }\n  return \"?\";\n}")
        gen_config_names(w, name, table)
    for m in dbc.messages:
        w(f"// {m.comment}")
        w(f"struct {m.name} {{")
        w(f"  static constexpr uint32_t kId = {m.frame_id:#05x};")
        w(f"  static constexpr uint8_t kDlc = {m.dlc};")
        w(f"  static constexpr uint32_t kCycleMs = {m.cycle_ms};")
        w(f"  static constexpr uint64_t kTimeoutNs = uint64_t{{{m.cycle_ms}}} * kTimeoutCycles * 1000000u;")
        w(f'  static constexpr const char* kName = "{m.name}";')
        w(f"  // Frame bits (byte * 8 + bit) some signal occupies, CRC and counter included.")
        w(f"  static constexpr uint64_t kDefinedBits = {defined_bits(m):#018x}u;")
        for s in m.signals:
            if s.is_e2e:
                continue
            for b, n in status_bits(s):
                w(f"  static constexpr {cpp_type(s)} k{s.name}{camel_enum(n)} = 1u << {b};")
        for s in m.signals:
            if s.is_e2e:
                continue
            t = cpp_type(s)
            init = "{}" if s.enum else "false" if t == "bool" else "0.0" if t == "double" else "0"
            unit = f" {s.unit}" if s.unit else ""
            w(f"  {t} {snake(s.name)} = {init};  // [{s.minimum:g}, {s.maximum:g}]{unit}. {s.comment}")
        w("};\n")
        gen_encode(w, m)
        gen_unpack(w, m)
        w(f"inline DecodeResult decode(const can_frame& f, {m.name}& m) noexcept {{")
        w(f"  const DecodeResult v = detail::verify(f, {m.name}::kId, {m.name}::kDlc);")
        w("  return v == DecodeResult::Ok ? unpack(f, m) : v;\n}\n")
        gen_describe(w, m)
    w("struct MessageInfo {\n  uint32_t id;\n  const char* name;\n  uint8_t dlc;\n"
      "  uint32_t cycle_ms;\n  const char* sender;\n};\n")
    w(f"inline constexpr std::array<MessageInfo, {len(dbc.messages)}> kMessages{{{{")
    for m in dbc.messages:
        w(f'    {{{m.frame_id:#05x}, "{m.name}", {m.dlc}, {m.cycle_ms}, "{m.sender}"}},')
    w("}};\n")
    w("// The ids each node consumes (its CAN_RAW_FILTER), from the DBC's receiver lists.")
    w("namespace rx {")
    for node in dbc.nodes:
        ids = [m.frame_id for m in dbc.messages if node in m.receivers]
        w(f"inline constexpr std::array<uint32_t, {len(ids)}> k{camel_enum(node)}{{"
          + ", ".join(f"{i:#05x}" for i in ids) + "};")
    w("}  // namespace rx\n")
    w("// Decodes any rig-bus frame and hands the message to f (called only on Ok).")
    w("template <class F>\ninline DecodeResult decode_any(const can_frame& frame, F&& f) {")
    w("  if (frame.can_id & (CAN_EFF_FLAG | CAN_ERR_FLAG)) return DecodeResult::UnknownId;")
    w("  switch (frame.can_id & CAN_SFF_MASK) {")
    for m in dbc.messages:
        w(f"    case {m.name}::kId: {{\n      {m.name} m;\n      const DecodeResult r = decode(frame, m);")
        w("      if (r == DecodeResult::Ok) f(m);\n      return r;\n    }")
    w("    default: return DecodeResult::UnknownId;\n  }\n}\n")
    w("}  // namespace stickslip::proto")
    return "\n".join(o) + "\n"


def accessor(s):
    return "intel" if s.intel else "motorola"


def gen_encode(w, m):
    w(f"inline EncodeResult encode(const {m.name}& m, uint8_t counter, can_frame& f) noexcept {{")
    body = [s for s in m.signals if not s.is_e2e]
    for s in body:
        v = f"m.{snake(s.name)}"
        r = f"r_{snake(s.name)}"
        if cpp_type(s) == "double":
            w(f"  int64_t {r} = 0;")
            w(f"  if (!detail::to_raw({v}, {num(s.factor)}, {num(s.offset)}, {s.raw_min}, {s.raw_max}, {r}))")
        else:
            w(f"  const int64_t {r} = static_cast<int64_t>({v});")
            w(f"  if ({r} < {s.raw_min} || {r} > {s.raw_max})")
        w("    return EncodeResult::OutOfRange;")
    w(f"  detail::begin_frame(f, {m.name}::kId, {m.name}::kDlc);")
    for s in body:
        w(f"  detail::put_{accessor(s)}(f.data, {s.start}, {s.length}, static_cast<uint64_t>(r_{snake(s.name)}));")
    w(f"  detail::seal(f, {m.name}::kId, counter);")
    w("  return EncodeResult::Ok;\n}\n")


def gen_unpack(w, m):
    w(f"// Payload only (reserved bits, then ranges); decode() also checks id, DLC and CRC.")
    w(f"inline DecodeResult unpack(const can_frame& f, {m.name}& m) noexcept {{")
    body = [s for s in m.signals if not s.is_e2e]
    w(f"  if (detail::undefined_bits_set(f.data, {m.name}::kDefinedBits))")
    w("    return DecodeResult::ReservedBits;")
    for s in body:
        get = f"detail::get_{accessor(s)}{'_signed' if s.signed else '_u'}"
        w(f"  const int64_t r_{snake(s.name)} = {get}(f.data, {s.start}, {s.length});")
    cond = " ||\n      ".join(f"r_{snake(s.name)} < {s.raw_min} || r_{snake(s.name)} > {s.raw_max}"
                              for s in body)
    w(f"  if ({cond})\n    return DecodeResult::OutOfRange;")
    for s in body:
        t, r = cpp_type(s), f"r_{snake(s.name)}"
        if t == "double":
            val = f"static_cast<double>({r}) * {num(s.factor)} + {num(s.offset)}"
        elif t == "bool":
            val = f"{r} != 0"
        else:
            val = f"static_cast<{t}>({r})"
        w(f"  m.{snake(s.name)} = {val};")
    w("  return DecodeResult::Ok;\n}\n")


def gen_describe(w, m):
    w(f"// One line of text for logs and tools; allocates, so not for the real-time path.")
    w(f"inline std::string describe(const {m.name}& m) {{")
    w("  char buf[256];")
    fmt, args = [m.name], []
    for s in m.signals:
        if s.is_e2e:
            continue
        t, f = cpp_type(s), f"m.{snake(s.name)}"
        unit = f" {s.unit}" if s.unit else ""
        if s.enum:
            fmt.append(f"{snake(s.name)}=%s")
            args.append(f"to_string({f})")
        elif t == "double":
            digits = max(0, -math.floor(math.log10(s.factor) + 1e-9))
            fmt.append(f"{snake(s.name)}=%.{digits}f{unit}")
            args.append(f)
        elif t == "bool":
            fmt.append(f"{snake(s.name)}=%d")
            args.append(f"{f} ? 1 : 0")
        else:
            fmt.append(f"{snake(s.name)}=%lld{unit}")
            args.append(f"static_cast<long long>({f})")
    w(f'  std::snprintf(buf, sizeof buf, "{" ".join(fmt)}", {", ".join(args)});')
    w("  return buf;\n}\n")


# ---------------------------------------------------------------- Markdown

def fmt_num(x):
    return f"{x:g}"


def gen_markdown(dbc):
    o = [BEGIN_MARK, "", "### Frames", "",
         "| ID | Message | Sender | Receivers | Cycle (ms) | Timeout (ms) | DLC | Purpose |",
         "|---|---|---|---|---|---|---|---|"]
    for m in dbc.messages:
        o.append(f"| `{m.frame_id:#05x}` | {m.name} | {m.sender} | {', '.join(m.receivers)} | "
                 f"{m.cycle_ms} | {m.cycle_ms * TIMEOUT_CYCLES} | {m.dlc} | {m.comment} |")
    o += ["", "### Signals", "",
          "| Message | Signal | Start bit | Length | Byte order | Sign | Factor | Offset | "
          "Range | Unit | Values / meaning |",
          "|---|---|---|---|---|---|---|---|---|---|---|"]
    for m in dbc.messages:
        for s in m.signals:
            if s.is_e2e:
                what = ("CRC-8/SAE-J1850 over id low, id high, bytes 1..7" if s.name == "CRC"
                        else "alive counter, +1 (mod 16) per frame")
            elif s.values:
                what = ", ".join(f"{v}={n}" for v, n in sorted(s.values.items())) + \
                       (f". {s.comment}" if s.comment else "")
            else:
                what = s.comment
            o.append(f"| {m.name} | {s.name} | {s.start} | {s.length} | "
                     f"{'Intel (@1)' if s.intel else 'Motorola (@0)'} | "
                     f"{'signed' if s.signed else 'unsigned'} | {fmt_num(s.factor)} | "
                     f"{fmt_num(s.offset)} | {fmt_num(s.minimum)} .. {fmt_num(s.maximum)} | "
                     f"{s.unit} | {what} |")
    o += ["", END_MARK]
    return "\n".join(o) + "\n"


def doc_table(doc_text, path):
    a, b = doc_text.find(BEGIN_MARK), doc_text.find(END_MARK)
    if a < 0 or b < a:
        raise DbcError(f"{path}: generated-table markers not found")
    return a, b + len(END_MARK) + 1


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("dbc")
    g = ap.add_mutually_exclusive_group(required=True)
    g.add_argument("--header")
    g.add_argument("--markdown", action="store_true")
    g.add_argument("--check-doc")
    g.add_argument("--update-doc")
    a = ap.parse_args()
    try:
        with open(a.dbc, encoding="utf-8") as f:
            dbc = parse(f.read())
        if a.header:
            text = gen_header(dbc, "proto/rig.dbc")
            try:
                with open(a.header, encoding="utf-8") as f:
                    if f.read() == text:
                        return 0  # unchanged: keep the timestamp, avoid rebuilds
            except FileNotFoundError:
                pass
            with open(a.header, "w", encoding="utf-8") as f:
                f.write(text)
        elif a.markdown:
            sys.stdout.write(gen_markdown(dbc))
        else:
            path = a.check_doc or a.update_doc
            with open(path, encoding="utf-8") as f:
                doc = f.read()
            s, e = doc_table(doc, path)
            want = gen_markdown(dbc)
            if a.check_doc:
                if doc[s:e] != want:
                    print(f"{path}: frame table is stale; run: proto/gen_codec.py {a.dbc} "
                          f"--update-doc {path}", file=sys.stderr)
                    return 1
            else:
                with open(path, "w", encoding="utf-8") as f:
                    f.write(doc[:s] + want + doc[e:])
    except (DbcError, OSError) as e:
        print(f"gen_codec: {a.dbc}: {e}", file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())

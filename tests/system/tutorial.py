#!/usr/bin/env python3
"""Runs docs/tutorial.md's command lines and checks the figures its output blocks show.

The tutorial is made of fenced blocks this script reads:
  ```toml file=PATH      a file the reader writes (the script writes it, PATH under the work dir)
  ```sh                  command lines the reader types, run in order with bash from the work dir
  ```text                the output of the sh block before it (stdout; `--write` regenerates it)
  <!-- check: REGEX ± TOL -->   after a text block: REGEX's first group, a number, in the
                         committed block and in today's output agree within TOL (absolute, or
                         "N%" relative); without a group, REGEX must match today's output.
A ```sh block whose info string says `no-test` is shown but not run (building the tree).

The work dir holds symlinks to the source tree's config/, tests/, tools/, docs/ and to the build
dir as build/, and a fresh out/: the command lines run as written, from a clean state. The one
change allowed: `--duration N` above --max-duration is run for --max-duration (the tutorial says
which runs the test shortens).

  tests/system/tutorial.py SOURCE_DIR BUILD_DIR [--write] [--max-duration S] [--keep DIR]
"""
import argparse
import os
import re
import shutil
import subprocess
import sys
import tempfile
import time

FENCE = re.compile(r"^```(\w*)(.*)$")
CHECK = re.compile(r"^<!-- check: (.*?) ± ([0-9.]+%?) -->$|^<!-- check: (.*?) -->$")


def parse(text):
    """The tutorial as a list of (kind, info, body lines, start, end) and check comments."""
    lines = text.split("\n")
    items, i = [], 0
    while i < len(lines):
        m = FENCE.match(lines[i])
        if m and m.group(1):
            j = i + 1
            while j < len(lines) and lines[j] != "```":
                j += 1
            if j == len(lines):
                sys.exit(f"tutorial: line {i + 1}: a ``` block that does not end")
            items.append({"kind": m.group(1), "info": m.group(2).strip(), "body": lines[i + 1:j],
                          "start": i, "end": j})
            i = j + 1
            continue
        c = CHECK.match(lines[i])
        if c:
            regex = c.group(1) if c.group(1) is not None else c.group(3)
            items.append({"kind": "check", "regex": regex, "tol": c.group(2), "line": i + 1})
        i += 1
    return lines, items


def work_dir(source, build, keep):
    d = keep or tempfile.mkdtemp(prefix="tutorial-")
    os.makedirs(d, exist_ok=True)
    for name in ("config", "tests", "tools", "docs"):
        link = os.path.join(d, name)
        if not os.path.lexists(link):
            os.symlink(os.path.join(source, name), link)
    if not os.path.lexists(os.path.join(d, "build")):
        os.symlink(build, os.path.join(d, "build"))
    shutil.rmtree(os.path.join(d, "out"), ignore_errors=True)
    return d


def shortened(cmd, max_duration):
    def cut(m):
        return f"--duration {min(float(m.group(1)), max_duration):g}"
    return re.sub(r"--duration ([0-9.]+)", cut, cmd) if max_duration else cmd


def number(regex, text, where):
    m = re.search(regex, text, re.M)
    if not m:
        return None
    if not m.groups():
        return True
    try:
        return float(m.group(1))
    except ValueError:
        sys.exit(f"tutorial: {where}: check /{regex}/ caught {m.group(1)!r}, not a number")


def within(have, want, tol):
    if tol.endswith("%"):
        return abs(have - want) <= abs(want) * float(tol[:-1]) / 100
    return abs(have - want) <= float(tol) + 1e-12


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("source")
    ap.add_argument("build")
    ap.add_argument("--doc", default="docs/tutorial.md")
    ap.add_argument("--write", action="store_true", help="regenerate the output blocks from today's run")
    ap.add_argument("--max-duration", type=float, default=0, help="run --duration N for at most this long [s]")
    ap.add_argument("--keep", help="work in this directory (kept) instead of a temporary one")
    a = ap.parse_args()
    doc = os.path.join(a.source, a.doc)
    lines, items = parse(open(doc).read())
    wd = work_dir(os.path.abspath(a.source), os.path.abspath(a.build), a.keep)
    failures, checks, last_out, last_text, replace = [], 0, None, None, []
    for k, it in enumerate(items):
        if it["kind"] == "toml" and it["info"].startswith("file="):
            path = os.path.join(wd, it["info"][5:].split()[0])
            os.makedirs(os.path.dirname(path), exist_ok=True)
            open(path, "w").write("\n".join(it["body"]) + "\n")
        elif it["kind"] == "sh" and "no-test" not in it["info"]:
            cmd = shortened("\n".join(it["body"]), a.max_duration)
            t0 = time.monotonic()
            print(f"tutorial: line {it['start'] + 1}: {cmd.splitlines()[0]} ...", flush=True)
            r = subprocess.run(["bash", "-eo", "pipefail", "-c", cmd], cwd=wd, capture_output=True, text=True)
            print(f"tutorial:   exit {r.returncode}, {time.monotonic() - t0:.0f} s", flush=True)
            if r.returncode != 0:
                failures.append(f"line {it['start'] + 1}: `{cmd}` exit {r.returncode}\n{r.stdout[-2000:]}{r.stderr[-2000:]}")
            last_out, last_text = r.stdout, None
            nxt = items[k + 1] if k + 1 < len(items) else None
            if nxt and nxt["kind"] == "text":
                last_text = "\n".join(nxt["body"])
                replace.append((nxt, r.stdout.rstrip("\n").split("\n")))
        elif it["kind"] == "check":
            checks += 1
            where = f"line {it['line']}"
            if last_out is None:
                failures.append(f"{where}: a check before any command")
                continue
            have = number(it["regex"], last_out, where)
            if have is None:
                failures.append(f"{where}: /{it['regex']}/ not in today's output")
                continue
            if have is True or a.write:
                continue
            want = number(it["regex"], last_text or "", where)
            if not isinstance(want, float):
                failures.append(f"{where}: /{it['regex']}/ not in the tutorial's output block")
            elif not within(have, want, it["tol"]):
                failures.append(f"{where}: /{it['regex']}/ is {have:g} today, the tutorial shows {want:g} (± {it['tol']})")
    if a.write:
        for blk, out in reversed(replace):
            lines[blk["start"] + 1:blk["end"]] = out
        open(doc, "w").write("\n".join(lines))
        print(f"tutorial: {doc}: {len(replace)} output blocks written")
    for f in failures:
        print(f"tutorial: FAIL {f}", file=sys.stderr)
    print(f"tutorial: {checks} checks, {len(failures)} failures (work dir {wd})")
    if not a.keep and not failures:
        shutil.rmtree(wd, ignore_errors=True)
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())

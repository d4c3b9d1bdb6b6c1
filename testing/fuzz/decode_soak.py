#!/usr/bin/python3
"""Damaged .awc files through the real command line, `awc decode IN OUTDIR`.

    decode_soak.py AWC_CLI SOURCE.awc WORKDIR [--cases N] [--seed S] [--jobs J]

Copies SOURCE.awc, decodes it clean (twice: the output must be
deterministic), then decodes N damaged copies -- truncations at random
lengths (inside the file header, every section and the trailer among them),
bit flips, random bytes and zeroed ranges aimed at every section, random
section payloads, and whole FRAM sections copied over others of the same
size (where none has the size of another: one frame's payload under
another's section header, its CRC recomputed).  Each case runs in a
directory of its own; OUTDIR is absent before the decode, or, every other
case, exists and is empty.  Every case must end in one of two ways:

  * a non-zero exit status, a short message on stderr that contains "error"
    and the file's name, and no .vtp or .pvd in OUTDIR (nor anywhere under
    it, nor a staging directory beside it: no partial output);
  * exit status 0 and output byte-identical to the clean decode.

Never a signal, never a hang (TIMEOUT seconds per run), never exit 0 with
other output.  The cases follow from the seed alone.  Failing cases are
kept in WORKDIR (input, stderr) for reproduction; exit status 1 if any.
"""

import argparse
import concurrent.futures
import os
import random
import shutil
import struct
import subprocess
import sys
import time
import zlib

TIMEOUT = 20  # seconds per decode
MAX_STDERR_LINES = 4  # "one line-ish": the message, perhaps a hint


def sections(data):
    """(tag, offset, total length) of each section, then the trailer."""
    out = [("file header", 0, 16)]
    at = 16
    end = len(data) - 16
    while at + 12 <= end:
        tag = data[at:at + 4].decode("latin-1")
        (length,) = struct.unpack_from("<Q", data, at + 4)
        total = 16 + length
        if at + total > end:
            raise SystemExit("decode_soak: cannot parse the source file's sections at offset %d" % at)
        out.append((tag, at, total))
        at += total
    if at != end:
        raise SystemExit("decode_soak: the source file's sections do not end at its trailer")
    out.append(("trailer", end, 16))
    return out


def make_cases(data, count, seed):
    """[(description, bytes)] -- deterministic for (data, count, seed)."""
    rng = random.Random(seed)
    parts = sections(data)
    n = len(data)
    cases = []

    def add(what, b):
        cases.append((what, bytes(b)))

    # Whole FRAM sections over others of the same size (and swapped).
    frames = [p for p in parts if p[0] == "FRAM"]
    same = [(a, b) for a in frames for b in frames if a[1] != b[1] and a[2] == b[2]]
    for a, b in same[:4]:
        c = bytearray(data)
        c[b[1]:b[1] + b[2]] = data[a[1]:a[1] + a[2]]
        add("FRAM at %d copied over FRAM at %d (%d bytes)" % (a[1], b[1], a[2]), c)
    # Sizes differ: another frame's payload (cut or zero-padded to fit) under
    # a recomputed section CRC -- a well-formed section with the wrong
    # frame's bytes, which only the index's checksums can tell.
    pairs = [(a, b) for a in frames for b in frames if a[1] != b[1] and a[2] != b[2]]
    rng.shuffle(pairs)
    for a, b in pairs[:0 if same else 4]:
        c = bytearray(data)
        length = b[2] - 16
        payload = data[a[1] + 12:a[1] + a[2] - 4][:length]
        payload += bytes(length - len(payload))
        c[b[1] + 12:b[1] + 12 + length] = payload
        c[b[1] + 12 + length:b[1] + 16 + length] = struct.pack("<I", zlib.crc32(payload) & 0xffffffff)
        add("FRAM at %d: payload of FRAM at %d, section CRC recomputed" % (b[1], a[1]), c)

    # Truncations: at every section boundary, inside each part, anywhere.
    for name, off, length in parts:
        add("truncated to %d (start of %s)" % (off, name), data[:off])
        cut = off + rng.randrange(1, length) if length > 1 else off
        add("truncated to %d (inside %s)" % (cut, name), data[:cut])
    for cut in (0, 1, 8, 15, n - 1, n - 4, n - 8, n - 12):
        add("truncated to %d" % cut, data[:cut])

    def aimed():
        """A random part (weighted to the small ones' share of cases), an offset in it."""
        name, off, length = rng.choice(parts)
        return name, off + rng.randrange(length)

    while len(cases) < count:
        kind = rng.random()
        c = bytearray(data)
        if kind < 0.15:
            cut = rng.randrange(n)
            add("truncated to %d" % cut, data[:cut])
            continue
        name, at = aimed() if rng.random() < 0.6 else ("anywhere", rng.randrange(n))
        if kind < 0.50:
            bit = rng.randrange(8)
            c[at] ^= 1 << bit
            what = "bit %d of byte %d flipped (%s)" % (bit, at, name)
        elif kind < 0.72:
            k = rng.randint(1, 16)
            for i in range(at, min(n, at + k)):
                c[i] = rng.randrange(256)
            what = "%d random bytes at %d (%s)" % (k, at, name)
        elif kind < 0.90:
            k = rng.randint(1, 64)
            c[at:at + k] = bytes(len(c[at:at + k]))
            what = "%d bytes zeroed at %d (%s)" % (k, at, name)
        else:  # a whole section's payload: random bytes, its CRC kept
            name, off, length = rng.choice([p for p in parts if p[0] not in ("file header", "trailer")])
            for i in range(off + 12, off + length - 4):
                c[i] = rng.randrange(256)
            what = "payload of %s at %d replaced by random bytes" % (name, off)
        add(what, c)
    return cases[:count]


def outputs(directory):
    """{name: bytes} of the .vtp and .pvd files in directory."""
    if not os.path.isdir(directory):
        return {}
    got = {}
    for name in sorted(os.listdir(directory)):
        if name.endswith(".vtp") or name.endswith(".pvd"):
            with open(os.path.join(directory, name), "rb") as f:
                got[name] = f.read()
    return got


def leftovers(casedir, name):
    """Paths (relative to casedir) a failed decode must not leave: any .vtp
    or .pvd under OUTDIR, and anything beside the input and OUTDIR (a
    staging directory)."""
    found = []
    for entry in sorted(os.listdir(casedir)):
        if entry not in (name, "out"):
            found.append(entry)
    for root, dirs, files in os.walk(os.path.join(casedir, "out")):
        for f in sorted(files):
            if f.endswith(".vtp") or f.endswith(".pvd"):
                found.append(os.path.relpath(os.path.join(root, f), casedir))
    return found


def decode(cli, path, outdir):
    start = time.monotonic()
    try:
        p = subprocess.run([cli, "decode", path, outdir], stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                           timeout=TIMEOUT)
    except subprocess.TimeoutExpired:
        return None, b"", time.monotonic() - start
    return p.returncode, p.stderr, time.monotonic() - start


def run_case(cli, workdir, index, what, data, clean, name):
    d = os.path.join(workdir, "case-%04d" % index)
    shutil.rmtree(d, ignore_errors=True)
    os.makedirs(d)
    path = os.path.join(d, name)
    with open(path, "wb") as f:
        f.write(data)
    outdir = os.path.join(d, "out")
    if index % 2:  # odd cases: OUTDIR exists (empty) before the decode
        os.makedirs(outdir)
    rc, err, seconds = decode(cli, path, outdir)
    text = err.decode("utf-8", "replace")
    problems = []  # (kind, what)
    if rc is None:
        problems.append(("hang", "no exit within %d s" % TIMEOUT))
    elif rc < 0:
        problems.append(("crash", "killed by signal %d" % -rc))
    elif rc == 0:
        got = outputs(outdir)
        if got != clean:
            differ = sorted(k for k in set(got) | set(clean) if got.get(k) != clean.get(k))
            problems.append(("wrong output", "exit 0 but output differs from the clean decode: %s" % ", ".join(differ)))
    else:
        lines = [l for l in text.splitlines() if l.strip()]
        left = leftovers(d, name)
        if "error" not in text.lower() or name not in text:
            problems.append(("message", "exit %d; stderr does not name the problem (no 'error' or no '%s')" % (rc, name)))
        elif len(lines) > MAX_STDERR_LINES:
            problems.append(("message", "exit %d; %d lines on stderr" % (rc, len(lines))))
        if left:
            problems.append(("partial output", "exit %d but left %d files (%s)" % (
                rc, len(left), ", ".join(left[:3]) + (", ..." if len(left) > 3 else ""))))
    if rc == 0:
        stray = [p for p in leftovers(d, name) if not p.startswith("out" + os.sep)]
        if stray:
            problems.append(("partial output", "exit 0 but left %s" % ", ".join(stray[:3])))
    kind = "+".join(k for k, _ in problems) or None
    problem = "; ".join(w for _, w in problems) or None
    if problem is None:
        shutil.rmtree(d, ignore_errors=True)
    else:
        with open(os.path.join(d, "stderr.txt"), "wb") as f:
            f.write(err)
        with open(os.path.join(d, "case.txt"), "w") as f:
            f.write("%s\n%s\n" % (what, problem))
    return index, what, rc, text, kind, problem, seconds


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("cli")
    ap.add_argument("source")
    ap.add_argument("workdir")
    ap.add_argument("--cases", type=int, default=240)
    ap.add_argument("--seed", type=int, default=20241216)
    ap.add_argument("--jobs", type=int, default=2)
    a = ap.parse_args()
    started = time.monotonic()

    name = "series.awc"
    shutil.rmtree(a.workdir, ignore_errors=True)
    os.makedirs(a.workdir)
    with open(a.source, "rb") as f:
        data = f.read()

    # The clean decode, twice: the comparison needs a deterministic output.
    clean = None
    for k in range(2):
        d = os.path.join(a.workdir, "clean-%d" % k)
        os.makedirs(d)
        shutil.copyfile(a.source, os.path.join(d, name))
        rc, err, seconds = decode(a.cli, os.path.join(d, name), os.path.join(d, "out"))
        if rc != 0:
            sys.exit("decode_soak: the clean file does not decode (exit %s): %s" % (rc, err.decode("utf-8", "replace")))
        got = outputs(os.path.join(d, "out"))
        if not got or not any(n.endswith(".pvd") for n in got):
            sys.exit("decode_soak: the clean decode wrote no .pvd")
        if clean is not None and got != clean:
            sys.exit("decode_soak: two decodes of the clean file differ; the output cannot be compared")
        clean = got
        print("clean decode: %d files, %.2f s" % (len(got), seconds))

    cases = make_cases(data, a.cases, a.seed)
    print("%d cases (seed %d) on %s (%d bytes: %s)" % (
        len(cases), a.seed, a.source, len(data),
        ", ".join("%s %d" % (p[0], p[2]) for p in sections(data))))
    results = []
    with concurrent.futures.ThreadPoolExecutor(max_workers=a.jobs) as pool:
        futures = [pool.submit(run_case, a.cli, a.workdir, i, what, b, clean, name)
                   for i, (what, b) in enumerate(cases)]
        for f in futures:
            results.append(f.result())

    refused = sum(1 for r in results if r[2] not in (0, None) and r[4] is None)
    identical = sum(1 for r in results if r[2] == 0 and r[4] is None)
    failures = [r for r in results if r[4] is not None]
    by_kind = {}
    for r in failures:
        for k in r[4].split("+"):
            by_kind[k] = by_kind.get(k, 0) + 1
    slowest = max(results, key=lambda r: r[6])
    print("refused as they should be: %d; decoded identically: %d; failed: %d %s" % (
        refused, identical, len(failures), by_kind if by_kind else ""))
    print("slowest case: %.2f s (case %d: %s); total %.1f s" % (
        slowest[6], slowest[0], slowest[1], time.monotonic() - started))
    for index, what, rc, text, kind, problem, seconds in failures[:40]:
        first = text.strip().splitlines()[0] if text.strip() else "(no stderr)"
        print("FAIL case %d [%s]: %s -- %s\n    stderr: %s" % (index, kind, what, problem, first[:300]))
    if len(failures) > 40:
        print("... and %d more (see %s)" % (len(failures) - 40, a.workdir))
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())

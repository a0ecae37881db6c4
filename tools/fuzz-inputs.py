#!/usr/bin/env python3
"""Mutation fuzzing of travex's inputs: every reader and loader must answer a corrupt file with
exit 2 and exactly one line on stderr, never a crash, a hang or several lines.

Usage: python3 tools/fuzz-inputs.py [--travex build/tools/travex] [--data ../shared/data]
                                    [--runs 100] [--seed 1] [--only NAME] [--keep DIR]

Each case mutates one file of a real sample (bit flips, truncation, overwritten integers,
replaced numbers, deleted or repeated lines, inserted or filled blocks), runs the command on it
with a 40 s limit, and reports every mutant whose result breaks the rule (kept in --keep). E57
mutants get their page CRCs recomputed so that they reach the XML and binary parsers. Run it on a
build configured with -fsanitize=address,undefined and ASAN_OPTIONS=detect_leaks=0:exitcode=99
to catch memory errors too: they show up as exit codes other than 0 and 2. Needs only Python 3.
"""
import argparse
import os
import random
import re
import shutil
import struct
import subprocess
import sys
import tempfile

HERE = os.path.dirname(os.path.abspath(__file__))
REPO = os.path.dirname(HERE)

CRC32C_TABLE = []
for i in range(256):
    c = i
    for _ in range(8):
        c = (c >> 1) ^ 0x82F63B78 if c & 1 else c >> 1
    CRC32C_TABLE.append(c)


def crc32c(data):
    c = 0xFFFFFFFF
    for x in data:
        c = CRC32C_TABLE[(c ^ x) & 0xFF] ^ (c >> 8)
    return c ^ 0xFFFFFFFF


def fix_e57_pages(data):
    """E57 pages are 1024 bytes: 1020 of data and a big-endian CRC-32C of them."""
    d = bytearray(data[: len(data) // 1024 * 1024] if len(data) >= 1024 else data)
    for p in range(len(d) // 1024):
        d[p * 1024 + 1020 : p * 1024 + 1024] = struct.pack(">I", crc32c(d[p * 1024 : p * 1024 + 1020]))
    return bytes(d)


INTS = [0, 1, 0xFFFFFFFF, 0x7FFFFFFF, 0x80000000, 0xFFFF, 0x10000, 2**40, 2**63 - 1, 2**64 - 1]
NUMBERS = [b"0", b"-1", b"1e308", b"-1e308", b"nan", b"inf", b"99999999999", b"-0", b"1e-320",
           b"abc", b"", b"4294967297"]


def mutate(data, rng):
    d = bytearray(data)
    kind = rng.randrange(7)
    if kind == 0 and len(d) > 1:
        for _ in range(rng.randint(1, 8)):
            i = rng.randrange(len(d))
            d[i] ^= 1 << rng.randrange(8)
    elif kind == 1 and len(d) > 1:
        d = d[: rng.randrange(len(d))]
    elif kind == 2 and len(d) > 8:
        fmt = rng.choice(["<I", "<Q", ">I", ">Q"])
        mask = 0xFFFFFFFF if "I" in fmt else 0xFFFFFFFFFFFFFFFF
        b = struct.pack(fmt, rng.choice(INTS) & mask)
        i = rng.randrange(len(d) - 8)
        d[i : i + len(b)] = b
    elif kind == 3:
        numbers = list(re.finditer(rb"-?\d+(\.\d+)?(e-?\d+)?", bytes(d[:200000])))
        if numbers:
            m = rng.choice(numbers)
            d[m.start() : m.end()] = rng.choice(NUMBERS)
    elif kind == 4:
        lines = bytes(d).split(b"\n")
        if len(lines) > 2:
            i = rng.randrange(len(lines))
            op = rng.randrange(3)
            if op == 0:
                del lines[i]
            elif op == 1:
                lines.insert(i, lines[i])
            else:
                lines[i] = lines[i][: rng.randrange(len(lines[i]) + 1)]
            d = bytearray(b"\n".join(lines))
    elif kind == 5 and len(d) > 16:
        i = rng.randrange(len(d))
        n = rng.randint(1, 64)
        d[i : i + n] = bytes([rng.choice([0, 0xFF, 0x41])]) * n
    elif len(d) > 16:
        i, j = rng.randrange(len(d)), rng.randrange(len(d))
        d[i:i] = d[j : j + rng.randint(1, 256)]
    return bytes(d)


def cases(data, tiny):
    """(name, folder or file to copy, file to mutate inside it or None, command template) for
    the recorded samples, the GTSPLIB instances, tiny's world files and the terrain rules (main()
    adds a saved map, a saved model and a --config file)."""
    out = []

    def sample(rel, cmd):
        out.append((os.path.basename(rel), os.path.join(data, rel), None, cmd))

    def inside(folder, rel, cmd, name):
        out.append((name, folder, rel, cmd))

    m = ["map", "{}", "--out", "{out}"]
    for rel in ["ptx_samples/1.2-with-color.ptx", "ptx_samples/multiple-and-transform.ptx",
                "e57_samples/ColourRepresentation.e57", "e57_samples/ZeroPoints.e57",
                "e57_samples/PinholeImageWithDistortionParameters.e57",
                "e57_samples/ColouredCubeFloat.e57", "las_samples/simple.las",
                "las_samples/simple.laz", "pcl_rgbd/colored_cloud.pcd",
                "realsense_bag/single_depth_color_640x480.bag"]:
        sample(rel, m)
    for g in ["11eil51", "14st70", "207si1032"]:
        sample("gtsplib/instances/%s.gtsp" % g, ["gtsp", "{}", "--iterations", "200"])
    for f in ["world.yaml", "terrain.png", "elevation.png", "color.png"]:
        inside(tiny, f, ["explore", "--world", "{}", "--max-time", "30", "--out", "{out}"],
               "world " + f)
    rules = os.path.join(REPO, "datasets", "terrain-rules", "hexapod-courtyard.yaml")
    out.append(("terrain rules", rules, None,
                ["world", "--from", os.path.join(data, "pcl_rgbd", "milk_color.pcd"),
                 "--terrain-rules", "{}", "--out", "{out}"]))
    return out


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--travex", default=os.path.join(REPO, "build", "tools", "travex"))
    ap.add_argument("--data", default=os.path.join(os.path.dirname(REPO), "shared", "data"))
    ap.add_argument("--runs", type=int, default=100, help="mutants per case")
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--only", default="", help="run only the cases whose name contains this")
    ap.add_argument("--keep", default="", help="folder for the mutants that broke the rule")
    a = ap.parse_args()
    if not os.access(a.travex, os.X_OK):
        sys.exit("fuzz-inputs: %s is not an executable (build first)" % a.travex)
    if not os.path.isdir(a.data):
        sys.exit("fuzz-inputs: %s is missing (the shared data)" % a.data)
    work = tempfile.mkdtemp(prefix="travex-fuzz-")
    keep = a.keep or os.path.join(work, "kept")
    os.makedirs(keep, exist_ok=True)
    tiny = os.path.join(REPO, "datasets", "worlds", "tiny")
    planned = cases(a.data, tiny)
    # A saved map and model: one exploration of tiny, then each of its files mutated.
    explored = os.path.join(work, "explored")
    r = subprocess.run([a.travex, "explore", "--world", tiny, "--out", explored],
                       capture_output=True)
    if r.returncode != 0:
        sys.exit("fuzz-inputs: exploring tiny failed: " + r.stderr.decode(errors="replace"))
    for rel in ["grid/grid.yaml", "grid/grid.tif"]:
        planned.append(("map " + rel, os.path.join(explored, "map"), rel,
                     ["evaluate", "--map", "{}", "--world", tiny, "--out", "{out}"]))
    for rel in ["navigation.yaml", "cost_fast.tif", "passability.tif",
                "cost_model/cost_model.json", "cost_model/gait_0.bin"]:
        planned.append(("model " + rel, os.path.join(explored, "model"), rel,
                     ["tour", "--world", tiny, "--tour", "tour1", "--model", "{}", "--out",
                      "{out}"]))
    # A --config file of parameter overrides, read by every subcommand (params is the quickest).
    config = os.path.join(work, "config.yaml")
    with open(config, "w") as f:
        f.write("# overrides\ncost_loss: 12\ncolor_mode: mean\nsensor_range: 3.0\n"
                "gp_length_scale: 0.35\nigng_batch: 4000\n")
    planned.append(("config file", config, None, ["params", "--config", "{}"]))
    rng = random.Random(a.seed)
    broken = 0
    for name, source, rel, cmd in planned:
        if a.only and a.only not in name:
            continue
        seed_file = os.path.join(source, rel) if rel else source
        original = open(seed_file, "rb").read()
        ext = os.path.splitext(seed_file)[1]
        bad = 0
        for k in range(a.runs):
            mutant = mutate(original, rng)
            if ext == ".e57":
                mutant = fix_e57_pages(mutant)
            case_dir = os.path.join(work, "case")
            shutil.rmtree(case_dir, ignore_errors=True)
            if rel:
                shutil.copytree(source, case_dir)
                target = case_dir
                open(os.path.join(case_dir, rel), "wb").write(mutant)
            else:
                os.makedirs(case_dir)
                target = os.path.join(case_dir, "input" + ext)
                open(target, "wb").write(mutant)
            args = [c.replace("{}", target).replace("{out}", os.path.join(work, "out"))
                    for c in cmd]
            shutil.rmtree(os.path.join(work, "out"), ignore_errors=True)
            try:
                p = subprocess.run([a.travex] + args, capture_output=True, timeout=40)
                code, err = p.returncode, p.stderr.decode(errors="replace")
            except subprocess.TimeoutExpired:
                code, err = "timeout", ""
            lines = [l for l in err.strip().split("\n") if l.strip()]
            problem = None
            if code == "timeout":
                problem = "no answer within 40 s"
            elif code not in (0, 2):
                problem = "exit %s" % code
            elif code == 2 and len(lines) != 1:
                problem = "%d lines on stderr" % len(lines)
            if problem:
                bad += 1
                kept = os.path.join(keep, "%s-%d%s" % (re.sub(r"\W", "_", name), k, ext))
                open(kept, "wb").write(mutant)
                print("  %s: %s (%s): %s" % (name, problem, kept, err.strip()[:300]), flush=True)
        broken += bad
        print("%-40s %d of %d mutants broke the rule" % (name, bad, a.runs), flush=True)
    shutil.rmtree(os.path.join(work, "case"), ignore_errors=True)
    shutil.rmtree(os.path.join(work, "out"), ignore_errors=True)
    shutil.rmtree(explored, ignore_errors=True)
    print("fuzz-inputs: %d broke the rule; mutants kept in %s" % (broken, keep))
    return 1 if broken else 0


if __name__ == "__main__":
    sys.exit(main())

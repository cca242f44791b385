"""Two builds of anisofit side by side on the same commands, for a before/after study.

Runs each command under build A and build B alternately (A B A B ...), each in a process of
its own, and prints a Markdown table of the medians: wall time, CPU time (user + system of
the process and its threads), page faults (minor) and peak resident memory. On a shared
machine wall time depends on the load: the table gives the 1-minute load average before and
after, and the CPU time and page faults, which depend on it less.

  python3 bench/ab_commands.py --a OLD/anisofit --b NEW/anisofit --repeats 5 \
      --data DIR   # writes DIR/t5.csv (10^5 samples) and DIR/t6.csv (10^6) unless present

The commands: --version (the start alone), fit of 10^5 and 10^6 samples (no manifest beside
the file: no hash), and compare of 10^5 samples with its report (docs/performance.md).
"""
import argparse
import os
import pathlib
import shutil
import statistics
import subprocess
import sys
import tempfile
import time


def run(argv):
    """Wall, CPU seconds, minor faults and peak RSS (MB) of one process (its own rusage)."""
    start = time.perf_counter()
    child = subprocess.Popen(argv, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
    stderr = child.stderr.read()
    _, status, usage = os.wait4(child.pid, 0)
    wall = time.perf_counter() - start
    child.returncode = os.waitstatus_to_exitcode(status)
    if child.returncode != 0:
        sys.exit(f"ab_commands: {' '.join(argv)} failed ({child.returncode}): {stderr[-500:]}")
    return wall, usage.ru_utime + usage.ru_stime, usage.ru_minflt, usage.ru_maxrss / 1024.0


def synth(binary, count, out):
    if out.exists():
        return
    subprocess.run([binary, "synth", "--model", "takagi", "--param", "a=0.08", "--param", "b=0.3",
                    "--param", "c=1", "--param", "ks=1", "--param", "kd=0.2", "--design",
                    "random", "--count", str(count), "--noise-rel", "0.01", "--seed", "1",
                    "--out", str(out)], check=True, stdout=subprocess.DEVNULL)
    out.with_suffix(".json").unlink(missing_ok=True)  # no manifest: no hash in the timings


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--a", required=True, help="the build before (its anisofit binary)")
    ap.add_argument("--b", required=True, help="the build after")
    ap.add_argument("--repeats", type=int, default=5)
    ap.add_argument("--data", required=True, help="folder for the sample files")
    args = ap.parse_args()
    data = pathlib.Path(args.data)
    data.mkdir(parents=True, exist_ok=True)
    synth(args.b, 100000, data / "t5.csv")
    synth(args.b, 1000000, data / "t6.csv")
    work = pathlib.Path(tempfile.mkdtemp(prefix="anisofit-ab-"))
    commands = [
        ("--version", lambda b: [b, "--version"]),
        ("fit, 10^5 samples", lambda b: [b, "fit", str(data / "t5.csv"), "--model", "takagi",
                                         "--json-out", str(work / "f.json")]),
        ("fit, 10^6 samples", lambda b: [b, "fit", str(data / "t6.csv"), "--model", "takagi",
                                         "--json-out", str(work / "f.json")]),
        ("compare, 10^5 samples", lambda b: [b, "compare", str(data / "t5.csv"), "--out",
                                             str(work / "report"), "--quiet"]),
    ]
    load_before = os.getloadavg()[0]
    rows = []
    try:
        for name, argv in commands:
            results = {"A": [], "B": []}
            for _ in range(args.repeats):
                for key, binary in (("A", args.a), ("B", args.b)):
                    shutil.rmtree(work / "report", ignore_errors=True)
                    results[key].append(run(argv(binary)))
            for key in ("A", "B"):
                cols = list(zip(*results[key]))
                rows.append((name, key, *(statistics.median(c) for c in cols)))
    finally:
        shutil.rmtree(work, ignore_errors=True)
    load_after = os.getloadavg()[0]
    print(f"A = `{args.a}`, B = `{args.b}`; medians of {args.repeats} alternate runs; "
          f"load average {load_before:.1f} before, {load_after:.1f} after.")
    print()
    print("| command | build | wall s | CPU s | page faults | peak RSS MB |")
    print("|---|---|---:|---:|---:|---:|")
    for name, key, wall, cpu, faults, rss in rows:
        print(f"| {name} | {key} | {wall:.3f} | {cpu:.3f} | {faults:.0f} | {rss:.0f} |")


if __name__ == "__main__":
    main()

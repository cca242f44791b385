"""A batch of materials through `anisofit compare`, timed, for docs/performance.md (scripts/bench.sh).

Makes N distinct UTIA tables of model T (`anisofit tabulate --model takagi --param ... --utia
mNN.bin`, N different a, b, ks, kd and psi, RGB: 6 x 48 x 6 x 48 samples each, the size of a
measured UTIA material), then runs

    anisofit compare m01.bin ... mNN.bin --out DIR --jobs J

in a process of its own and times it: wall clock around the process, its CPU time (user +
system) and peak resident memory (os.wait4), materials per minute. Each material's stages come
from the command's own progress lines on standard error: loading (the printed "loaded ...
(X s)"), the fitting (the printed "compared in X s") and the report (from the "compared in" line
to the material's last line, each line timed as it arrives). Prints a Markdown paragraph and
table, or writes them to --markdown.

    python3 bench/batch_bench.py ANISOFIT WORK_DIR [--materials 20] [--jobs 2] [--markdown OUT.md]
"""
import argparse
import os
import pathlib
import random
import re
import statistics
import subprocess
import sys
import time


def make_materials(anisofit, folder, count):
    """count UTIA tables of model T with distinct parameters (a <= b <= c = 1, the paper's
    domain), made from a fixed seed."""
    rng = random.Random(1)
    paths = []
    for k in range(count):
        a = rng.uniform(0.03, 0.2)
        b = rng.uniform(a, 0.6)
        ks = [rng.uniform(0.2, 1.5) for _ in range(3)]
        kd = [rng.uniform(0.02, 0.4) for _ in range(3)]
        psi = rng.uniform(0.0, 180.0)
        path = folder / f"m{k + 1:02d}.bin"
        command = [anisofit, "tabulate", "--model", "takagi", "--quiet", "--param", f"a={a:.4f}",
                   "--param", f"b={b:.4f}", "--param", "c=1",
                   "--param", "ks=" + ",".join(f"{v:.4f}" for v in ks),
                   "--param", "kd=" + ",".join(f"{v:.4f}" for v in kd),
                   "--param", f"psi={psi:.2f}", "--utia", str(path)]
        subprocess.run(command, check=True, stdout=subprocess.DEVNULL)
        paths.append(path)
    return paths


def run_timed(command):
    """Runs command; returns (wall s, CPU s, peak RSS MiB, [(seconds since start, stderr line)])."""
    t0 = time.perf_counter()
    proc = subprocess.Popen(command, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True,
                            bufsize=1)
    lines = []
    for line in proc.stderr:
        lines.append((time.perf_counter() - t0, line.rstrip("\n")))
    _, status, usage = os.wait4(proc.pid, 0)
    wall = time.perf_counter() - t0
    proc.returncode = os.waitstatus_to_exitcode(status)
    if proc.returncode != 0:
        tail = "\n".join(text for _, text in lines[-20:])
        sys.exit(f"batch_bench: '{' '.join(command)}' failed (status {proc.returncode}):\n{tail}")
    return wall, usage.ru_utime + usage.ru_stime, usage.ru_maxrss / 1024.0, lines


def stages(lines, names):
    """Per material: (loading s, fitting s, report s, total s) from its progress lines."""
    out = {}
    for name in names:
        mine = [(t, text[len(name) + 2:]) for t, text in lines if text.startswith(name + ": ")]
        start = next(t for t, text in mine if text.startswith("comparing "))
        loaded = next(text for _, text in mine if text.startswith("loaded "))
        load_s = float(re.search(r"\(([0-9.]+) s\)$", loaded).group(1))
        t_compared, compared = next((t, text) for t, text in mine if text.startswith("compared in "))
        fit_s = float(re.match(r"compared in ([0-9.]+) s", compared).group(1))
        end = mine[-1][0]
        out[name] = (load_s, fit_s, end - t_compared, end - start)
    return out


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("anisofit")
    parser.add_argument("work")
    parser.add_argument("--materials", type=int, default=20)
    parser.add_argument("--jobs", type=int, default=2)
    parser.add_argument("--markdown")
    args = parser.parse_args()
    work = pathlib.Path(args.work)
    (work / "materials").mkdir(parents=True, exist_ok=True)
    print(f"batch_bench: making {args.materials} UTIA materials...", file=sys.stderr)
    paths = make_materials(args.anisofit, work / "materials", args.materials)
    out_dir = work / "reports"
    command = [args.anisofit, "compare", *map(str, paths), "--out", str(out_dir),
               "--jobs", str(args.jobs)]
    print(f"batch_bench: comparing them, --jobs {args.jobs}...", file=sys.stderr)
    load_before = os.getloadavg()[0]
    wall, cpu, peak, lines = run_timed(command)
    load_after = os.getloadavg()[0]
    names = [p.stem for p in paths]
    per = stages(lines, names)
    samples = next(re.search(r"loaded ([0-9]+) samples", text).group(1)
                   for _, text in lines if ": loaded " in text)
    last_material = max(t for t, text in lines if any(text.startswith(n + ": ") for n in names))
    per_minute = 60.0 * len(names) / wall

    def spread(values):
        return (f"{statistics.median(values):.2f} | {min(values):.2f} | {max(values):.2f}")

    md = [
        f"`anisofit compare` of {len(names)} UTIA materials ({samples} RGB samples each, model T "
        f"with {len(names)} different a, b, ks, kd, psi: `bench/batch_bench.py`), `--jobs "
        f"{args.jobs}`, on {os.cpu_count()} hardware threads; 1-minute load average "
        f"{load_before:.2f} at the start, {load_after:.2f} at the end:",
        "",
        f"- {wall:.1f} s wall, {cpu:.1f} s CPU, peak resident memory {peak:.0f} MiB: "
        f"**{per_minute:.1f} materials a minute, {60 * per_minute:.0f} an hour** on this machine;",
        f"- the index and the summaries after the last material: {wall - last_material:.2f} s.",
        "",
        "Each material's stages, from the command's progress lines (median, least and most of "
        f"the {len(names)}; with {args.jobs} at once each runs its fits on one thread):",
        "",
        "| stage | median s | least s | most s |",
        "|:---|---:|---:|---:|",
        "| loading (its \"loaded … (s)\") | " + spread([v[0] for v in per.values()]) + " |",
        "| fitting (its \"compared in\") | " + spread([v[1] for v in per.values()]) + " |",
        "| the report (from \"compared in\" to its last line) | "
        + spread([v[2] for v in per.values()]) + " |",
        "| the material in all (from \"comparing\" to its last line) | "
        + spread([v[3] for v in per.values()]) + " |",
    ]
    text = "\n".join(md) + "\n"
    if args.markdown:
        tmp = pathlib.Path(args.markdown + ".tmp")
        tmp.write_text(text)
        tmp.replace(args.markdown)
    else:
        sys.stdout.write(text)


if __name__ == "__main__":
    main()

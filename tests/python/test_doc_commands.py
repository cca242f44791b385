"""The command examples of README.md and docs/*.md run as written, and where a doc shows what a
command prints, it is what the command prints.

An example is a line in code (an indented or fenced block, `\\` continuations joined) that
starts with `anisofit`, `build/anisofit` or `$B`, or the first code span of a row of the
README's command table. A synopsis is not an example: a line whose words name placeholders
(`DATA.csv`, `DIR`, `FILE`, `K`) is left out, after its `[optional]` parts are dropped. Each
document's examples run in order in one scratch folder, holding `data/` (the repository's) and
the files the examples name but do not make themselves (FIXTURES); each must end with status 0.
"""

import json
import os
import pathlib
import re
import shlex
import shutil
import subprocess

import pytest

from conftest import BINARY, SOURCE_DIR

DOCS = [SOURCE_DIR / "README.md", *sorted((SOURCE_DIR / "docs").glob("*.md"))]
PROGRAM = re.compile(r"^(?:/usr/bin/time\s+)?(anisofit|build/anisofit|\$B)\s")
PLACEHOLDER = re.compile(r"^(?:[A-Z][A-Z_]*(?:\.[a-z]+)?|A|B|C|[A-Z]+/)$")

# Examples left out because they take minutes here; each still has to be in its doc (so
# that this list cannot go stale) and is named with why.
TOO_SLOW = {
    # compare of a whole MERL table (1.46 million samples) in a batch, in both.
    "anisofit compare brushed.csv satin.bin gold.binary --out results/",
    "anisofit compare a.bin b.binary c.csv --out batch --jobs 2",
}


def examples(path):
    """(line number, command) of every example in a Markdown file."""
    found, fenced, pending, start = [], False, "", 0
    for number, line in enumerate(path.read_text().splitlines(), 1):
        if line.startswith("```"):
            fenced = not fenced
            continue
        code = fenced or line.startswith("    ")
        text = line.strip()
        if pending:
            pending += " " + text.rstrip("\\").strip()
            if not text.endswith("\\"):
                found.append((start, pending))
                pending = ""
            continue
        if code and PROGRAM.match(text):
            if text.endswith("\\"):
                pending, start = text.rstrip("\\").strip(), number
            else:
                found.append((number, text))
        elif path.name == "README.md" and text.startswith("| `anisofit "):
            found.append((number, text.split("`")[1]))
    return found


def synopsis(command):
    words = shlex.split(re.sub(r"\[[^\]]*\]", "", command).split("#")[0])
    return any(PLACEHOLDER.match(w) or "|" in w or w == "..." for w in words)


def runnable(command):
    """The example as argv, run with the built binary."""
    text = re.sub(r"\[[^\]]*\]", "", command)
    text = text.split(" #")[0].replace("/tmp/cmp/", "cmp/")
    words = shlex.split(text)
    if words[0] == "/usr/bin/time":
        words = words[1:]
    return [BINARY, *words[1:]]


def make_fixtures(work):
    """The files examples name without making them: sample files of each format, fits."""
    (work / "data").symlink_to(SOURCE_DIR / "data")
    (work / "cmp").mkdir()

    def cli(*args):
        subprocess.run([BINARY, *args, "--quiet"], cwd=work, check=True, capture_output=True)

    cli("synth", "--model", "takagi", "--param", "a=0.05", "--param", "b=0.2", "--design",
        "random", "--count", "400", "--noise-rel", "0.01", "--seed", "1", "--out", "s.csv")
    cli("fit", "s.csv", "--model", "takagi", "--json-out", "fit.json")
    shutil.copy(work / "s.csv", work / "brushed.csv")
    shutil.copy(work / "s.csv", work / "c.csv")
    shutil.copy(work / "s.csv", work / "measured.csv")
    cli("tabulate", "fit.json", "--utia", "satin.bin", "--utia", "a.bin")
    (work / "measurements").mkdir()
    shutil.copy(work / "s.csv", work / "measurements" / "one.csv")
    shutil.copy(work / "s.csv", work / "measurements" / "two.csv")
    (work / "materials.list").write_text("# two materials\nbrushed.csv\nc.csv\n")


def all_examples():
    for doc in DOCS:
        for number, command in examples(doc):
            yield doc, number, command


def test_every_doc_has_its_examples_found():
    """The reader of examples finds what the docs hold (so that an empty pass cannot pass)."""
    counted = {doc.name: len(examples(doc)) for doc in DOCS}
    assert counted["README.md"] >= 10, counted
    assert counted["export.md"] >= 5 and counted["batch.md"] >= 3, counted
    listed = {command for _, _, command in all_examples()}
    assert TOO_SLOW <= listed, TOO_SLOW - listed


@pytest.mark.parametrize("doc", DOCS, ids=lambda d: d.name)
def test_examples_run_as_written(doc, tmp_path):
    todo = [(n, c) for n, c in examples(doc) if not synopsis(c) and c not in TOO_SLOW]
    if not todo:
        pytest.skip(f"{doc.name} holds no runnable example")
    make_fixtures(tmp_path)
    for number, command in todo:
        done = subprocess.run(runnable(command), cwd=tmp_path, capture_output=True, text=True)
        assert done.returncode == 0, f"{doc.name}:{number}: {command}\n{done.stderr}"


def test_the_readme_names_every_key_eval_prints(tmp_path):
    """The README's eval example names the keys of the JSON it prints, all of them."""
    readme = (SOURCE_DIR / "README.md").read_text()
    row = next(line for line in readme.splitlines() if line.startswith("| `anisofit eval "))
    command = row.split("`")[1]
    shown = re.findall(r'"(\w+)":', row.split("`")[3])
    done = subprocess.run(runnable(command), cwd=tmp_path, capture_output=True, text=True)
    assert done.returncode == 0, done.stderr
    assert shown == list(json.loads(done.stdout)), (shown, done.stdout)


def test_the_report_doc_shows_what_the_demo_prints(tmp_path):
    """docs/report.md "Example: the demo" is the demo's summary as it prints it."""
    doc = (SOURCE_DIR / "docs" / "report.md").read_text()
    block = doc.split("The report of `anisofit demo` summarises as", 1)[1].split("```")[1]
    done = subprocess.run([BINARY, "demo", "--quiet"], cwd=tmp_path, capture_output=True,
                          text=True, env={**os.environ, "ANISOFIT_SOURCE_DIR": str(SOURCE_DIR)})
    assert done.returncode == 0, done.stderr
    assert done.stdout.strip() == block.strip()

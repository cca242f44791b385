# docs/python.md: every ```python block of the walkthrough runs, in order, in one namespace
# (as cells of a notebook), from a scratch directory.
import os
import pathlib
import re

from conftest import SOURCE_DIR


def blocks():
    text = (SOURCE_DIR / "docs" / "python.md").read_text()
    return re.findall(r"^```python\n(.*?)^```", text, flags=re.S | re.M)


def test_the_walkthrough_has_examples():
    assert len(blocks()) >= 5


def test_every_example_of_the_walkthrough_runs(tmp_path, monkeypatch):
    # Property: the examples run as written; an exception in any of them fails this test.
    monkeypatch.chdir(tmp_path)
    namespace = {"__name__": "__walkthrough__"}
    for i, code in enumerate(blocks()):
        exec(compile(code, f"docs/python.md block {i + 1}", "exec"), namespace)

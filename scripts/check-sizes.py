#!/usr/bin/env python3
"""Fails when a source file of the library, app/ or python/ is over 800 lines, or holds a
function whose body is over 150 lines (tests, benchmarks and fuzz targets aside): past those
sizes a reader loses the thread (docs/architecture.md, "Sizes").

A function is found as a brace block opened after a parameter list ")" (with qualifiers such
as const, noexcept, override or a trailing return type between), at any depth that is not
itself inside a function: free functions, member functions in a class body, and functions in
namespaces. Lambdas and blocks inside a function count toward that function. Comments, string
and character literals are skipped. Usage: python3 scripts/check-sizes.py [--list N]
(--list prints the N longest functions too)."""
import os
import re
import subprocess
import sys

MAX_FILE_LINES = 800
MAX_FUNCTION_LINES = 150
FOLDERS = ("core", "brdf", "samples", "fit", "io", "render", "report", "export", "study", "app",
           "python")


def strip(text):
    """The text with comments and literals blanked (newlines kept, so lines still count)."""
    out, i, n = [], 0, len(text)
    while i < n:
        c = text[i]
        if text.startswith("//", i):
            j = text.find("\n", i)
            j = n if j < 0 else j
            out.append(" " * (j - i))
            i = j
        elif text.startswith("/*", i):
            j = text.find("*/", i + 2)
            j = n if j < 0 else j + 2
            out.append(re.sub(r"[^\n]", " ", text[i:j]))
            i = j
        elif text.startswith('R"', i):
            m = re.match(r'R"([^(]*)\(', text[i:])
            end = text.find(")" + m.group(1) + '"', i) if m else -1
            j = n if end < 0 else end + len(m.group(1)) + 2
            out.append(re.sub(r"[^\n]", " ", text[i:j]))
            i = j
        elif c in "\"'":
            # A digit separator (1'000) is not a literal.
            if c == "'" and i > 0 and text[i - 1].isalnum() and i + 1 < n and text[i + 1].isalnum():
                out.append(" ")
                i += 1
                continue
            j = i + 1
            while j < n and text[j] != c:
                j += 2 if text[j] == "\\" else 1
            out.append(c + re.sub(r"[^\n]", " ", text[i + 1:j]) + c)
            i = j + 1
        else:
            out.append(c)
            i += 1
    return "".join(out)


QUALIFIERS = re.compile(r"(\s|const|noexcept|override|final|volatile|&|->\s*[\w:<>,\s*&]+|"
                        r"mutable|try|:\s*[\w:]+\s*[({][^;]*?)*$", re.S)


def functions(text):
    """(name, first line, lines) for every function body in the stripped text."""
    found = []
    stack = []  # for each open brace: (is_function_body, start line, name)
    line = 1
    last_stop = 0  # index just past the last ';', '{' or '}' at the current depth
    for i, c in enumerate(text):
        if c == "\n":
            line += 1
        elif c == "{":
            inside = any(f for f, _, _ in stack)
            head = text[last_stop:i]
            is_function = False
            name = ""
            if not inside:
                close = head.rfind(")")
                if close >= 0 and QUALIFIERS.fullmatch(head[close + 1:]):
                    words = re.findall(r"[~\w:]+(?=\s*\()", head)
                    keyword = re.match(r"\s*(if|for|while|switch|catch|return)\b", head)
                    if words and not keyword and not re.search(r"=\s*\[", head):
                        # A constructor's initializer list holds parentheses of its own: the
                        # name is the first call-like word.
                        name = words[0]
                        is_function = name not in ("if", "for", "while", "switch", "catch")
            stack.append((is_function, line, name))
            last_stop = i + 1
        elif c == "}":
            if stack:
                is_function, start, name = stack.pop()
                if is_function:
                    found.append((name, start, line - start + 1))
            last_stop = i + 1
        elif c == ";":
            last_stop = i + 1
    return found


def main():
    listing = 0
    if len(sys.argv) == 3 and sys.argv[1] == "--list":
        listing = int(sys.argv[2])
    root = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
    files = subprocess.run(["git", "-C", root, "ls-files", "--cached", "--others",
                            "--exclude-standard", *FOLDERS],
                           capture_output=True, text=True, check=True).stdout.split()
    status = 0
    every = []
    for f in sorted(files):
        if not f.endswith((".cc", ".h", ".cpp")):
            continue
        path = os.path.join(root, f)
        if not os.path.exists(path):
            continue
        with open(path, encoding="utf-8") as fh:
            text = fh.read()
        lines = text.count("\n")
        if lines > MAX_FILE_LINES:
            print(f"check-sizes: {f} has {lines} lines (at most {MAX_FILE_LINES})",
                  file=sys.stderr)
            status = 1
        for name, start, length in functions(strip(text)):
            every.append((length, f, start, name))
            if length > MAX_FUNCTION_LINES:
                print(f"check-sizes: {f}:{start}: {name} is {length} lines "
                      f"(at most {MAX_FUNCTION_LINES})", file=sys.stderr)
                status = 1
    for length, f, start, name in sorted(every, reverse=True)[:listing]:
        print(f"{length:5d}  {f}:{start}  {name}")
    if status == 0:
        print(f"check-sizes: no file over {MAX_FILE_LINES} lines, no function over "
              f"{MAX_FUNCTION_LINES}", file=sys.stderr)
    return status


if __name__ == "__main__":
    sys.exit(main())

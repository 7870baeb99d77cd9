#!/usr/bin/env python3
"""doc_blocks.py on fixtures/page.md: which blocks it finds, at which lines, how it reports a
failing block and a broken link. Each check can fail; the first that does exits 1."""

import os
import subprocess
import sys
import tempfile

HERE = os.path.dirname(os.path.abspath(__file__))
TOOL = os.path.join(HERE, "doc_blocks.py")
PAGE = os.path.join(HERE, "fixtures", "page.md")
failures = []
checks = 0


def check(what, ok, detail=""):
    global checks
    checks += 1
    print(("ok   " if ok else "FAIL ") + what + ("" if ok else f": {detail}"))
    if not ok:
        failures.append(what)


def tool(*args):
    p = subprocess.run([sys.executable, TOOL, *args], stdout=subprocess.PIPE,
                       stderr=subprocess.STDOUT, text=True)
    return p.returncode, p.stdout


with tempfile.TemporaryDirectory() as out:
    rc, text = tool("extract", "--root", HERE, "--out", out, PAGE)
    check("extract succeeds", rc == 0, text)
    with open(os.path.join(out, "manifest.txt")) as f:
        rows = [line.strip().split("|") for line in f if line.strip()]
    # The fences open on lines 5 (sh), 10 (python, ~~~) and 14 (cpp, four backticks whose body
    # holds a shorter fence); console and text are not run.
    found = [(r[0], r[1], int(r[2])) for r in rows]
    expected = [("sh", "fixtures/page.md", 5), ("python", "fixtures/page.md", 10),
                ("cpp", "fixtures/page.md", 14)]
    check("runnable blocks and their fence lines", found == expected, found)
    files = {r[0]: r[3] for r in rows}
    with open(files["cpp"]) as f:
        cpp = f.read()
    check("the cpp block keeps its inner fence and names its page line",
          cpp.startswith('#line 15 "fixtures/page.md"\n') and "```not a fence end" in cpp, cpp)

    rc, text = tool("run", "--lang", "sh", "--page", "fixtures/page.md", "--line", "5",
                    files["sh"])
    check("a failing sh block fails", rc == 1, rc)
    check("and is reported by page and line",
          "fixtures/page.md:5: sh block exited 3" in text, text)
    check("its output is shown", "this block fails on purpose" in text, text)
    rc, text = tool("run", "--lang", "python", "--page", "fixtures/page.md", "--line", "10",
                    files["python"])
    check("a passing python block passes", rc == 0 and "ok\n" in text, text)

rc, text = tool("links", "--root", HERE, PAGE)
check("broken links fail the check", rc == 1, text)
lines = text.splitlines()
check("a missing file is named with its line",
      "fixtures/page.md:27: link to 'missing.md': no such file" in lines, text)
check("a missing anchor is named",
      "fixtures/page.md:28: link to '#no-such-heading': no heading with that anchor" in lines,
      text)
check("a good anchor and a link in code are not reported", "1 pages, 2 broken links" in lines,
      text)

sys.path.insert(0, HERE)
import doc_blocks  # noqa: E402

for heading, anchor in [("The paper's experiments", "the-papers-experiments"),
                        ("Joint limits: guard and pull-up recovery",
                         "joint-limits-guard-and-pull-up-recovery"),
                        ("`ntrailer sweep`", "ntrailer-sweep")]:
    got = doc_blocks.github_anchor(heading)
    check(f"anchor of {heading!r}", got == anchor, got)

print(f"{checks - len(failures)} passed, {len(failures)} failed")
sys.exit(1 if failures else 0)

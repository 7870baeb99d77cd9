#!/usr/bin/env python3
"""The code blocks and links of README.md and docs/*.md, as tests.

Fenced blocks are run by their tag: ``cpp`` (a complete program, compiled against
ntrailer::ntrailer by CMake, run here), ``python`` (run by this interpreter with the module
importable) and ``sh`` (bash -euo pipefail with ``ntrailer`` on PATH). Every block runs in a fresh
temporary directory. Other tags (``console``, ``text``, ``yaml``, ...) are not run.

  doc_blocks.py extract --root SRC --out DIR PAGE...   write each runnable block to DIR and a
                                                        manifest DIR/manifest.txt (lang|page|line|file)
  doc_blocks.py run --lang L --page P --line N FILE [--exe EXE]
  doc_blocks.py links --root SRC PAGE...                every relative link resolves (file, anchor)

A failing block is reported as ``PAGE:LINE: LANG block ...``, LINE being the line of the opening
fence, so an editor jumps to it.
"""

import argparse
import os
import re
import subprocess
import sys
import tempfile

RUNNABLE = {"cpp": ".cpp", "python": ".py", "sh": ".sh"}
FENCE = re.compile(r"^(?P<indent> {0,3})(?P<fence>```+|~~~+)\s*(?P<info>[^`]*)$")


def blocks(text):
    """Yield (tag, fence_line, body) for each fenced block; fence_line counts from 1."""
    lines = text.split("\n")
    i = 0
    while i < len(lines):
        m = FENCE.match(lines[i])
        if not m:
            i += 1
            continue
        fence, info, start = m.group("fence"), m.group("info").strip(), i
        tag = info.split()[0].strip("{}.") if info else ""
        body = []
        i += 1
        while i < len(lines) and not (
            lines[i].strip().startswith(fence[0] * len(fence))
            and lines[i].strip().strip(fence[0]) == ""
        ):
            body.append(lines[i])
            i += 1
        if i == len(lines):
            raise SystemExit(f"line {start + 1}: code fence never closed")
        yield tag, start + 1, "\n".join(body) + "\n"
        i += 1


def slug(page):
    return re.sub(r"[^A-Za-z0-9]+", "_", page).strip("_")


def extract(args):
    os.makedirs(args.out, exist_ok=True)
    manifest = []
    for page in args.pages:
        rel = os.path.relpath(page, args.root)
        with open(page, encoding="utf-8") as f:
            text = f.read()
        try:
            found = list(blocks(text))
        except SystemExit as e:
            raise SystemExit(f"{rel}:{e}")
        for tag, line, body in found:
            if tag not in RUNNABLE:
                continue
            name = f"{slug(rel)}_L{line}{RUNNABLE[tag]}"
            path = os.path.join(args.out, name)
            if tag == "cpp":
                # Compiler messages then name the page and its line.
                body = f'#line {line + 1} "{rel}"\n' + body
            old = None
            if os.path.exists(path):
                with open(path, encoding="utf-8") as f:
                    old = f.read()
            if old != body:  # unchanged blocks keep their time stamp: no rebuild
                with open(path, "w", encoding="utf-8") as f:
                    f.write(body)
            manifest.append(f"{tag}|{rel}|{line}|{path}")
    with open(os.path.join(args.out, "manifest.txt"), "w", encoding="utf-8") as f:
        f.write("\n".join(manifest) + ("\n" if manifest else ""))
    return 0


def run(args):
    where = f"{args.page}:{args.line}: {args.lang} block"
    with tempfile.TemporaryDirectory(prefix="ntrailer-doc-") as tmp:
        if args.lang == "cpp":
            cmd = [args.exe]
        elif args.lang == "python":
            cmd = [sys.executable, args.file]
        elif args.lang == "sh":
            cmd = ["bash", "-euo", "pipefail", args.file]
        else:
            print(f"{where}: not a runnable tag", file=sys.stderr)
            return 2
        try:
            p = subprocess.run(
                cmd, cwd=tmp, stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
                timeout=args.timeout)
        except subprocess.TimeoutExpired as e:
            sys.stdout.write((e.stdout or b"").decode("utf-8", "replace"))
            print(f"{where} timed out after {args.timeout} s")
            return 1
        out = p.stdout.decode("utf-8", "replace")
        sys.stdout.write(out)
        if p.returncode != 0:
            print(f"{where} exited {p.returncode}")
            return 1
    print(f"{where}: ok")
    return 0


def github_anchor(heading):
    """The anchor GitHub and mkdocs (toc's default slugify) give a heading."""
    h = re.sub(r"`|\*\*|\*|_(?=\w)|\[|\]\([^)]*\)", "", heading.strip()).lower()
    h = re.sub(r"[^\w\- ]", "", h)
    return re.sub(r"[ ]+", "-", h.strip())


def anchors(path):
    with open(path, encoding="utf-8") as f:
        text = f.read()
    code = {line for _, start, body in blocks(text)
            for line in range(start, start + body.count("\n") + 2)}
    out = set()
    for n, line in enumerate(text.split("\n"), 1):
        m = re.match(r"^#{1,6}\s+(.*?)\s*#*\s*$", line)
        if m and n not in code:
            out.add(github_anchor(m.group(1)))
    return out


LINK = re.compile(r"(?<!\!)\[[^\]]*\]\(([^)\s]+)(?:\s+\"[^\"]*\")?\)|!\[[^\]]*\]\(([^)\s]+)\)")


def links(args):
    bad = []
    for page in args.pages:
        rel = os.path.relpath(page, args.root)
        with open(page, encoding="utf-8") as f:
            text = f.read()
        code = {line for _, start, body in blocks(text)
                for line in range(start, start + body.count("\n") + 2)}
        for n, line in enumerate(text.split("\n"), 1):
            if n in code:
                continue
            line = re.sub(r"`[^`]*`", "", line)
            for m in LINK.finditer(line):
                target = m.group(1) or m.group(2)
                if re.match(r"^[a-z][a-z0-9+.-]*:", target):  # http:, mailto:, ...
                    continue
                file_part, _, anchor = target.partition("#")
                dest = os.path.normpath(
                    os.path.join(os.path.dirname(page), file_part)) if file_part else page
                if not os.path.exists(dest):
                    bad.append(f"{rel}:{n}: link to '{target}': no such file")
                elif anchor and dest.endswith(".md") and anchor not in anchors(dest):
                    bad.append(f"{rel}:{n}: link to '{target}': no heading with that anchor")
    for b in bad:
        print(b)
    print(f"{len(args.pages)} pages, {len(bad)} broken links")
    return 1 if bad else 0


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    sub = ap.add_subparsers(dest="cmd", required=True)
    e = sub.add_parser("extract")
    e.add_argument("--root", required=True)
    e.add_argument("--out", required=True)
    e.add_argument("pages", nargs="+")
    r = sub.add_parser("run")
    r.add_argument("--lang", required=True)
    r.add_argument("--page", required=True)
    r.add_argument("--line", required=True, type=int)
    r.add_argument("--exe")
    r.add_argument("--timeout", type=float, default=120)
    r.add_argument("file")
    k = sub.add_parser("links")
    k.add_argument("--root", required=True)
    k.add_argument("pages", nargs="+")
    args = ap.parse_args()
    return {"extract": extract, "run": run, "links": links}[args.cmd](args)


if __name__ == "__main__":
    sys.exit(main())

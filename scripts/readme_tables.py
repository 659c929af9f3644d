#!/usr/bin/env python3
"""Replaces each block <!-- bench:NAME --> ... <!-- /bench:NAME --> in README.md with the
contents of bench/results/NAME.md, so the README's numbers are what the benches printed."""
import pathlib
import re

root = pathlib.Path(__file__).resolve().parent.parent
readme = root / "README.md"
text = readme.read_text()


def fill(match):
    name = match.group(1)
    body = (root / "bench" / "results" / f"{name}.md").read_text().strip()
    return f"<!-- bench:{name} -->\n{body}\n<!-- /bench:{name} -->"


text = re.sub(r"<!-- bench:([\w-]+) -->.*?<!-- /bench:\1 -->", fill, text, flags=re.S)
readme.write_text(text)

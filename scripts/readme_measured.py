"""Replaces a block of measured figures in README.md (used by scripts/firmware and
scripts/bench-ratios with --write-readme). A block sits between `<!-- measured: NAME -->` and
`<!-- end measured -->`; scripts/tables, which writes the figures that do not depend on the
machine, leaves these blocks alone."""
import os
import re
import sys

README = os.path.join(os.path.dirname(os.path.dirname(os.path.abspath(__file__))), "README.md")


def write(name, text):
    doc = open(README, encoding="utf-8").read()
    block = re.compile(r"(<!-- measured: %s -->\n).*?(<!-- end measured -->)" % re.escape(name), re.S)
    new, count = block.subn(lambda m: m.group(1) + text.rstrip("\n") + "\n" + m.group(2), doc)
    if count != 1:
        sys.exit("README.md: expected one '<!-- measured: %s -->' block, found %d" % (name, count))
    open(README, "w", encoding="utf-8").write(new)
    print("README.md: replaced the '%s' block" % name, file=sys.stderr)

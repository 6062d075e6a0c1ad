"""Replaces a block of measured figures in README.md, or in other docs (scripts/attitude-table,
scripts/firmware and scripts/bench-ratios). A block sits between `<!-- measured: NAME -->` and
`<!-- end measured -->`; scripts/tables, which writes the figures that do not depend on the
machine, leaves these blocks alone."""
import difflib
import os
import re
import sys

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def write(name, text, docs=("README.md",), check=False):
    """Puts `text` in every doc's block NAME. With check, writes nothing and prints a diff of what
    would change. Returns True if some block differed from `text`."""
    block = re.compile(r"(<!-- measured: %s -->\n).*?(<!-- end measured -->)" % re.escape(name), re.S)
    stale = False
    for doc in docs:
        path = os.path.join(ROOT, doc)
        old = open(path, encoding="utf-8").read()
        new, count = block.subn(lambda m: m.group(1) + text.rstrip("\n") + "\n" + m.group(2), old)
        if count != 1:
            sys.exit("%s: expected one '<!-- measured: %s -->' block, found %d" % (doc, name, count))
        if new == old:
            continue
        stale = True
        if check:
            sys.stdout.writelines(difflib.unified_diff(old.splitlines(True), new.splitlines(True), doc, "now", n=0))
        else:
            open(path, "w", encoding="utf-8").write(new)
            print("%s: replaced the '%s' block" % (doc, name), file=sys.stderr)
    return stale

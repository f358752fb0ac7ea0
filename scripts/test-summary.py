#!/usr/bin/env python3
"""Prints 'tests: N passed, N failed, N skipped' from meson's JUnit log of the last run."""
import re
import sys
import xml.etree.ElementTree as ET

# A test's captured output may hold control characters (terminal colours) that XML forbids.
with open(sys.argv[1], encoding="utf-8", errors="replace") as f:
    text = re.sub(r"[\x00-\x08\x0b\x0c\x0e-\x1f]", "", f.read())
root = ET.fromstring(text)
passed = failed = skipped = 0
for case in root.iter("testcase"):
    if case.find("failure") is not None or case.find("error") is not None:
        failed += 1
    elif case.find("skipped") is not None:
        skipped += 1
    else:
        passed += 1
print(f"tests: {passed} passed, {failed} failed, {skipped} skipped")

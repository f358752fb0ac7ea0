#!/usr/bin/env python3
# SPDX-License-Identifier: LGPL-2.1-or-later
"""Prints 'tests: N passed, N failed, N skipped' from meson's JUnit log of the last run.

--skipped also lists each skipped test case with its reason; --skips-only-for PATTERN fails
(exit 1) when a test case was skipped for a reason that does not match PATTERN (a regular
expression), e.g. anything but the development data of ../shared being absent.
"""
import argparse
import re
import sys
import xml.etree.ElementTree as ET

parser = argparse.ArgumentParser()
parser.add_argument("log")
parser.add_argument("--skipped", action="store_true", help="list the skipped test cases")
parser.add_argument("--skips-only-for", metavar="PATTERN")
args = parser.parse_args()

# A test's captured output may hold control characters (terminal colours) that XML forbids.
with open(args.log, encoding="utf-8", errors="replace") as f:
    text = re.sub(r"[\x00-\x08\x0b\x0c\x0e-\x1f]", "", f.read())
root = ET.fromstring(text)
passed = failed = skipped = 0
skips = []
for suite in root.iter("testsuite"):
    for case in suite.iter("testcase"):
        if case.find("failure") is not None or case.find("error") is not None:
            failed += 1
        elif case.find("skipped") is not None or case.get("result") == "skipped":
            skipped += 1
            node = case.find("skipped")
            reason = ""
            if node is not None:
                reason = node.get("message") or (node.text or "")
            if not reason.strip():
                out = case.find("system-out")
                reason = out.text if out is not None and out.text else ""
            # gtest puts "file:line" before the message.
            reason = " ".join(l.strip() for l in reason.splitlines()
                              if l.strip() and not re.match(r"^\S+:\d+$", l.strip()))
            skips.append((f"{suite.get('name', '')} {case.get('name', '')}", reason))
        else:
            passed += 1
if args.skipped:
    for name, reason in skips:
        print(f"skipped: {name}: {reason or '(no reason given)'}")
print(f"tests: {passed} passed, {failed} failed, {skipped} skipped")
if args.skips_only_for:
    wrong = [(n, r) for n, r in skips if not re.search(args.skips_only_for, r)]
    for name, reason in wrong:
        print(f"error: {name} was skipped, but not for want of ../shared: "
              f"{reason or '(no reason given)'}")
    sys.exit(1 if wrong else 0)

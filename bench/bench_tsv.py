# SPDX-License-Identifier: LGPL-2.1-or-later
# The sample files the soak and crowd benchmarks write: a tab-separated header line, one row per
# sample, and "# key=value ..." lines of totals anywhere among them.


def read_samples(path):
    """Returns (rows, summary): each row a dict of the header's names to their text values, and
    the totals as floats."""
    rows, summary = [], {}
    with open(path) as f:
        header = f.readline().rstrip("\n").split("\t")
        for line in f:
            if line.startswith("#"):
                for kv in line[1:].split():
                    k, v = kv.split("=")
                    summary[k] = float(v)
                continue
            rows.append(dict(zip(header, line.rstrip("\n").split("\t"))))
    return rows, summary

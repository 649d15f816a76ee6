# SPDX-License-Identifier: GPL-3.0-or-later
"""report.md without what pipelines/report.py documents as varying between two reports of the
same results (its VARYING patterns and VARYING_COLUMNS): used by test_slurm.py (the local and the
Slurm launcher's reports) and checked by test_reduced.py."""
import re

import report  # its VARYING fields


def report_body(path, results):
    """report.md without what pipelines/report.py documents as varying between two reports of the
    same results (its VARYING patterns and VARYING_COLUMNS: date, wall times, throughputs, CPU costs)."""
    keep, drop = [], []
    for line in open(path):
        line = line.rstrip("\n")
        for pattern in report.VARYING:
            line = re.sub(pattern, "VARYING", line)
        if line.startswith("|"):
            cells = line.strip().strip("|").split("|")
            if any(c in line for c in report.VARYING_COLUMNS):
                drop = [k for k, c in enumerate(cells) if any(v in c for v in report.VARYING_COLUMNS)]
            line = "|".join(c for k, c in enumerate(cells) if k not in drop)
        else:
            drop = []
        keep.append(line.replace(results, "RESULTS"))
    return keep

"""Reading the daemon's JSON log (`rhcd run --log-format json` stderr), for
the scripts that judge or tabulate a run."""

import json
import os
import sys


def final_summary(path):
    """The last final summary in the log at PATH; exits, naming the calling
    script and the file, when the run ended without one."""
    summary = None
    with open(path) as f:
        for line in f:
            if '"kind":"final"' in line:
                summary = json.loads(line)
    if summary is None:
        sys.exit(f"{os.path.basename(sys.argv[0])}: no final summary in {path}")
    return summary

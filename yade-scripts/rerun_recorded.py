#!/usr/bin/env python3
# Re-run the command that made each given Yade results directory, as its run.json recorded it
# (run from the repository root). Plain Python 3; the commands themselves need Yade.
#
#   python3 yade-scripts/rerun_recorded.py reference-data/n1000/yade-forces reference-data/*/yade-forces-*
#
# Exits non-zero at the first failing command, naming it.

import json
import os
import subprocess
import sys


def main():
    dirs = sys.argv[1:]
    if not dirs:
        sys.exit("usage: rerun_recorded.py DIR [DIR ...]")
    for d in dirs:
        path = os.path.join(d, "run.json")
        try:
            command = json.load(open(path))["command"]
        except (OSError, ValueError, KeyError) as e:
            sys.exit("error: %s: no recorded command (%s)" % (path, e))
        if isinstance(command, list):
            command = " ".join(command)
        print("+ %s" % command, flush=True)
        if subprocess.call(command, shell=True) != 0:
            sys.exit("error: %s: the recorded command failed: %s" % (path, command))


main()

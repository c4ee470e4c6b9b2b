#!/bin/sh
# run.sh NAME ARGS...: one blobcast-bench-validate run into tenth/NAME/ (CSVs), its command,
# every printed line and the load at start and end into tenth-NAME.txt (issue 22, tenth round;
# still9/run.sh with ROUND=tenth). Run from the repository root:
# sh bench/results/issue22/tenth/run.sh NAME --only study ...
ROUND=tenth exec sh bench/results/issue22/still9/run.sh "$@"

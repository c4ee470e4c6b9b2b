#!/usr/bin/env bash
# prep11-cmp.sh MAINBIN THISBIN OUTDIR: the tenth round's pictures against main's build,
# file by file (cmp): demand10-cmp.sh's scenes and frames (the 1M replay, the 100k and 10k
# replays, the sheets, the run-up, the poster; dumps in M1, D100K, D10K). That script gives
# THISBIN --lists demand, the viewer's default since the ninth round, so both builds run
# with their defaults. (prep11-cmp.txt was made by a copy of its loop that passed no
# option to either; the same runs, since the option is the default.)
exec "$(dirname "$0")/demand10-cmp.sh" "$@"

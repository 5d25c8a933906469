#!/bin/bash
# usage: [RADIANT_FLAGS="-a DIR ..."] run.sh BINARY TAG LIST...   -> /tmp/real/result_TAG.tsv
# One line per file: status (nonblack | black | error rc=N | timeout), file, first error/warning.
BIN=$1; TAG=$2; shift 2
OUT=/tmp/real/out_$TAG; mkdir -p $OUT; RES=/tmp/real/result_$TAG.tsv; : > $RES
for f in $(cat "$@"); do
  n=$(echo "$f" | sed 's|^\./||; s|[/.]|_|g')
  d=/tmp/real/src/$(dirname "$f")
  err=$( cd "$d" && timeout 180 $BIN render "$(basename "$f")" $RADIANT_FLAGS --spp 4 --width 64 --height 48 --json --output $OUT/$n.png 2>&1 >$OUT/$n.json ); rc=$?
  mean=$(grep -o '"mean_rgb":\[[^]]*\]' $OUT/$n.json 2>/dev/null | head -1 | sed 's/.*\[//; s/\]//')
  if [ $rc -eq 124 ]; then st="timeout"
  elif [ $rc -ne 0 ]; then st="error_rc=$rc"
  elif python3 -c "import sys; v=[float(x) for x in '$mean'.split(',')]; sys.exit(0 if max(v)>1e-6 else 1)" 2>/dev/null; then st="nonblack"
  else st="black"; fi
  first=$(echo "$err" | grep -E "error" | head -1 | sed 's|/tmp/real/src/||g' | cut -c1-200)
  [ -z "$first" ] && first=$(echo "$err" | grep -i "warning" | sed 's|/tmp/real/src/||g' | cut -c1-160 | head -2 | tr '\n' ';')
  printf '%s\t%s\t%s\t%s\n' "$st" "$f" "$mean" "$first" >> $RES
done
cut -f1 $RES | sed 's/_rc=.*//' | sort | uniq -c

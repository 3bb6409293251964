#!/bin/sh
# One device case's CTest test: prints the case's console output and passes only if
# the VM reported "VL-RESULT <case> PASS".   check-result.sh OUT CASE
OUT=$1 CASE=$2
if [ ! -f "$OUT/console.log" ]; then
  echo "devices: no console log in $OUT: the VM did not run (see the devices.vm test)"; exit 1
fi
tr -d '\r' < "$OUT/console.log" | sed -n "/^VL-CASE-BEGIN $CASE /,/^VL-CASE-END $CASE /p"
if tr -d '\r' < "$OUT/console.log" | grep -q "^VL-RESULT $CASE PASS"; then exit 0; fi
line=$(tr -d '\r' < "$OUT/console.log" | grep "^VL-RESULT $CASE ")
echo "devices: $CASE: ${line:-no result: the case did not run or the VM stopped before it}"
exit 1

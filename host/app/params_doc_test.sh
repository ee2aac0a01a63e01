#!/bin/sh
# docs/params.md holds, below its marker line, exactly what `leapcast params` prints: the lists of
# backend parameters in the docs come from the backends' declarations.
# Usage: params_doc_test.sh LEAPCAST_BINARY DOCS_PARAMS_MD
set -eu
bin=$1
doc=$2
out=$(mktemp)
trap 'rm -f "$out"' EXIT
"$bin" params >"$out"
if ! sed '1,/^<!-- generated: leapcast params -->$/d' "$doc" | diff -u - "$out"; then
  echo "docs/params.md is out of date: replace what follows its marker with \`leapcast params\`"
  exit 1
fi

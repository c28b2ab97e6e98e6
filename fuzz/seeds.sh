#!/bin/sh
# Copies the shipped spec files into the fuzz corpus (run from the repository root or fuzz/).
set -eu
here=$(cd "$(dirname "$0")" && pwd)
mkdir -p "$here/corpus/spec_pipeline"
cp "$here"/../examples/*.toml "$here/corpus/spec_pipeline/"

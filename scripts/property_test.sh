#!/usr/bin/env bash
# The long run of the property test (tests/test_property.cpp): COUNT random valid BVH and
# ASF/AMC (every third seed) motions
# from SEED on, each compressed by the real job, decoded from the archive and measured joint
# by joint against the tolerance. docs/RELIABILITY.md records the runs.
#   bash scripts/property_test.sh [COUNT] [SEED]     (default 10000 from 1; needs build/)
set -euo pipefail
cd "$(dirname "$0")/.."
count=${1:-10000} seed=${2:-1}
[ -x build/tests/mocapz_tests ] || { echo "property_test: build first (bash scripts/test.sh)" >&2; exit 2; }
MOCAPZ_PROPERTY_COUNT=$count MOCAPZ_PROPERTY_SEED=$seed \
  build/tests/mocapz_tests --gtest_filter='Property.*' --gtest_brief=1

#!/usr/bin/env bash
# The whole test suite: installs missing Debian packages, builds, runs ctest (unit and
# multi-process tests). Extra arguments go to ctest, e.g. `-L unit` or `-R Dds`.
source "$(dirname "$0")/common.sh"
berth_install_deps
berth_build
cd "$BERTH_BUILD"
berth_log "running ctest"
ctest --output-on-failure -j "${BERTH_TEST_JOBS:-$BERTH_JOBS}" --timeout 600 "$@"

#!/bin/sh
# Install every Debian package IVES needs. Idempotent: packages already
# present are left alone, and apt-get is only asked for what is missing.
# bash runs deploy/ives-lab; util-linux gives it flock and setpriv; procps
# gives the lab tests pgrep; iproute2 the kernel-delay experiment (deploy/ives-netem);
# jq reads the results JSON in the tests; openssh-server gives the test of
# the lab across hosts an sshd, to reach a host over ssh; NLopt is the direct design's optimiser;
# openssl makes the lab's DDS Security credentials (deploy/ives-pki), whose
# plugins come with Cyclone DDS's library (libddsc0debian); eProsima Fast DDS
# (libfastrtps-dev, and fastddsgen, which brings a Java runtime) builds the
# cross-vendor test's controller (tests/interop/).
set -eu

PACKAGES="build-essential cmake pkg-config \
  cyclonedds-dev cyclonedds-tools \
  libsundials-dev \
  libsdp-dev liblapacke-dev liblapack-dev libblas-dev libnlopt-dev \
  libfftw3-dev \
  libcjson-dev \
  gnuplot-nox \
  bash util-linux procps iproute2 jq openssl openssh-client openssh-server \
  libfastrtps-dev fastddsgen"

missing=""
for p in $PACKAGES; do
    if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
        missing="$missing $p"
    fi
done

if [ -z "$missing" ]; then
    echo "setup: all packages present"
    exit 0
fi

SUDO=""
if [ "$(id -u)" != 0 ]; then SUDO=sudo; fi
echo "setup: installing:$missing"
$SUDO apt-get update -q
# shellcheck disable=SC2086
DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -q --no-install-recommends $missing

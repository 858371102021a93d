# semmap: `make demo` and `make test` work on a fresh machine that has only Python.
# Each target installs what it needs first and is idempotent.

PYTHON ?= python3
VENV   := .venv
PY     := $(VENV)/bin/python
STAMP  := $(VENV)/.semmap-installed
SUDO   := $(shell [ "$$(id -u)" = 0 ] || echo sudo)

.PHONY: install swipl browser ros test demo bench clean

install: swipl $(STAMP)

# SWI-Prolog from Debian's packages, when swipl is missing.
swipl:
	@command -v swipl >/dev/null 2>&1 || { \
	  echo "installing SWI-Prolog (swi-prolog-nox) with apt-get"; \
	  $(SUDO) apt-get update -qq && \
	  DEBIAN_FRONTEND=noninteractive $(SUDO) apt-get install -y -qq swi-prolog-nox >/dev/null; }
	@swipl --version

# Headless Chromium + ChromeDriver for the web view's browser tests.
browser:
	@command -v chromium >/dev/null 2>&1 && command -v chromedriver >/dev/null 2>&1 || { \
	  echo "installing chromium and chromium-driver with apt-get"; \
	  $(SUDO) apt-get update -qq && \
	  DEBIAN_FRONTEND=noninteractive $(SUDO) apt-get install -y -qq chromium chromium-driver >/dev/null; }

# ROS 1 (Noetic-era) from Debian's packages, for the live node `semmap ros` and its tests.
ROS_PACKAGES := ros-core python3-rospy python3-nav-msgs python3-visualization-msgs \
                python3-geometry-msgs python3-std-msgs python3-sensor-msgs
ros:
	@command -v roscore >/dev/null 2>&1 && /usr/bin/python3 -c 'import rospy, nav_msgs.msg, visualization_msgs.msg, geometry_msgs.msg, std_msgs.msg, sensor_msgs.msg' 2>/dev/null || { \
	  echo "installing ROS 1 ($(ROS_PACKAGES)) with apt-get"; \
	  $(SUDO) apt-get update -qq && \
	  DEBIAN_FRONTEND=noninteractive $(SUDO) apt-get install -y -qq $(ROS_PACKAGES) >/dev/null; }

$(STAMP): pyproject.toml setup.py kb/_fastkb.c
	@$(PYTHON) -c 'import sys; assert sys.version_info >= (3, 11), "semmap needs Python >= 3.11"'
	$(PYTHON) -m venv $(VENV)
	$(PY) -m pip install -q -e '.[test]'
	@touch $(STAMP)

test: install browser ros
	$(PY) -m pytest

demo: install
	$(VENV)/bin/semmap demo

bench: install
	@set -e; for f in bench/*.py; do echo "== $$f"; $(PY) $$f; done

clean:
	rm -rf $(VENV) demo-out .pytest_cache .hypothesis

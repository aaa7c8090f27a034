# mrtm: `make test` (and later `make demo`) from a fresh Debian 12 machine, nothing else.
SHELL := /bin/bash
.DEFAULT_GOAL := help

VENV    := .venv
PY      := $(VENV)/bin/python
WS      := build/catkin_ws
LCMOUT  := build/lcm
STAMP   := build/stamps
LCMJAR   = $(shell $(PY) -c 'import lcm, os; print(os.path.realpath(os.path.join(os.path.dirname(lcm.__file__), "..", "share", "java", "lcm.jar")))')

# Debian's ROS 1 (Noetic-era, built for /usr/bin/python3) and the tools the tests use;
# actionlib (move_base_msgs), tf2, the standard messages, rosbag, and rviz under Xvfb.
APT_PACKAGES := python3-rospy python3-roslaunch python3-rosmaster python3-rostest \
	python3-rosservice python3-rosnode python3-rostopic python3-rosgraph catkin rosbash \
	ros-message-generation python3-genpy python3-genmsg python3-std-msgs libstd-msgs-dev \
	python3-catkin-pkg python3-venv default-jdk-headless iproute2 iptables espeak-ng \
	chromium chromium-driver openssl tmux \
	python3-actionlib python3-actionlib-msgs python3-move-base-msgs \
	python3-tf2-ros python3-geometry-msgs python3-nav-msgs python3-visualization-msgs \
	python3-diagnostic-msgs python3-rosbag rviz xvfb imagemagick

LCM_FILES := $(wildcard lcmtypes/*.lcm)
ROS_FILES := package.xml CMakeLists.txt setup.py $(wildcard srv/*.srv msg/*.msg nodes/*) \
	tests/rostest/cobot_interfaces

.PHONY: help setup test demo bench eval mutate docs check-generated catalogues clean
help:
	@echo "make test    set up everything needed (first run: a few minutes), then run every test"
	@echo "make demo    a day of reception and tours (about 2 minutes) -> results/demo/"
	@echo "             (DEMO_ARGS=--stay keeps the robots and the page up until Ctrl-C)"
	@echo "make setup   only the set-up: Debian packages, .venv, catkin workspace, LCM types"
	@echo "make bench   run the benchmarks, write results/bench.json"
	@echo "make eval    the paper's evaluation, write results/eval/ (results.json, figures)"
	@echo "make mutate  mutation testing of the pure rooms, write results/mutation.json (long)"
	@echo "make docs    write the tables in docs/ from the committed results/"
	@echo "make catalogues  the desk's and the guide's new or changed sentences into .po files"
	@echo "make clean   remove build/ and .venv/"

setup: $(STAMP)/apt $(STAMP)/venv check-generated $(STAMP)/catkin $(STAMP)/lcm build/team.key \
	build/operator.key $(STAMP)/catalogues $(STAMP)/pycache

$(STAMP)/apt: Makefile
	@mkdir -p $(STAMP)
	@missing=$$(dpkg-query -W -f='$${Package} $${Status}\n' $(APT_PACKAGES) 2>/dev/null \
		| awk '$$NF == "installed" {print $$1}' | sort | comm -13 - <(tr ' ' '\n' <<< "$(APT_PACKAGES)" | grep . | sort)); \
	if [ -n "$$missing" ]; then \
		echo "installing Debian packages: $$missing"; \
		export DEBIAN_FRONTEND=noninteractive; \
		apt-get update -qq && apt-get install -y -qq --no-install-recommends $$missing >/dev/null; \
	fi
	@touch $@

$(STAMP)/venv: $(STAMP)/apt requirements.txt setup.py
	@[ -x $(PY) ] || /usr/bin/python3 -m venv --system-site-packages $(VENV)
	$(PY) -m pip install -q --disable-pip-version-check -r requirements.txt
	$(PY) -m pip install -q --disable-pip-version-check --no-deps --no-build-isolation \
		--config-settings editable_mode=compat -e .
	@# the catkin devel space (mrtm.srv, mrtm.msg) and the generated LCM types, for the venv
	@printf '%s\n' "$(CURDIR)/$(WS)/devel/lib/python3/dist-packages" "$(CURDIR)/$(LCMOUT)/python" \
		> $$($(PY) -c 'import sysconfig; print(sysconfig.get_paths()["purelib"])')/mrtm-generated.pth
	@touch $@

check-generated: $(STAMP)/venv
	@$(VENV)/bin/mrtm-codegen --check

# The workspace's src/mrtm links to each part of the package, not to the repository
# itself, so nothing loops back into build/ (rosrun's find would warn of it).
PKG_LINKS := package.xml CMakeLists.txt setup.py msg srv nodes src config launch_scripts \
	lcmtypes ontologies tests

$(STAMP)/catkin: $(STAMP)/venv $(ROS_FILES)
	@[ ! -L $(WS)/src/mrtm ] || rm $(WS)/src/mrtm
	@mkdir -p $(WS)/src/mrtm
	@for f in $(PKG_LINKS); do ln -sfn $(CURDIR)/$$f $(WS)/src/mrtm/$$f; done
	cd $(WS) && catkin_make --force-cmake -DPYTHON_EXECUTABLE=$(CURDIR)/$(PY) \
		-DCATKIN_ENABLE_TESTING=OFF > $(CURDIR)/build/catkin_make.log 2>&1 \
		|| { tail -30 $(CURDIR)/build/catkin_make.log; exit 1; }
	@touch $@

$(STAMP)/lcm: $(STAMP)/venv $(LCM_FILES)
	@rm -rf $(LCMOUT) && mkdir -p $(LCMOUT)/python $(LCMOUT)/java/src $(LCMOUT)/java/classes
	$(VENV)/bin/lcm-gen -p --ppath $(LCMOUT)/python $(LCM_FILES)
	$(VENV)/bin/lcm-gen -j --jpath $(LCMOUT)/java/src $(LCM_FILES)
	javac -nowarn -cp $(LCMJAR) -d $(LCMOUT)/java/classes $$(find $(LCMOUT)/java/src -name '*.java')
	jar cf $(LCMOUT)/mrtm_lcmtypes.jar -C $(LCMOUT)/java/classes .
	@touch $@

# The CoBot MRTM runs with -OO (nodes/cobot_mrtm) and Debian ships no -OO bytecode: compile
# what it imports once into the cache it reads, so that no start pays for compiling.
MRTM_PYCACHE ?= $(or $(XDG_CACHE_HOME),$(HOME)/.cache)/mrtm/pycache
$(STAMP)/pycache: $(STAMP)/catkin $(STAMP)/lcm
	source $(WS)/devel/setup.bash && env -u PYTHONDONTWRITEBYTECODE \
		PYTHONPYCACHEPREFIX=$(MRTM_PYCACHE) $(PY) -OO -c 'import sys; \
		sys.modules["numpy"] = None; import rospy, rospy.impl.tcpros_service, \
		mrtm.ros.cobot_mrtm, mrtm.msg, mrtm.srv'
	@touch $@

# The team-bus key the shipped configs name, and the guide interface's operator secret;
# made once, never committed.
build/team.key build/operator.key: | $(STAMP)/venv
	$(VENV)/bin/mrtm-keygen $@

# The whole suite, in a private network namespace with multicast on loopback; TEST_JOBS
# pytest-xdist workers (each in a namespace of its own), handed one test at a time. Four on
# two cores: the system tests mostly wait on the processes they start (docs/testing.md).
TEST_JOBS ?= 4
test: setup
	launch_scripts/isolated $(PY) -m pytest -n $(TEST_JOBS) --dist load --maxschedchunk 1 --durations=15 \
		$(or $(TESTS),tests) $(PYTEST_ARGS)

# A day of reception and tours, every part a real process -> results/demo/.
demo: setup
	launch_scripts/isolated $(PY) -m mrtm.demo.run --out results/demo $(DEMO_ARGS)

# Benchmarks (bridge latency/throughput/memory/bandwidth, reasoning, exchange bytes).
bench: setup
	launch_scripts/isolated $(PY) -m mrtm.benchmarks.run --out results/bench.json $(BENCH_ARGS)

# The paper's evaluation (Fig. 9, Fig. 10, Table 1) and beyond -> results/eval/: 10 seeds of
# 10 sets (the seeds' spread and relations), each difference from the paper measured.
# Each strategy against the best possible (mrtm.evaluation.bound), and in tour windows.
# Table 1 is measured once: taken from results/bench.json when make bench has written it.
TABLE1_FROM = $(if $(shell grep -qs '"table1"' results/bench.json && echo y),--table1-from results/bench.json)
eval: setup
	$(VENV)/bin/mrtm-eval --out results/eval --seeds 10 --beyond --differences --bids \
		--window 30 --window 60 --window 120 $(TABLE1_FROM) \
		$(EVAL_ARGS)

# Mutation testing (mutmut) of core, collab, planner and the kb rule engine, niced, module by
# module -> results/mutation.json; MUTATE_ARGS="--modules core/calls.py" for some of them.
# The desk's and the tour guide's sentences: gettext catalogues, .po sources compiled to .mo
# (Babel's pybabel).
LOCALE       := src/mrtm/desk/locale
GUIDE_LOCALE := src/mrtm/tour/locale
CATALOGUES   := $(wildcard $(LOCALE)/*/LC_MESSAGES/mrtm_desk.po \
	$(GUIDE_LOCALE)/*/LC_MESSAGES/mrtm_guide.po)
$(STAMP)/catalogues: $(STAMP)/venv $(CATALOGUES)
	$(VENV)/bin/pybabel compile -d $(LOCALE) -D mrtm_desk
	$(VENV)/bin/pybabel compile -d $(GUIDE_LOCALE) -D mrtm_guide
	@touch $@

# After changing the sentences: each template from the code, then each language's file
# updated from it (new sentences untranslated, for a translator; make test says which).
catalogues: $(STAMP)/venv
	$(VENV)/bin/pybabel extract --no-default-keywords -k N_ -k t -k ngettext:1,2 \
		--no-location --omit-header -o $(LOCALE)/mrtm_desk.pot src/mrtm/desk/conversation.py
	$(VENV)/bin/pybabel update -i $(LOCALE)/mrtm_desk.pot -d $(LOCALE) -D mrtm_desk \
		--no-fuzzy-matching --ignore-obsolete -w 96
	$(VENV)/bin/pybabel extract --no-default-keywords -k N_ --no-location --omit-header \
		-o $(GUIDE_LOCALE)/mrtm_guide.pot src/mrtm/tour/sentences.py
	$(VENV)/bin/pybabel update -i $(GUIDE_LOCALE)/mrtm_guide.pot -d $(GUIDE_LOCALE) \
		-D mrtm_guide --no-fuzzy-matching --ignore-obsolete -w 96

$(STAMP)/mutmut: $(STAMP)/venv tests/mutation/requirements.txt
	$(PY) -m pip install -q --disable-pip-version-check -r tests/mutation/requirements.txt
	@touch $@

mutate: setup $(STAMP)/mutmut
	launch_scripts/isolated nice -n 19 $(PY) tests/mutation/mutate.py $(MUTATE_ARGS)

# The tables in docs/ from results/ (bench.json, eval/, demo/summary.json, mutation.json);
# make test fails when one no longer matches them (tests/foundation/test_docs.py).
docs: $(STAMP)/venv
	$(PY) -m mrtm.tools.docs --write

clean:
	rm -rf build $(VENV)

# Two commands do all the set-up on a fresh machine with Python 3.11:
#   make run    set up if needed, then fly the main job (the slalom)
#   make test   set up if needed, then run the test suite
PYTHON ?= python3
VENV   := .venv
BIN    := $(VENV)/bin
STAMP  := $(VENV)/.setup-stamp
PKGS   := heli_common heli_traj heli_ros heli_plant heli_nav heli_slow_ctrl heli_fast_ctrl heli_view heli_analysis heli_bringup

.PHONY: setup run test test-unit bench clean

$(STAMP): requirements.txt $(foreach p,$(PKGS),src/$(p)/setup.py src/$(p)/setup.cfg)
	@$(PYTHON) -c 'import sys; assert sys.version_info >= (3, 11), "Python 3.11+ needed, got " + sys.version' 
	$(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install --quiet --disable-pip-version-check -r requirements.txt
	$(BIN)/python -m pip install --quiet --disable-pip-version-check --no-deps $(foreach p,$(PKGS),-e src/$(p))
	touch $(STAMP)

setup: $(STAMP)

run: $(STAMP)
	rm -rf runs/slalom/bag
	$(BIN)/heli fly slalom --vehicle config/vehicles/bo105_rotor.yaml --sensing estimated --out runs/slalom

# The real ros2 command line, where the shared tools have it, for the tests that check the
# nodes with it (they skip without it; the project does not depend on it).
ROS2CLI := ../shared/tools/ros2cli/install

test: $(STAMP)
	@if [ -f $(ROS2CLI) ] && [ ! -x $(BIN)/ros2 ]; then bash $(ROS2CLI) $(BIN)/python >/dev/null; fi
	$(BIN)/ruff check src tests
	$(BIN)/python -m pytest -q -n 2 --dist worksteal -m 'not alone' tests
	$(BIN)/python -m pytest -q -m alone tests

test-unit: $(STAMP)
	$(BIN)/python -m pytest -q -m unit tests

bench: $(STAMP)
	$(BIN)/heli bench

clean:
	rm -rf $(VENV) runs build install log

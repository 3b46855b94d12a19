# Set-up: Debian packages (installed when root, else the apt-get line is
# printed and the build fails) and the pinned Python .venv.

DEB_PACKAGES += gcc make python3 python3-venv libexpat1-dev libcmocka-dev

.PHONY: setup deps venv
setup: deps venv ## install missing Debian packages (as root) and the .venv

deps:
	@sh tools/ensure-debs.sh $(sort $(DEB_PACKAGES))

venv: $(VENV)/.installed

$(VENV)/.installed: requirements.txt requirements-dev.txt generator/pyproject.toml host_sim/sweep/pyproject.toml | deps
	@test -x $(PY) || python3 -m venv $(VENV)
	$(PY) -m pip install -q --disable-pip-version-check -r requirements-dev.txt
	$(PY) -m pip install -q --disable-pip-version-check --no-deps --no-build-isolation -e generator
	$(PY) -m pip install -q --disable-pip-version-check --no-deps --no-build-isolation -e host_sim/sweep
	@touch $@

import shutil
from pathlib import Path

import pytest
from hypothesis import HealthCheck, settings

# Property tests: the README's test command (and so CI) selects "ci", derandomized, so every run tries the same
# examples and a failure is reproducible; "explore" tries many random ones (benchmarks/robustness_figures.py
# explores wider still). Select with --hypothesis-profile=NAME.
settings.register_profile("ci", derandomize=True, database=None, deadline=None, print_blob=True,
                          suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large])
settings.register_profile("explore", max_examples=500, deadline=None,
                          suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large])

DATA = Path(__file__).parent / "data"


def liggghts_available():
    import os

    return shutil.which(os.environ.get("ODEC_LIGGGHTS", "liggghts")) is not None


@pytest.fixture
def data_dir():
    return DATA


def pytest_collection_modifyitems(config, items):
    # Tests that need LIGGGHTS are real runs; in CI the binary is installed by the test command itself,
    # so a missing binary there is a failure, not a skip.
    import os

    if liggghts_available() or os.environ.get("CI"):
        return
    skip = pytest.mark.skip(reason="LIGGGHTS binary not found (apt-get install -y liggghts)")
    for item in items:
        if "liggghts" in item.keywords:
            item.add_marker(skip)

import shutil
from pathlib import Path

import pytest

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

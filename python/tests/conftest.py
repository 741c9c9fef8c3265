import os
import pathlib

import pytest


@pytest.fixture(scope="session")
def vorocage_bin():
    """The command-line vorocage (built by `cargo build --release`), to
    compare the package's results with the CLI's."""
    default = pathlib.Path(__file__).resolve().parents[2] / "target" / "release" / "vorocage"
    path = pathlib.Path(os.environ.get("VOROCAGE_BIN", default))
    if not path.exists():
        pytest.fail(f"no vorocage binary at {path}: run `cargo build --release` or set VOROCAGE_BIN")
    return str(path)

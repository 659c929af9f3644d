# Fixtures of the mocapz Python module's tests: the bundled sample (tests/fixtures/sample)
# compressed once per session, from Python, and the CLI that the results are checked against.
import os
import subprocess

import pytest

import mocapz

HERE = os.path.dirname(os.path.abspath(__file__))
SAMPLE = os.path.join(HERE, "..", "fixtures", "sample")
FIXTURES = os.path.join(HERE, "..", "fixtures")


@pytest.fixture(scope="session")
def cli():
    exe = os.environ.get("MOCAPZ_EXE")
    if not exe:
        pytest.fail("MOCAPZ_EXE is not set (ctest sets it to the mocapz program)")

    def run(*args, check=True):
        r = subprocess.run([exe, *map(str, args)], capture_output=True, text=True)
        if check and r.returncode != 0:
            raise AssertionError(f"mocapz {' '.join(map(str, args))}: exit {r.returncode}\n{r.stderr}")
        return r

    return run


@pytest.fixture(scope="session")
def compressed(tmp_path_factory):
    """The sample compressed by mocapz.compress, with every progress call recorded."""
    out = tmp_path_factory.mktemp("archive") / "sample.mcz.h5"
    calls = []
    summary = mocapz.compress(SAMPLE, out, threads=2, progress=lambda *a: calls.append(a))
    return out, summary, calls


@pytest.fixture(scope="session")
def archive(compressed):
    with mocapz.open(compressed[0]) as a:
        yield a

"""What the CLI test files share (imported by name: pytest puts test/cli/ on sys.path)."""
import os
import subprocess
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[2]


def netcatch_bin():
    """The built program ctest names in NETCATCH_BIN (fails the test when it is not there)."""
    b = os.environ.get("NETCATCH_BIN")
    if not b or not Path(b).is_file():
        pytest.fail("NETCATCH_BIN must name the built netcatch program (e.g. build/apps/netcatch)")
    return b


def nc(*args, timeout=600, cwd=None):
    """Runs `netcatch ARGS...` (each argument str()-ed) without stdin; the CompletedProcess with text output."""
    return subprocess.run([netcatch_bin(), *map(str, args)], capture_output=True, text=True,
                          stdin=subprocess.DEVNULL, timeout=timeout, cwd=cwd)

"""The exporters' tests need torch: `require_torch()` exits 77 (their CTest
SKIP_RETURN_CODE) exactly when this python has no torch at all. A torch that
is there but fails to import is a failure, like any failing test, so this
only looks the module up and leaves the import to the test."""
import importlib.util
import sys
import unittest


def require_torch(as_script: bool) -> None:
    if importlib.util.find_spec("torch") is not None:
        return
    reason = f"SKIPPED: {sys.executable} has no torch (install python3-torch)"
    if as_script:
        print(reason)
        sys.exit(77)
    raise unittest.SkipTest(reason)

"""Every skip is recorded, and missing shared data fails where it is required.

Each skipped test, module skipped as a whole, or part of a test left out (the
`missing_tool_for_part` fixture) appends one line to the file that
PENUMBRA_TEST_SKIP_LOG names, in the form the Rust tests write (penumbra::test_support):
`penumbra-test-skip: <test>: <reason>: <detail>`. scripts/test.sh prints a summary of that file.

The reason is read from the skip's message: the fixtures below start it with their reason,
pytest.importorskip's "could not import ..." is a missing Python package, and anything else is
recorded as unclassified (still counted, never silent).
"""

from __future__ import annotations

import os
import sys
from collections.abc import Callable
from pathlib import Path

import pytest

from helpers import SHARED

SKIP_LOG_ENV = "PENUMBRA_TEST_SKIP_LOG"
REQUIRE_SHARED_ENV = "PENUMBRA_REQUIRE_SHARED"
LINE_PREFIX = "penumbra-test-skip"

MISSING_SHARED_DATA = "missing shared data"
MISSING_TOOL = "missing optional tool"
MISSING_PYTHON_PACKAGE = "missing Python package"
UNCLASSIFIED = "unclassified skip"


@pytest.fixture
def shared_data() -> Callable[[str], Path]:
    """`locate(rel)`: the path `../shared/<rel>` beside the repository. Where it is absent the
    test is skipped, or fails under PENUMBRA_REQUIRE_SHARED=1 (CI, which always has it)."""

    def locate(rel: str) -> Path:
        path = SHARED / rel
        if path.exists():
            return path
        if os.environ.get(REQUIRE_SHARED_ENV) == "1":
            pytest.fail(
                f"{path} not found: the shared data is required here ({REQUIRE_SHARED_ENV}=1); "
                "put the shared/ folder beside the repository"
            )
        pytest.skip(f"{MISSING_SHARED_DATA}: {path} not found")

    return locate


@pytest.fixture
def missing_tool() -> Callable[[str], None]:
    """`skip(detail)`: skips the test for want of a program outside the package, `detail`
    saying which."""

    def skip(detail: str) -> None:
        pytest.skip(f"{MISSING_TOOL}: {detail}")

    return skip


@pytest.fixture
def missing_tool_for_part(request: pytest.FixtureRequest) -> Callable[[str], None]:
    """`record(detail)`: records that a part of the test does not run for want of a program
    outside the package, while the rest of it runs on: the line a skip gives, on stderr and in
    the log, without skipping the test."""

    def record(detail: str) -> None:
        line = skip_line(request.node.nodeid, MISSING_TOOL, detail)
        print(line, file=sys.stderr)
        log = os.environ.get(SKIP_LOG_ENV)
        if log:
            append_line(log, line)

    return record


def skip_line(test: str, reason: str, detail: str) -> str:
    """The skip line, without its newline, as penumbra::test_support writes it: line breaks
    become spaces, so that each skip is one line of the log."""
    line = f"{LINE_PREFIX}: {test}: {reason}: {detail}"
    return line.replace("\r", " ").replace("\n", " ")


def append_line(log: str, line: str) -> None:
    """Appends `line` and a newline to `log` in one write, so that the lines of parallel
    processes never interleave."""
    fd = os.open(log, os.O_WRONLY | os.O_APPEND | os.O_CREAT, 0o644)
    try:
        os.write(fd, (line + "\n").encode())
    finally:
        os.close(fd)


def skip_reason(message: str) -> tuple[str, str]:
    """The reason and the detail of a skip, from its message."""
    if message.startswith("could not import"):
        return MISSING_PYTHON_PACKAGE, message
    for reason in (MISSING_SHARED_DATA, MISSING_TOOL):
        if message.startswith(f"{reason}: "):
            return reason, message[len(reason) + 2 :]
    return UNCLASSIFIED, message


def record_skip(log: str, report: pytest.CollectReport | pytest.TestReport) -> None:
    """Appends the skip line of `report` to `log`."""
    message = report.longrepr[2] if isinstance(report.longrepr, tuple) else str(report.longrepr)
    message = message.removeprefix("Skipped: ")
    reason, detail = skip_reason(message)
    append_line(log, skip_line(report.nodeid, reason, detail))


def _record_if_skipped(report: pytest.CollectReport | pytest.TestReport) -> None:
    log = os.environ.get(SKIP_LOG_ENV)
    # An expected failure is reported as skipped too; it ran, so it is no skip.
    if log and report.skipped and not hasattr(report, "wasxfail"):
        record_skip(log, report)


def pytest_runtest_logreport(report: pytest.TestReport) -> None:
    """A test skipped while being set up or run."""
    _record_if_skipped(report)


def pytest_collectreport(report: pytest.CollectReport) -> None:
    """A module skipped while being collected (a module-level pytest.importorskip)."""
    _record_if_skipped(report)

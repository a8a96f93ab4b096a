#!/usr/bin/env python3
"""Entry point of the path-tracing suite (bench/suite/): puts bench/ on the import path (the
suite imports mitsuba_cornell and mitsuba_scene from here) and runs it. See docs/benchmarks.md."""

import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))

from suite.__main__ import main  # noqa: E402

if __name__ == "__main__":
    main()

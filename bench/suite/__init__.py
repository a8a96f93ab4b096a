"""penumbra's path-tracing benchmark suite against Mitsuba 3: scenes (scenes.py) written once as
`.test` text, read back (testfile.py) and converted to Mitsuba (to_mitsuba.py, meshes.py),
rendered by both (render.py), references cached and compared (reference.py), timed in
alternating rounds (run.py) and tabulated (metrics.py, report.py). Entry: bench/run_suite.py."""

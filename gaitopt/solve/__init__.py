"""Solving gaits end to end: the pipeline, result files and the ``solve`` command."""

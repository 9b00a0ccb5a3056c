"""Shared test set-up: headless plotting, repository root on sys.path-free imports."""

import os

os.environ.setdefault("MPLBACKEND", "Agg")

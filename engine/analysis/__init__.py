"""Analysis of a compiled model around an operating point: its linear model (``linearize``,
Xcos's lincos) and its equilibria (``trim``, Xcos's steadycos). docs/linearize.md."""

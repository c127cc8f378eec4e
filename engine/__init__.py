"""blocksim's engine: diagrams, the block API, the compile step, the hybrid scheduler.

Modules: ``diagram`` (reading YAML), ``block`` (the block API), ``compile`` (Diagram -> Model),
``simulate`` (the run), ``solvers`` (the seam to scipy), ``history`` (delay lines),
``recording``, ``results``, ``plotting``, ``figures``, ``draw`` (observers of a run).
"""

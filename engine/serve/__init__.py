"""``blocksim serve``: a diagram (or a study's folder) live in the browser (docs/serve.md).

- :mod:`.scene`: the diagram as the page draws it (levels, blocks, ports, links, positions,
  each block's parameters and documentation);
- :mod:`.live`: one diagram kept open: loaded, compiled once, rerun with the page's values
  by rebinding; its messages and binary frames;
- :mod:`.study`: a study's output folder as the page shows it;
- :mod:`.app`: the server (Starlette on uvicorn, a websocket per page, the token, watching
  the files);
- ``static/``: the page (HTML, CSS, JavaScript) and uPlot (MIT), shipped with the package.
"""

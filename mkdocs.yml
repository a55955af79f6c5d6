# The documentation site: `pip install -e '.[docs]'`, then `mkdocs serve` or `mkdocs build`.
# tests/test_docs.py builds it with --strict (a broken link between pages fails the build).
site_name: fsmrac
site_description: Fourier-series MRAC of a delta wing in roll, the thesis testbed rebuilt and checked
docs_dir: docs
exclude_docs: |
  make_figures.sh
theme:
  name: mkdocs
markdown_extensions:
  - toc:
      permalink: true
  - tables
# Every entry must name an existing file (mkdocs --strict fails otherwise). Pages other
# helpers add (performance.md, ...) go under "Reference" or "Results" when they land.
nav:
  - Home: index.md
  - Commands: commands.md
  - Scenario files: scenarios.md
  - Results:
      - What the results show: results.md
      - The laws study: laws-study.md
  - Reference:
      - What is simulated, and how: engine.md
      - Adding a component: components.md
      - Plug-ins: plugins.md
      - Adaptive laws of the field: adaptive_laws.md
      - More laws, the literature's set-ups: laws-new.md
      - HDF5 layout: hdf5.md
      - Python API: api.md
      - Figures: figures.md
      - Performance (measured): benchmarks.md
      - "Performance: what bounds each figure": performance.md
      - Layout of the code: layout.md
      - "Architecture: the floors": architecture.md

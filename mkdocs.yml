site_name: jaxpic
site_description: A differentiable particle-in-cell simulator in JAX for fluid and MHD flow with short-range forces, after Cable, Tajima & Umegaki (1992).
docs_dir: docs
strict: true

theme:
  name: material
  features:
    - navigation.sections
    - navigation.top
    - content.code.copy

# docs/_hooks.py serves benchmarks/results/ and notebooks/ as results/ and notebooks/ (no copies)
hooks:
  - docs/_hooks.py
exclude_docs: |
  /_hooks.py

validation:
  omitted_files: info      # the benchmark tables under results/ are linked from the pages, not the nav
  absolute_links: warn
  unrecognized_links: warn
  anchors: warn

markdown_extensions:
  - admonition
  - attr_list
  - tables
  - toc:
      permalink: true
  - pymdownx.highlight
  - pymdownx.superfences

plugins:
  - search
  - mkdocs-jupyter:
      include: ["*.ipynb"]
      execute: false          # the notebooks are committed with the outputs of a full-size run
      include_source: true
  - mkdocstrings:
      default_handler: python
      handlers:
        python:
          options:
            docstring_style: google
            docstring_options:
              # "nx, ny: …" documents two keywords at once; the CLI's --help-set parses that form
              warn_unknown_params: false
              warn_missing_types: false
            show_source: false
            show_root_heading: true
            show_root_full_path: true
            heading_level: 2
            members_order: source
            filters: ["!^_"]
            show_signature_annotations: false

nav:
  - Home: index.md
  - Getting started: getting-started.md
  - The command line: cli.md
  - The file format: file-format.md
  - Guides:
      - The paper's Rayleigh–Taylor run: paper-rayleigh-taylor.md
      - Short-range forces: short-range.md
      - The incompressible scheme: incompressible.md
      - CSF surface tension: surface-tension.md
      - Energy-conserving forces: energy.md
      - Sweeps, gradients and fits: sweeps-and-fits.md
  - Notebooks:
      - Rayleigh–Taylor: notebooks/rayleigh_taylor.ipynb
      - Sweeps: notebooks/sweeps.ipynb
      - Surface tension: notebooks/surface_tension.ipynb
      - Fitting a force law: notebooks/fit_force_law.ipynb
      - openPMD-viewer: notebooks/openpmd.ipynb
  - Performance: performance.md
  - Limits: limits.md
  - Extending: extending.md
  - API:
      - jaxpic: api/jaxpic.md
      - scenes: api/scenes.md
      - schemes: api/schemes.md
      - forces: api/forces.md
      - theory: api/theory.md
      - simulate and restart: api/simulate.md
      - diagnostics: api/diagnostics.md
      - io and plot: api/io.md
      - sweep, shard and slabs: api/sweep.md
      - growth and fit: api/fit.md
      - surface_tension and liquid_tension: api/surface_tension.md
      - grid, interpolation, solvers: api/numerics.md

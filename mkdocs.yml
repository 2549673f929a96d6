# The documentation site: `make docs` builds it into site/ (static files), warnings are errors.
# Tutorials are scripts in tutorials/ that mkdocs-gallery runs at every build (and tests/test_tutorials.py
# in the test run); the parameter, output and CLI tables are generated from the code (docs/hooks.py).
site_name: rockdrill
site_description: Simulator and design workbench for the impact mechanism of hydraulic rock drills
repo_name: rockdrill
copyright: MIT licence
strict: true
docs_dir: docs
site_dir: site
exclude_docs: |
  hooks.py
not_in_nav: |
  /tutorials/*.md
  /tutorials/mg_execution_times.md

theme:
  name: material
  features:
    - navigation.sections
    - navigation.indexes
    - content.code.copy
    - search.highlight

hooks:
  - docs/hooks.py

plugins:
  - search
  - gallery:
      examples_dirs: tutorials
      gallery_dirs: docs/tutorials
      filename_pattern: "."
      # ROCKDRILL_DOCS_RUN_TUTORIALS=false builds the pages without running the tutorials (tests/test_docs.py)
      plot_gallery: !ENV [ROCKDRILL_DOCS_RUN_TUTORIALS, true]
      within_subsection_order: FileNameSortKey
      matplotlib_animations: false
      image_scrapers: [matplotlib]
  - mkdocstrings:
      handlers:
        python:
          paths: [python]
          options:
            docstring_style: google
            show_source: false
            show_root_heading: true
            show_signature_annotations: true
            separate_signature: true
            members_order: source
            filters: ["!^_"]
            heading_level: 2

markdown_extensions:
  - admonition
  - attr_list
  - tables
  - toc:
      permalink: true
  - pymdownx.highlight
  - pymdownx.superfences
  - pymdownx.snippets:
      base_path: ["."]
      check_paths: true

nav:
  - Home: index.md
  - Getting started: getting-started.md
  - Tutorials: tutorials/index.md
  - The model:
      - model/index.md
      - Oil, orifices and clearances: model/fluid.md
      - The piston: model/piston.md
      - The reversing valve and its control chamber: model/valve.md
      - Lines, accumulators, pump and relief: model/circuit.md
      - The loss readings: model/loss-readings.md
      - The blow as stress waves: model/blow.md
      - Solver, steady state and energy audit: model/numerics.md
      - Sources: model/sources.md
  - The paper's studies: paper.md
  - Parameter sets: parameters.md
  - Studies: studies.md
  - Calibration: calibration.md
  - Design calculator: design.md
  - Test-rig recordings: rig.md
  - FMU export: fmu.md
  - The explorer in the browser: explorer.md
  - Outputs: outputs.md
  - Accuracy: accuracy.md
  - Speed: speed.md
  - Limits and bad input: limits.md
  - Robustness: robustness.md
  - Reference:
      - Command line: reference/cli.md
      - Python API: reference/api.md
  - Development: development.md
  - Changelog: changelog.md

validation:
  omitted_files: warn
  absolute_links: warn
  unrecognized_links: warn
  anchors: warn

# The documentation site: `mkdocs build --strict` (tests/test_docs.py), `mkdocs serve` to read it locally.
# docs/gen_pages.py generates the API reference, the front page (README.md), the notebooks (executed here)
# and one page per book chapter from the committed report run (results/report/).
site_name: parallel_dyn
site_description: Dynamics and control of parallel (closed-chain) robots on Pinocchio 4
docs_dir: docs
site_dir: build/site
use_directory_urls: false  # pages as files: the report's figure links stay relative to their page
exclude_docs: |
  gen_pages.py
  chapters.yaml
theme:
  name: material
  features: [navigation.sections, navigation.indexes, content.code.copy]
markdown_extensions:
  - tables
  - attr_list
  - md_in_html
  - admonition
  - toc:
      permalink: true
plugins:
  - search
  - gen-files:
      scripts: [docs/gen_pages.py]
  - literate-nav:
      nav_file: SUMMARY.md
  - mkdocs-jupyter:
      execute: true
      allow_errors: false
      cache: false  # executed at every build (CI starts from a clean clone anyway)
      include: ["notebooks/*.ipynb"]
  - mkdocstrings:
      default_handler: python
      handlers:
        python:
          paths: ["."]
          options:
            docstring_style: google
            show_source: false
            show_root_heading: false
            show_signature_annotations: true
            separate_signature: true
            members_order: source
            filters: ["!^_"]
            show_submodules: false
nav:
  - Home: index.md
  - Guide:
      - guide/using.md
      - guide/report-viewer.md
      - guide/serial-arms.md
      - guide/identification.md
      - guide/design.md
      - guide/import-export.md
      - guide/performance.md
      - guide/testing.md
      - guide/layout.md
  - The book, reproduced:
      - guide/veloce.md
      - guide/gough-stewart.md
      - guide/screws-2r2t.md
      - guide/centaurob.md
      - guide/wide-open.md
  - Chapters from the report:
      - chapters/ch1-veloce.md
      - chapters/ch2-gough-stewart.md
      - chapters/ch3-2r2t.md
      - chapters/ch4-centaurob.md
      - chapters/ch5-wide-open.md
      - chapters/macro-mini.md
  - Notebooks:
      - notebooks/01_tour.ipynb
      - notebooks/02_gough_stewart_inverse_dynamics.ipynb
      - notebooks/03_veloce_l1.ipynb
      - notebooks/04_your_own_robot.ipynb
      - notebooks/05_gough_stewart_redundant_sensors.ipynb
      - notebooks/06_wide_open_smc.ipynb
      - notebooks/07_isotropic_2r2t.ipynb
      - notebooks/08_centaurob.ipynb
      - notebooks/09_macro_mini.ipynb
      - notebooks/10_identification.ipynb
      - notebooks/11_design.ipynb
  - Formats:
      - description-format.md
      - importing.md
      - architecture.md
  - API reference: reference/
  - changelog.md

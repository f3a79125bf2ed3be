# The documentation site: `make docs` builds it into site/ (strict: a broken link, a
# missing page or an unresolved API reference fails the build; tests/test_docs.py runs
# the same build, so CI checks it).
site_name: beltsync
site_description: A block-diagram control-systems toolbox in Python, built on python-control
repo_url: ""
docs_dir: docs
site_dir: site
strict: true
use_directory_urls: false
theme:
  name: readthedocs
  navigation_depth: 3
nav:
  - Home: index.md
  - Writing diagrams: diagrams.md
  - Blocks (writing them, the reference): blocks.md
  - The interactive view: view.md
  - Python API: api.md
  - The paper:
      - The paper in our words: paper.md
      - Reproduction: reproduction.md
      - Guidance laws: guidance.md
  - Reports: reports.md
  - Sweeps and scaling: scaling.md
  - Measured: measured.md
  - Tuning: tuning.md
  - Developing: develop.md
  - API reference:
      - Overview: reference/index.md
      - Loading and models: reference/model.md
      - Results: reference/result.md
      - Building diagrams: reference/builder.md
      - Analyses: reference/analyses.md
      - Studies and reports: reference/studies.md
      - The view: reference/view.md
      - Errors: reference/errors.md
validation:
  omitted_files: warn
  absolute_links: warn
  unrecognized_links: warn
  anchors: warn
markdown_extensions:
  - toc:
      permalink: true
  - tables
  - admonition
  - fenced_code
plugins:
  - search
  - mkdocstrings:
      default_handler: python
      handlers:
        python:
          paths: [src]
          options:
            docstring_style: numpy
            show_source: false
            show_root_heading: true
            show_root_full_path: false
            members_order: source
            filters: ["!^_"]
            merge_init_into_class: true
            show_signature_annotations: true
            separate_signature: false

# The documentation site: `make docs` builds it into site/ (strict: every warning is an error).
site_name: cgactl
site_description: Robot kinematics and pose control in Conformal Geometric Algebra G(4,1)
docs_dir: docs
site_dir: site
strict: true
use_directory_urls: false  # the site opens from file:// too

validation:
  omitted_files: warn
  absolute_links: warn
  unrecognized_links: warn
  anchors: warn
  nav:
    omitted_files: warn
    not_found: warn
    absolute_links: warn
  links:
    not_found: warn
    anchors: warn
    absolute_links: warn
    unrecognized_links: warn

exclude_docs: |
  *.py
not_in_nav: |
  results/

theme:
  name: material
  font: false  # offline: no web fonts from a CDN
  features:
    - navigation.sections
    - navigation.indexes
    - content.code.copy
  palette:
    scheme: default

markdown_extensions:
  - admonition
  - attr_list
  - tables
  - toc:
      permalink: true
  - pymdownx.superfences
  - pymdownx.highlight:
      use_pygments: true

plugins:
  - search
  - autorefs:
      link_titles: external
  - mkdocstrings:
      default_handler: python
      handlers:
        python:
          paths: [.]
          options:
            docstring_style: google
            show_root_heading: true
            show_root_full_path: true
            show_source: false
            show_signature_annotations: true
            separate_signature: true
            signature_crossrefs: true
            show_symbol_type_heading: true
            show_symbol_type_toc: true
            heading_level: 2
            members_order: alphabetical
            summary: true
            merge_init_into_class: true
            filters: ["!^_"]
            show_if_no_docstring: true
            extensions:
              - docs/griffe_cgactl.py:CgactlApi

nav:
  - Home: index.md
  - Getting started: getting_started.md
  - Tutorials:
      - Using the algebra: tutorials/algebra.md
      - A chain from your URDF: tutorials/urdf_chain.md
      - A controller and a simulation: tutorials/control.md
      - Tasks on geometric primitives: tutorials/tasks.md
      - Inverse kinematics: tutorials/ik.md
      - A study on your own robot: tutorials/study.md
      - Reading the report: tutorials/report.md
  - API reference:
      - api/index.md
      - cgactl: api/cgactl.md
      - cgactl.entities: api/entities.md
      - cgactl.control: api/control.md
      - cgactl.control.tasks: api/tasks.md
      - cgactl.ik: api/ik.md
  - Conventions: conventions.md
  - Errata: errata.md
  - Architecture: architecture.md
  - About this site: about.md

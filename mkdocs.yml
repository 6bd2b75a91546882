# The documentation site: `make docs` builds it into site/ with warnings as errors (`mkdocs build --strict`).
site_name: mjws
site_description: DH tables to validated MuJoCo models, Monte Carlo workspaces, dexterity maps and their pictures
docs_dir: docs
site_dir: site
strict: true
# The hooks' own files are not pages of the site.
exclude_docs: |
  hooks/

theme:
  name: material
  features:
    - navigation.sections
    - navigation.top
    - content.code.copy
    - search.highlight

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

plugins:
  - search
  - autorefs
  - mkdocstrings:
      default_handler: python
      handlers:
        python:
          paths: [src]
          options:
            docstring_style: google
            filters: public
            show_source: false
            show_root_heading: true
            show_root_full_path: true
            members_order: source
            merge_init_into_class: true
            separate_signature: true
            show_signature_annotations: true
            signature_crossrefs: true
            show_symbol_type_heading: true
            show_symbol_type_toc: true
            heading_level: 2
            extensions:
              - docs/hooks/griffe_roles.py  # Sphinx roles in the docstrings (:func:`x`) -> cross-references

# Links and anchors are checked too: a link to a missing page, file or heading is a warning, so an error here.
validation:
  omitted_files: warn
  absolute_links: warn
  unrecognized_links: warn
  anchors: warn

nav:
  - Home: index.md
  - Getting started: getting-started.md
  - Command line: cli.md
  - User guide:
      - Spec files: spec.md
      - Models (MJCF, URDF, any arm in): models.md
      - Cross-check: crosscheck.md
      - Workspace: workspace.md
      - Dexterity and reach: dexterity.md
      - Envelope and data sheet: envelope.md
      - Base placement (mjws place): placement.md
      - The study: study.md
  - Performance: performance.md
  - On a cluster (Dask): cluster.md
  - The paper's errata: errata.md
  - Development: development.md
  - API reference:
      - mjws: api/index.md
      - mjws.core: api/core.md
      - mjws.jit: api/jit.md
      - mjws.kinematics: api/kinematics.md
      - mjws.spec: api/spec.md
      - mjws.formats: api/formats.md
      - mjws.workspace: api/workspace.md
      - mjws.dexterity: api/dexterity.md
      - mjws.placement: api/placement.md
      - mjws.pictures: api/pictures.md
      - mjws.study: api/study.md
      - mjws.cli: api/cli.md
      - mjws.errors: api/errors.md
  - Changelog: changelog.md

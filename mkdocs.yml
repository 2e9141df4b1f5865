# The documentation site: `make docs` (mkdocs build --strict into site/). The pages are the
# README (home), docs/*.md, the CHANGELOG, the env manual and an API reference generated from
# the docstrings by mkdocstrings (mkdocs_hooks.py adds the generated pages).
site_name: gym-libration
site_description: Librations of gravity-oriented satellites in elliptic orbits through atmosphere, as a Gymnasium environment
docs_dir: docs
site_dir: site
strict: true
theme:
  name: material
  features: [navigation.sections]
validation:
  links:
    not_found: warn
    anchors: warn
    absolute_links: warn
    unrecognized_links: warn
hooks:
  - mkdocs_hooks.py
markdown_extensions:
  - tables
  - toc:
      permalink: true
  - admonition
  - pymdownx.superfences
plugins:
  - search
  - mkdocstrings:
      default_handler: python
      handlers:
        python:
          paths: [.]
          options:
            docstring_style: sphinx
            show_source: false
            show_root_heading: true
            show_submodules: false
            members_order: source
            filters: ["!^_"]
            heading_level: 2

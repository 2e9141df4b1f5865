# The documentation site: `make docs` (mkdocs build --strict into site/). The pages are the
# README (home), docs/*.md, the CHANGELOG, the env manual, the CLI's --help and an API reference
# generated from the docstrings by mkdocstrings (mkdocs_hooks.py adds the generated pages, the API
# pages to the nav, and renders the docstrings' Sphinx roles as links). The nav is by task.
site_name: gym-libration
site_description: Librations of gravity-oriented satellites in elliptic orbits through atmosphere, as a Gymnasium environment
docs_dir: docs
site_dir: site
strict: true
theme:
  name: material
  features: [navigation.sections, navigation.indexes, search.highlight]
  font: false  # system fonts: the site loads nothing from outside (Google Fonts failed offline)
nav:
  - Home: index.md
  - Getting started: getting-started.md
  - The environment:
      - The manual (Libration-v0): env.md
      - Defaults, observation, reward: environment.md
      - Vector envs and threads: vector-envs.md
      - Why the reward is aligned: REWARD_ALIGNMENT.md
  - Evaluate and compare:
      - Evaluating a policy: evaluate.md
      - Best known times and the optimality score: bounds.md
      - The minimum-time optimizer: OPTIMAL.md
      - The libration command: cli.md
  - Train agents: training.md
  - The paper:
      - The physics library: paper.md
      - Equations: EQUATIONS.md
      - Reproduction and figures: REPRODUCTION.md
  - Performance: performance.md
  - Results: RESULTS.md
  - API reference:
      - api/index.md
      - Where things are: layout.md
  - Changelog: changelog.md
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
            extensions:
              - mkdocs_hooks.py:SphinxRoles
            show_source: false
            show_root_heading: true
            show_submodules: false
            members_order: source
            filters: ["!^_"]
            heading_level: 2

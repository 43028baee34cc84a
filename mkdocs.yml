site_name: kinfilter
site_description: Skeleton-tracker output made physically possible (Calderita et al., Sensors 2013)
docs_dir: docs
# Scripts beside the pages (the hooks, the figures' scripts) are not pages.
exclude_docs: |
  *.py
hooks:
  - docs/hooks.py
theme:
  name: material
  features:
    - navigation.sections
    - navigation.top
    - content.code.copy
markdown_extensions:
  - admonition
  - attr_list
  - tables
  - toc:
      permalink: true
  - pymdownx.highlight
  - pymdownx.superfences
  # The README's install section shown in Getting started without a second copy.
  - pymdownx.snippets:
      base_path: [!relative $config_dir]
      check_paths: true
plugins:
  - search
  - mkdocstrings:
      handlers:
        python:
          paths: [python]
          options:
            docstring_style: numpy
            show_source: false
            show_root_heading: true
            members_order: source
            filters: ["!^_"]
validation:
  omitted_files: warn
  absolute_links: warn
  unrecognized_links: warn
  anchors: warn
nav:
  - Home: index.md
  - Getting started: getting-started.md
  - User guide:
      - Formats in and out: guide/formats.md
      - Filtering from Python: guide/filtering.md
      - Configuration: guide/configuration.md
      - How the model judges and smooths: guide/model.md
      - Learning the performer: guide/learner.md
      - Joint angles and limits: guide/limits.md
      - Self-collision: guide/collision.md
      - The depth check: guide/depth.md
      - Capture: guide/capture.md
      - Live with any OpenNI2 camera, a video or a webcam: guide/live.md
      - Many people: guide/multi.md
      - Viewing: guide/view.md
      - C++ embedding and the performer file: guide/cpp.md
  - Evaluation: evaluation.md
  - Reference:
      - Python API: reference/python.md
      - C++ API: reference/cpp.md
      - Configuration: reference/configuration.md

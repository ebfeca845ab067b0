site_name: arkit
site_description: Predict human joint angles through occlusion with AR models and Kalman filters

strict: true
theme:
  name: material
  features:
    - content.code.copy
    - navigation.sections
nav:
  - Getting started: index.md
  - Tutorials:
      - 1. AR models and order selection: tutorials/01_ar_models.md
      - 2. State space and the Kalman filter: tutorials/02_state_space_kalman.md
      - 3. Occlusion prediction on walking data: tutorials/03_occlusion_walking.md
      - 4. The gradient tracker: tutorials/04_gradient_tracker.md
  - The method: method.md
  - Architecture: architecture.md
  - Conventions: conventions.md
  - Vector AR: var.md
  - Reading motion: io.md
  - Evaluation through occlusion: evaluation.md
  - Joint prediction and CMU-Mocap: prediction.md
  - The gradient tracker: tracker.md
  - Many sequences: batch.md
  - The command line: cli.md
  - API reference:
      - AR models: api/ar.md
      - Vector AR models: api/var.md
      - Reading motion: api/io.md
      - Tracking: api/tracking.md
      - State space: api/statespace.md
      - Kalman filter: api/kalman.md
      - Prediction through gaps: api/gaps.md
      - Plots: api/plot.md
      - Evaluation: api/evaluate.md
      - Batch processing: api/batch.md
      - Data: api/datasets.md
      - Errors: api/errors.md
  - Reliability: reliability.md
  - Benchmarks: benchmarks.md
# the teaching notebooks are published with the site (tutorials link to them); scripts in docs/
# (the hook, figure makers) are not pages
hooks:
  - docs/hooks/notebooks.py
exclude_docs: |
  *.py
# the notebooks rendered by the hook: linked from their tutorial pages
not_in_nav: |
  notebooks/*.md
markdown_extensions:
  - admonition
  - tables
  - toc:
      permalink: true
  - pymdownx.highlight
  - pymdownx.superfences
  - pymdownx.arithmatex:
      generic: true
plugins:
  - search
  - mkdocstrings:
      handlers:
        python:
          paths: [.]
          options:
            docstring_style: numpy
            show_source: false
            show_root_heading: true
            heading_level: 2
            members_order: source
            merge_init_into_class: true
            show_signature_annotations: true
            separate_signature: true

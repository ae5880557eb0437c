site_name: groundres
site_description: Ground resonance of a bearingless rotor with a nonlinear elastomeric lag damper
docs_dir: docs
exclude_docs: |
  *.py
  javascripts/README.md
theme: readthedocs
strict: true
hooks:
  - docs/hooks/api_source.py
  - docs/hooks/cli_reference.py
  - docs/hooks/input_ranges.py
plugins:
  - search
  - mkdocstrings:
      default_handler: python
      handlers:
        python:
          options:
            extensions:
              - docs/hooks/rst_docstrings.py:RstDocstrings
            docstring_style: numpy
            docstring_section_style: list
            heading_level: 2
            show_root_heading: true
            show_root_full_path: true
            show_source: false
            show_signature_annotations: true
            separate_signature: true
            line_length: 80
            signature_crossrefs: true
            members_order: source
            merge_init_into_class: true
            filters: ["!^_"]
            show_if_no_docstring: false
nav:
  - Getting started: index.md
  - Command line: cli.md
  - Python API: api.md
  - "Worked example: a notebook session": notebook.md
  - API reference:
      - Model and parameters: reference/model.md
      - Linear eigenanalysis and studies: reference/linear.md
      - Stability planes and optimization: reference/design.md
      - Elastomer and isolated lag: reference/elastomer_lag.md
      - Time domain: reference/timedomain.md
      - Describing-function stability: reference/describing.md
      - Floquet stability: reference/floquet.md
      - Figures and report: reference/figures.md
      - Generated code and caches: reference/generated.md
      - Errors and output: reference/errors.md
  - Theory:
      - Derivation chain: theory/derivation.md
      - Multiple scales: theory/multiple_scales.md
      - Departures from the published description: theory/departures.md
  - Studies:
      - The elastomer alone: elastomer.md
      - Isolated lag, frequency versus amplitude: isolated_lag.md
      - Linear eigenanalysis: eigen.md
      - Nonlinear time domain and stability map: timedomain.md
      - "Describing-function stability: thresholds and limit cycles": nonlinear_stability.md
      - "Design: stability planes and optimization": design.md
      - "Floquet stability: one damper inoperative": floquet.md
      - "Articulated rotor on a translating hub (Hammond 1974)": articulated.md
  - Re-deriving after a model change: rederive.md
  - Guarantees: guarantees.md
  - Validation: validation.md
  - Benchmarks: benchmarks.md
extra_css:
  - javascripts/katex/katex.min.css
  - css/extra.css
extra_javascript:
  - javascripts/katex/katex.min.js
  - javascripts/katex-render.js
markdown_extensions:
  - tables
  - toc:
      permalink: true
  - pymdownx.arithmatex:
      generic: true

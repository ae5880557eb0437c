site_name: groundres
site_description: Ground resonance of a bearingless rotor with a nonlinear elastomeric lag damper
docs_dir: docs
theme: readthedocs
strict: true
hooks:
  - docs/hooks/cli_reference.py
  - docs/hooks/input_ranges.py
nav:
  - Getting started: index.md
  - Command line: cli.md
  - Python API: api.md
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
  - Re-deriving after a model change: rederive.md
  - Guarantees: guarantees.md
  - Validation: validation.md
  - Benchmarks: benchmarks.md
markdown_extensions:
  - tables
  - toc:
      permalink: true

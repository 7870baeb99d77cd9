# The documentation site: mkdocs build --strict (offline; ctest -L docs builds it).
site_name: ntrailer
site_description: Cascaded VFO control of non-standard N-trailer robots
docs_dir: docs
strict: true
use_directory_urls: false
theme:
  name: material
  font: false          # no web fonts: the site builds and reads offline
  features:
    - navigation.sections
    - content.code.annotate
markdown_extensions:
  - toc:
      permalink: true
  - tables
  - admonition
  - attr_list
  - pymdownx.highlight
  - pymdownx.superfences
plugins:
  - search
nav:
  - Home: index.md
  - Getting started:
      - Install, build, test: install.md
      - The command-line tool: cli.md
      - Scenario files: scenarios.md
      - Outputs: outputs.md
      - Figures and animation: figures.md
      - Plot options and overlays: plots.md
  - Using the library:
      - The C++ library: library.md
      - Python: python.md
      - References and paths: paths.md
      - Planning on a map: planning.md
      - Joint limits: joint-guard.md
      - "Comparators: LQR, pure pursuit": comparators.md
      - Testbed: testbed.md
      - "Physics plant: MuJoCo": physics.md
      - Sweeps: sweeps.md
      - Comparing controllers: compare.md
      - "Sweeps on a cluster: Dask, Slurm": distributed.md
      - "Posture estimation: delayed frames, EKF": estimation.md
      - NMPC comparator: nmpc.md
  - Deploying:
      - Microcontroller: embedded.md
      - ROS 2 and Nav2: ros2.md
  - Quality:
      - Guarantees and numerical contract: guarantees.md
      - Performance: performance.md
      - "Comparison: NMPC, LQR, pure pursuit": comparison.md
      - Tests: testing.md
      - Documentation tests: docs-tests.md
  - Architecture: architecture.md
